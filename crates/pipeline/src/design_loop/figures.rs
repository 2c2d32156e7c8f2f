//! The design loop's figures: every SPH-judged candidate's critical-diameter bracket in the
//! order judged (`progress.svg|png`), and the original and the best lattice side by side
//! (`lattices.svg|png`).

use std::path::Path;

use ricochet_plot::{palette, Dash, LineChart, Markers, Series};
use ricochet_units::Real;

use super::DesignLoopReport;
use crate::error::Result;
use crate::figures::{lattice_diagram, write_diagram_grid, write_line_chart};

pub(super) fn write(r: &DesignLoopReport, dir: &Path) -> Result<()> {
    let k = |i: usize| (i + 1) as Real;
    let mut best = Vec::new();
    let mut low = Real::NAN;
    for (i, c) in r.candidates.iter().enumerate() {
        if c.accepted {
            low = c.limit.low_mm;
        }
        best.push((k(i), low));
    }
    let pick = |feasible: bool, end: fn(&super::Candidate) -> Real| -> Vec<(Real, Real)> {
        r.candidates
            .iter()
            .enumerate()
            .filter(|(_, c)| c.limit.checks_pass == feasible)
            .map(|(i, c)| (k(i), end(c)))
            .collect()
    };
    let ys = r
        .candidates
        .iter()
        .flat_map(|c| [c.limit.low_mm, c.limit.high_mm]);
    let (y0, y1) = ys.fold((Real::INFINITY, Real::NEG_INFINITY), |(a, b), y| {
        (a.min(y), b.max(y))
    });
    let chart = LineChart {
        title: format!(
            "Design loop: SPH critical diameter over {:?} deg at {} km/s ({})",
            r.study.angles_deg, r.study.physics.velocity_km_s, r.dimension
        ),
        x_label: "candidate, in the order SPH judged it".into(),
        y_label: "critical diameter bracket (mm)".into(),
        x_range: (0.0, r.candidates.len() as Real + 1.0),
        y_range: if y0.is_finite() {
            (y0 - 0.5, y1 + 0.5)
        } else {
            (0.0, 1.0)
        },
        series: vec![Series {
            label: "the incumbent's passing diameter".into(),
            points: best,
            color: palette(0),
            dash: Dash::Dashed,
        }],
        markers: vec![
            Markers {
                label: "largest pass".into(),
                points: pick(true, |c| c.limit.low_mm),
                color: palette(2),
                filled: false,
            },
            Markers {
                label: "smallest fail".into(),
                points: pick(true, |c| c.limit.high_mm),
                color: palette(1),
                filled: true,
            },
            Markers {
                label: "a check at the design diameter fails".into(),
                points: pick(false, |c| c.limit.high_mm),
                color: palette(7),
                filled: true,
            },
        ],
        shade_above: None,
    };
    for ext in ["svg", "png"] {
        write_line_chart(&chart, &dir.join(format!("progress.{ext}")))?;
    }
    let lib = r.study.physics.library()?;
    let mut panels = Vec::new();
    for (title, c) in [
        ("original", r.candidates.first()),
        ("best", r.best.as_ref()),
    ] {
        let Some(c) = c else { continue };
        let file = crate::inputs::lattice_file(
            &dir.join("candidates")
                .join(&c.name)
                .join("lattice.json")
                .to_string_lossy(),
        )?;
        let l = ricochet_lattice::Lattice::from_file(&file, &lib)?;
        panels.push(lattice_diagram(
            &l,
            &format!(
                "{title}: critical {:.2}..{:.2} mm, {:.2} kg/m2",
                c.limit.low_mm, c.limit.high_mm, c.areal_density_kg_m2
            ),
        ));
    }
    for ext in ["svg", "png"] {
        write_diagram_grid(&panels, 2, &dir.join(format!("lattices.{ext}")))?;
    }
    Ok(())
}
