//! The design comparison of the candidate stage: the original and the candidate lattice side by
//! side by what a shield engineer compares them on, their areal density, their SPH critical
//! diameter at the study's velocity at 0 deg (a bracket search, `design_loop::envelope_limit`,
//! on both at the same spacing) and their SPH verdicts at each checked angle.

use std::collections::BTreeMap;
use std::path::Path;

use ricochet_lattice::LatticeFile;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use super::study::DesignCheckStudy;
use crate::blc::whipples::areal_density_kg_m2;
use crate::design_loop::{envelope_limit, LimitPlan};
use crate::error::Result;
use crate::scene::Dimension;

/// `report.json`'s `design_comparison`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignComparison {
    /// The SPH runs' dimension: `2d` (plane strain; the projectile is a rod).
    pub dimension: String,
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub tolerance_mm: Real,
    /// The spacings (mm) the critical diameters were searched at; the first is the check's.
    pub particle_spacings_mm: Vec<Real>,
    pub original: DesignSide,
    pub candidate: DesignSide,
    /// Which is larger, and whether the brackets separate at every spacing.
    pub note: String,
}

/// One lattice of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignSide {
    pub lattice: String,
    pub inclinations_deg: BTreeMap<String, Real>,
    pub areal_density_kg_m2: Real,
    /// The bracket's midpoint at the first spacing (mm).
    pub sph_critical_diameter_mm: Real,
    /// At each spacing: the largest passing and smallest failing diameter (mm).
    pub brackets: Vec<SpacingBracket>,
    /// The SPH check at each checked angle: `pass`, `critical`, `fail` or `not run`.
    pub verdicts: Vec<AngleVerdict>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpacingBracket {
    pub particle_spacing_mm: Real,
    pub pass_mm: Real,
    pub fail_mm: Real,
    pub runs: usize,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AngleVerdict {
    pub angle_deg: Real,
    pub dimension: String,
    pub verdict: String,
}

/// Both lattices' critical diameters at the spacings (`factors` of the check's spacing), kept
/// in `out/<side>/dx<spacing>mm/`.
#[allow(clippy::too_many_arguments)]
pub(super) fn compare(
    study: &DesignCheckStudy,
    candidate: &LatticeFile,
    candidate_name: &str,
    factors: &[Real],
    verdicts: (Vec<AngleVerdict>, Vec<AngleVerdict>),
    out: &Path,
    on_run: &mut dyn FnMut(String),
) -> Result<DesignComparison> {
    let lib = study.physics.library()?;
    let base = study.sph.particle_spacing_mm.unwrap_or_else(|| {
        crate::sph_check::default_spacing_mm(crate::sph_check::thinnest_mm(&study.lattice))
    });
    let spacings: Vec<Real> = factors
        .iter()
        .map(|f| (base * f * 1e3).round() / 1e3)
        .collect();
    let mut side = |name: &str, file: &LatticeFile, label: &str, v: Vec<AngleVerdict>| {
        let path = out.join(name).join("lattice.json");
        crate::write_json(&path, file)?;
        let mut brackets = Vec::new();
        for &dx in &spacings {
            let plan = LimitPlan {
                dimension: Dimension::Plane,
                velocity_km_s: study.physics.velocity_km_s,
                diameter_mm: study.physics.diameter_mm,
                projectile_material: study.physics.projectile_material.clone(),
                angles_deg: vec![0.0],
                particle_spacing_mm: dx,
                tolerance_mm: study.sph.comparison_tolerance_mm,
                jobs: std::thread::available_parallelism().map_or(1, |n| n.get()),
                material_file: study.physics.material_file.clone(),
            };
            let l = envelope_limit(
                &plan,
                &path.to_string_lossy(),
                &out.join(name).join(format!("dx{dx}mm")),
                &mut |r: &crate::blc::log::RunRecord, _: usize| {
                    on_run(format!(
                        "{name} limit at {dx} mm: {:.3} mm {}",
                        r.diameter_mm, r.verdict
                    ))
                },
            )?;
            brackets.push(SpacingBracket {
                particle_spacing_mm: dx,
                pass_mm: l.low_mm,
                fail_mm: l.high_mm,
                runs: l.runs,
            });
        }
        Ok::<_, crate::error::PipelineError>(DesignSide {
            lattice: label.to_string(),
            inclinations_deg: ricochet_lattice::edit::groups(file)
                .into_iter()
                .map(|g| (g.name, g.inclination_deg))
                .collect(),
            areal_density_kg_m2: areal_density_kg_m2(file, &lib)?,
            sph_critical_diameter_mm: 0.5 * (brackets[0].pass_mm + brackets[0].fail_mm),
            brackets,
            verdicts: v,
        })
    };
    let original = side("original", &study.lattice, &study.lattice_name, verdicts.0)?;
    let cand = side("candidate", candidate, candidate_name, verdicts.1)?;
    let above = |a: &DesignSide, b: &DesignSide| {
        a.brackets
            .iter()
            .zip(&b.brackets)
            .all(|(x, y)| x.pass_mm >= y.fail_mm)
    };
    let note = if above(&cand, &original) {
        format!(
            "the candidate's critical diameter is larger at every spacing ({}), its bracket above the original's",
            spacings.iter().map(|s| format!("{s} mm")).collect::<Vec<_>>().join(", ")
        )
    } else if above(&original, &cand) {
        "the original's critical diameter is larger at every spacing, its bracket above the candidate's".into()
    } else {
        "the brackets overlap at some spacing: neither lattice's critical diameter is shown larger at this tolerance".into()
    };
    Ok(DesignComparison {
        dimension: "2d".into(),
        velocity_km_s: study.physics.velocity_km_s,
        angle_deg: 0.0,
        tolerance_mm: study.sph.comparison_tolerance_mm,
        particle_spacings_mm: spacings,
        original,
        candidate: cand,
        note,
    })
}
