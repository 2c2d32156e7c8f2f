//! `sph calibrate`: the ray tracer's debris model from single-plate SPH shots.

use std::path::PathBuf;

use anyhow::{bail, Result};
use ricochet_pipeline::debris_calibration::{run, CalibrationStudy};
use ricochet_pipeline::inputs::values;
use ricochet_pipeline::scene::Dimension;
use ricochet_units::Real;

#[derive(clap::Args)]
pub struct CalibrateArgs {
    /// Incidence angles from the plate's normal (deg, a list, increasing) [default: 0,15,30,45,60,75]
    #[arg(long, value_name = "DEG")]
    angles: Option<String>,
    /// Plate thickness over projectile diameter (a list, increasing) [default: 0.15,0.25,0.4]
    #[arg(long, value_name = "T_D")]
    thickness_ratios: Option<String>,
    /// Impact speeds (km/s, a list, increasing) [default: 3,4.5,6.5]
    #[arg(long, value_name = "KM_S")]
    velocities: Option<String>,
    /// 3d (the sphere the ray tracer follows), 2d (plane strain), or axi (0 deg only).
    #[arg(long, default_value = "3d")]
    dim: String,
    #[arg(long, default_value = "alsi10mg-slm")]
    plate_material: String,
    #[arg(long, default_value = "al6061-t6")]
    projectile_material: String,
    /// Projectile diameter in mm (the plate is the ratio times it).
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    diameter: Real,
    /// Particles through the plate (3 to 12).
    #[arg(long, value_name = "N", default_value_t = 3.0)]
    particles_through_plate: Real,
    /// Output folder: runs/ (one folder a run, kept) and debris-calibration.json.
    #[arg(
        long = "out",
        value_name = "DIR",
        default_value = "out/debris-calibration"
    )]
    out: PathBuf,
    /// Instead of calibrating: the ray tracer's rear-wall energy with the plug and the
    /// calibrated model (the embedded table) against SPH's on the paper lattice, one SPH check
    /// per angle and offset (kept), into DIR/compare-2d (or -3d): trace-against-sph.json, .svg, .png.
    #[arg(long)]
    compare: bool,
    /// --compare: the incidence angles (deg, a list) [default: 0,10,20,30,40,50,60]
    #[arg(long, value_name = "DEG")]
    compare_angles: Option<String>,
    /// --compare: the impact offsets from the cell axis (mm, a list) [default: 0,12.5,22]
    #[arg(long, value_name = "MM")]
    compare_offsets: Option<String>,
    /// --compare: (angle deg:offset mm) pairs instead of every angle at every offset, e.g.
    /// 0:0,30:0,60:0,0:12.5,0:22
    #[arg(long, value_name = "DEG:MM,...")]
    compare_shots: Option<String>,
    /// --compare: the SPH checks' dimension, 2d or 3d (3d: give --compare-spacing, about 0.6 mm
    /// on 2 cores).
    #[arg(long, default_value = "2d")]
    compare_dim: String,
    /// --compare: the SPH checks' particle spacing (mm; default: the lattice check's).
    #[arg(long, value_name = "MM")]
    compare_spacing: Option<Real>,
    /// --compare: the SPH checks' end time (us; default: the lattice check's 30).
    #[arg(long, value_name = "US")]
    compare_end_time: Option<Real>,
    /// Print the report as JSON.
    #[arg(long)]
    json: bool,
}

/// `DEG:MM,DEG:MM`.
fn shots(text: &str) -> Result<Vec<(Real, Real)>> {
    text.split(',')
        .map(|p| {
            let bad = || anyhow::anyhow!("--compare-shots: `{p}` is not DEG:MM (angle:offset)");
            let (a, o) = p.trim().split_once(':').ok_or_else(bad)?;
            let num = |t: &str| t.trim().parse::<Real>().ok().filter(|v| v.is_finite());
            Ok((num(a).ok_or_else(bad)?, num(o).ok_or_else(bad)?))
        })
        .collect()
}

fn compare(a: &CalibrateArgs) -> Result<()> {
    use ricochet_pipeline::debris_calibration::compare::{compare, ComparisonStudy};
    let d = ComparisonStudy::default();
    let study = ComparisonStudy {
        angles_deg: match &a.compare_angles {
            Some(t) => values("compare-angles", t, "deg")?,
            None => d.angles_deg,
        },
        offsets_mm: match &a.compare_offsets {
            Some(t) => values("compare-offsets", t, "mm")?,
            None => d.offsets_mm,
        },
        shots: match &a.compare_shots {
            Some(t) => Some(shots(t)?),
            None => None,
        },
        dimension: match a.compare_dim.as_str() {
            "2d" => Dimension::Plane,
            "3d" => Dimension::Three,
            other => bail!("--compare-dim: `{other}` is not 2d or 3d"),
        },
        particle_spacing_mm: a.compare_spacing,
        end_time_us: a.compare_end_time,
        ..d
    };
    study.check()?;
    let out = a.out.join(format!("compare-{}", study.dimension.name()));
    let stop = crate::sph::stop_on_signal();
    let r = compare(&study, &out, Some(&stop), &mut |name, k, n| {
        eprintln!("[{}/{n}] {name}", k + 1)
    });
    crate::sph::exit_if_interrupted(&stop, &out);
    let r = r?;
    if a.json {
        crate::emit_line(&crate::json(&r)?)
    } else {
        crate::emit(&r.text())
    }
}

pub fn calibrate(a: &CalibrateArgs) -> Result<()> {
    if a.compare {
        return compare(a);
    }
    let d = CalibrationStudy::default();
    let list = |flag: &str, t: &Option<String>, unit: &str, default: Vec<Real>| -> Result<_> {
        Ok(match t {
            Some(t) => values(flag, t, unit)?,
            None => default,
        })
    };
    let study = CalibrationStudy {
        angles_deg: list("angles", &a.angles, "deg", d.angles_deg)?,
        thickness_ratios: list(
            "thickness-ratios",
            &a.thickness_ratios,
            "",
            d.thickness_ratios,
        )?,
        velocities_km_s: list("velocities", &a.velocities, "km/s", d.velocities_km_s)?,
        dimension: match a.dim.as_str() {
            "3d" => Dimension::Three,
            "2d" => Dimension::Plane,
            "axi" => Dimension::Axi,
            other => bail!("--dim: `{other}` is not 3d, 2d or axi"),
        },
        plate_material: a.plate_material.clone(),
        projectile_material: a.projectile_material.clone(),
        diameter_mm: a.diameter,
        particles_through_plate: a.particles_through_plate,
    };
    study.check()?;
    let stop = crate::sph::stop_on_signal();
    let r = run(&study, &a.out, Some(&stop), &mut |name, k, n| {
        eprintln!("[{}/{n}] {name}", k + 1)
    });
    crate::sph::exit_if_interrupted(&stop, &a.out);
    let r = r?;
    if a.json {
        crate::emit_line(&crate::json(&r)?)
    } else {
        crate::emit(&r.text())
    }
}
