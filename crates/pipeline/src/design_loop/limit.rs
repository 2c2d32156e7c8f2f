//! The SPH objective of one lattice: its critical diameter over the incidence envelope at the
//! design speed (the smallest over the envelope's angles), from `ricochet blc` bracket
//! searches, with the lattice check at the design diameter at every angle.
//!
//! Only the smallest limit matters, so only one angle is bracketed in full: the first angle's
//! search runs from the design diameter to its tolerance, then every other angle's search runs
//! from the design diameter with the first angle's failing diameter as its ceiling. An angle
//! that stops that ceiling is not the smallest (its limit is above it, and recorded as such);
//! one that fails below it is bracketed and becomes the smallest. The first run of every angle's
//! search is the design diameter: the lattice check itself.

use std::path::Path;

use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::blc::search::{on_grid, Status};
use crate::blc::{BlcShield, BlcStudy, OnRun};
use crate::error::{message, Result};
use crate::scene::{Dimension, LatticeCells};

/// What the searches share.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LimitPlan {
    pub dimension: Dimension,
    pub velocity_km_s: Real,
    /// The design diameter: every search starts there, so its first run is the check (mm).
    pub diameter_mm: Real,
    pub projectile_material: String,
    /// The incidence envelope (deg); the first is bracketed in full.
    pub angles_deg: Vec<Real>,
    /// Every lattice at this shield spacing (mm), so that candidates differ by their plates
    /// and not by their resolution.
    pub particle_spacing_mm: Real,
    /// Half the width of the bracket at most (mm).
    pub tolerance_mm: Real,
    pub jobs: usize,
    /// A user's materials file merged over the embedded library (`--materials`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material_file: Option<crate::scene::MaterialFile>,
}

/// One angle's search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleLimit {
    pub angle_deg: Real,
    /// The lattice check at the design diameter: `pass`, `critical` or `fail`.
    pub check_verdict: String,
    pub status: Status,
    /// Largest passing and smallest failing diameter (mm; `critical` counts as failing).
    pub pass_mm: Option<Real>,
    pub fail_mm: Option<Real>,
    /// The ceiling the search stopped at (mm), when this angle stops it: its limit is above.
    pub above_mm: Option<Real>,
    pub runs: usize,
}

/// The lattice's limit over the envelope.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeLimit {
    pub angles: Vec<AngleLimit>,
    /// The envelope's critical diameter lies in [low, high] (mm): the smallest passing and the
    /// smallest failing diameter over the angles.
    pub low_mm: Real,
    pub high_mm: Real,
    /// The angle of the smallest failing diameter.
    pub binding_angle_deg: Real,
    /// Every angle's check at the design diameter passes (`pass` or `critical`, as the lattice
    /// check reads them).
    pub checks_pass: bool,
    pub runs: usize,
    pub run_wall_time_s: Real,
}

impl EnvelopeLimit {
    /// The bracket's midpoint (mm).
    pub fn critical_diameter_mm(&self) -> Real {
        0.5 * (self.low_mm + self.high_mm)
    }
}

/// The smallest diameter the searches try and the largest (mm): `ricochet blc`'s.
const MIN_MM: Real = 0.3;
const MAX_MM: Real = 20.0;

/// The bracket search of `angles` at the plan's speed and spacing, from `guess_mm` within
/// [`min_mm`, `max_mm`].
fn blc_study(
    plan: &LimitPlan,
    lattice: &str,
    angles: Vec<Real>,
    guess_mm: Real,
    min_mm: Real,
    max_mm: Real,
) -> BlcStudy {
    let mut s = BlcStudy::new(
        BlcShield::Lattice {
            lattice: lattice.to_string(),
            offset_mm: 0.0,
            cells: LatticeCells::One,
        },
        plan.dimension,
    );
    s.velocities_km_s = vec![plan.velocity_km_s];
    s.angles_deg = angles;
    s.tolerance_mm = plan.tolerance_mm;
    s.particle_spacing_mm = Some(plan.particle_spacing_mm);
    s.projectile_material = plan.projectile_material.clone();
    s.initial_guess_mm = Some(guess_mm);
    s.min_diameter_mm = min_mm;
    s.max_diameter_mm = max_mm;
    s.material_file = plan.material_file.clone();
    s
}

/// `s` swept in `dir` on the plan's workers: its points, and the runs' wall time summed (s). A
/// run that failed (NaN, a bad state) is an error naming its angle.
fn searched(
    plan: &LimitPlan,
    s: &BlcStudy,
    dir: &Path,
    on_run: &mut OnRun<'_>,
) -> Result<(Vec<crate::blc::curve::CurvePoint>, Real)> {
    let (r, stats) = crate::blc::run_local(s, dir, false, plan.jobs, None, Some(on_run))?
        .ok_or_else(|| message("the ballistic-limit search was interrupted"))?;
    if let Some(e) = r.points.iter().find(|p| p.status == Status::Error) {
        return Err(message(format!(
            "an SPH run at {} deg failed (its runs.jsonl in {} names it)",
            e.angle_deg,
            dir.display()
        )));
    }
    Ok((r.points, stats.run_wall_time_s))
}

/// The envelope limit of the lattice file `lattice` (a path or `zheng2025`), its searches kept
/// in `dir` (resumable: a finished run is never made again by the same build).
pub fn envelope_limit(
    plan: &LimitPlan,
    lattice: &str,
    dir: &Path,
    on_run: &mut OnRun<'_>,
) -> Result<EnvelopeLimit> {
    let Some((&first, rest)) = plan.angles_deg.split_first() else {
        return Err(message("the incidence envelope needs at least one angle"));
    };
    let study = |angles: Vec<Real>, max_mm: Real| {
        blc_study(plan, lattice, angles, plan.diameter_mm, MIN_MM, max_mm)
    };
    let mut run = |s: &BlcStudy, sub: &str| -> Result<(Vec<AngleLimit>, Real)> {
        let (points, wall) = searched(plan, s, &dir.join(sub), on_run)?;
        let d0 = on_grid(plan.diameter_mm.min(s.max_diameter_mm));
        let limits = points
            .iter()
            .map(|p| AngleLimit {
                angle_deg: p.angle_deg,
                check_verdict: p
                    .verdicts
                    .iter()
                    .find(|v| (v.0 - d0).abs() < 5e-4)
                    .map_or_else(|| "not run".to_string(), |v| v.1.clone()),
                status: p.status,
                pass_mm: p.pass_mm,
                fail_mm: p.fail_mm,
                above_mm: (p.status == Status::AboveRange).then_some(s.max_diameter_mm),
                runs: p.runs,
            })
            .collect();
        Ok((limits, wall))
    };
    let (mut angles, mut wall) = run(&study(vec![first], MAX_MM), &format!("a{first}"))?;
    let ceiling = angles[0].fail_mm.unwrap_or(MAX_MM);
    if !rest.is_empty() {
        // The design diameter stays under the ceiling, so that every angle's check is run.
        let cap = on_grid(ceiling.max(plan.diameter_mm));
        let (more, w) = run(&study(rest.to_vec(), cap), &format!("others-to-{cap:.3}mm"))?;
        angles.extend(more);
        wall += w;
    }
    let high = angles
        .iter()
        .map(|a| a.fail_mm.unwrap_or(MAX_MM))
        .fold(Real::INFINITY, Real::min);
    let low = angles
        .iter()
        .map(|a| a.pass_mm.unwrap_or(0.0))
        .fold(Real::INFINITY, Real::min)
        .min(high);
    let binding = angles
        .iter()
        .min_by(|a, b| {
            a.fail_mm
                .unwrap_or(MAX_MM)
                .total_cmp(&b.fail_mm.unwrap_or(MAX_MM))
        })
        .map_or(first, |a| a.angle_deg);
    Ok(EnvelopeLimit {
        checks_pass: angles
            .iter()
            .all(|a| matches!(a.check_verdict.as_str(), "pass" | "critical")),
        runs: angles.iter().map(|a| a.runs).sum(),
        angles,
        low_mm: low,
        high_mm: high,
        binding_angle_deg: binding,
        run_wall_time_s: wall,
    })
}

/// Whether the lattice stops `diameter_mm` at every angle of the plan (`critical` counted as a
/// failure): the one-sided question a proposed move asks at the confirming spacing. The first
/// angle (the binding one) runs alone first, and a failure there ends it; the others then run
/// together. Returns the answer and each run's (angle, verdict); runs kept in `dir`.
pub fn stops_at(
    plan: &LimitPlan,
    lattice: &str,
    dir: &Path,
    diameter_mm: Real,
    on_run: &mut OnRun<'_>,
) -> Result<(bool, Vec<(Real, String)>)> {
    let Some((&first, rest)) = plan.angles_deg.split_first() else {
        return Err(message("the incidence envelope needs at least one angle"));
    };
    let d = on_grid(diameter_mm);
    let mut verdicts = Vec::new();
    for (angles, sub) in [
        (vec![first], format!("at-{d:.3}mm-a{first}")),
        (rest.to_vec(), format!("at-{d:.3}mm-others")),
    ] {
        if angles.is_empty() {
            continue;
        }
        // One run a point: the bracket's ends are the diameter itself.
        let mut s = blc_study(plan, lattice, angles, d, d - 1e-4, d);
        s.max_runs_per_point = 1;
        let (points, _) = searched(plan, &s, &dir.join(sub), on_run)?;
        let mut all = true;
        for p in &points {
            let v = p
                .verdicts
                .first()
                .map_or("not run".to_string(), |v| v.1.clone());
            all &= p.status == Status::AboveRange;
            verdicts.push((p.angle_deg, v));
        }
        if !all {
            return Ok((false, verdicts));
        }
    }
    Ok((true, verdicts))
}
