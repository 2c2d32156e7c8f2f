//! Sweeps: whole trees over a grid of incidence angle x impact offset, in parallel over rays.

use rayon::prelude::*;
use ricochet_units::Real;

use crate::scene::{CastBuffer, Scene};
use crate::trace::{trace_with, TraceOptions};
use crate::RaytraceError;

/// The grid of a sweep (SI: rad, m).
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    pub angles: Vec<Real>,
    pub offsets_x: Vec<Real>,
    /// Offsets along y (3D panels); `[0.0]` for a section sweep.
    pub offsets_y: Vec<Real>,
    /// Azimuth of the incidence plane (rad).
    pub azimuth: Real,
}

/// One grid point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepCell {
    pub incidence: Real,
    pub offset: (Real, Real),
    /// Rear-wall normal energy fraction.
    pub normal_energy: Real,
    pub reached: bool,
    /// Main-path deflection from the incidence direction (rad).
    pub final_deflection: Real,
    pub segments: u32,
    /// Energy of rays not followed (pruned or left the structure).
    pub not_followed: Real,
    /// The trajectory equations' warnings over the tree (see [`crate::Trace::warnings`]).
    pub warnings: ricochet_schonberg::Warnings,
}

/// A finished sweep: cells in angle-major, then x, then y order.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepMap {
    pub spec: SweepSpec,
    pub cells: Vec<SweepCell>,
}

impl SweepMap {
    /// The cell at angle `a`, x offset `i`, y offset `j`.
    pub fn cell(&self, a: usize, i: usize, j: usize) -> &SweepCell {
        let (nx, ny) = (self.spec.offsets_x.len(), self.spec.offsets_y.len());
        &self.cells[(a * nx + i) * ny + j]
    }
    /// The cell with the largest rear-wall normal energy (the first of equals).
    pub fn worst(&self) -> &SweepCell {
        self.cells.iter().fold(&self.cells[0], |w, c| {
            if c.normal_energy > w.normal_energy {
                c
            } else {
                w
            }
        })
    }
    /// For each angle, the largest rear-wall normal energy over the offsets.
    pub fn worst_per_angle(&self) -> Vec<Real> {
        let per = self.spec.offsets_x.len() * self.spec.offsets_y.len();
        self.cells
            .chunks(per)
            .map(|c| c.iter().map(|c| c.normal_energy).fold(0.0, Real::max))
            .collect()
    }
    /// Total segments traced.
    pub fn segments(&self) -> u64 {
        self.cells.iter().map(|c| c.segments as u64).sum()
    }
}

/// Traces every grid point (segments not recorded), in parallel on rayon's pool. Each trace
/// is independent, so the map does not depend on the thread count.
pub fn sweep(
    scene: &Scene,
    opts: &TraceOptions<'_>,
    spec: &SweepSpec,
) -> Result<SweepMap, RaytraceError> {
    let n = spec.angles.len() * spec.offsets_x.len() * spec.offsets_y.len();
    let cells = sweep_range(scene, opts, spec, 0..n)?;
    Ok(SweepMap {
        spec: spec.clone(),
        cells,
    })
}

/// The cells of grid points `range` (flat indices, angle-major, then x, then y), in parallel:
/// a slice of a sweep that another process may run. The cells equal those of [`sweep`].
pub fn sweep_range(
    scene: &Scene,
    opts: &TraceOptions<'_>,
    spec: &SweepSpec,
    range: std::ops::Range<usize>,
) -> Result<Vec<SweepCell>, RaytraceError> {
    for (field, v) in [
        ("angles", spec.angles.len()),
        ("offsets", spec.offsets_x.len()),
        ("offsets_y", spec.offsets_y.len()),
    ] {
        if v == 0 {
            return Err(crate::invalid(field, "[]", "at least one value"));
        }
    }
    let mut o = *opts;
    o.record_segments = false;
    let (nx, ny) = (spec.offsets_x.len(), spec.offsets_y.len());
    let n = spec.angles.len() * nx * ny;
    if range.end > n || range.start > range.end {
        return Err(crate::invalid(
            "range",
            format!("{range:?}"),
            &format!("within 0..{n}"),
        ));
    }
    range
        .into_par_iter()
        .map_init(CastBuffer::default, |buf, k| {
            let (a, rest) = (k / (nx * ny), k % (nx * ny));
            let (i, j) = (rest / ny, rest % ny);
            let offset = (spec.offsets_x[i], spec.offsets_y[j]);
            let t = trace_with(scene, &o, spec.angles[a], spec.azimuth, offset, buf)?;
            Ok(SweepCell {
                incidence: spec.angles[a],
                offset,
                normal_energy: t.rear_wall.normal_energy,
                reached: t.rear_wall.reached,
                final_deflection: t.main_path.final_deflection,
                segments: t.segment_count,
                not_followed: t.budget.not_followed,
                warnings: t.warnings,
            })
        })
        .collect()
}
