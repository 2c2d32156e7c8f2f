//! `angles`, `angle-plot`, `materials` and `design`: arguments and printing.

use std::path::PathBuf;

use anyhow::Result;
use ricochet_pipeline::angles::{self, AnglePlotInput, AnglesInput, MaterialChoice};
use ricochet_pipeline::design::{self, DesignStudy};
use ricochet_pipeline::materials;
use ricochet_units::Real;

use crate::json;

#[derive(clap::Args)]
pub struct MaterialArgs {
    /// Target (plate) material key or database name; gives the sound speed C.
    #[arg(long, default_value = "alsi10mg-slm")]
    material: String,
    /// Sound speed C of the target in km/s; overrides the material's.
    #[arg(long, value_name = "KM_S")]
    sound_speed: Option<Real>,
    /// Which sound speed of the material is C: bulk, longitudinal, shear, bar or hugoniot-c0.
    #[arg(long, default_value = "bulk")]
    sound_speed_definition: String,
    /// Trajectory coefficient set (`printed`, `a0.471`).
    #[arg(long, default_value = "printed")]
    coefficients: String,
}

impl MaterialArgs {
    fn choice(&self) -> MaterialChoice {
        MaterialChoice {
            material: self.material.clone(),
            sound_speed_km_s: self.sound_speed,
            sound_speed_definition: self.sound_speed_definition.clone(),
            coefficients: self.coefficients.clone(),
        }
    }
}

#[derive(clap::Args)]
pub struct AnglesArgs {
    /// Incidence angle from the plate normal, in degrees [0, 90).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    angle: Real,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", allow_negative_numbers = true)]
    velocity: Real,
    /// Plate thickness t_s in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    thickness: Real,
    /// Projectile diameter d in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    diameter: Real,
    #[command(flatten)]
    material: MaterialArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct AnglePlotArgs {
    /// Output file, .png or .svg.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", default_value_t = 6.5)]
    velocity: Real,
    /// Thickness-to-diameter ratios t_s/d, comma-separated (dimensionless).
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.2,0.3,0.5")]
    t_over_d: Vec<Real>,
    #[command(flatten)]
    material: MaterialArgs,
    /// Refuse plots of more curves than this (two per t/d).
    #[arg(long, value_name = "N", default_value_t = ricochet_pipeline::figures::MAX_CURVES)]
    max_curves: usize,
}

#[derive(clap::Args)]
pub struct MaterialsArgs {
    /// Show this material in full (key or database name).
    name: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct DesignArgs {
    /// Design request JSON (docs/design-request-format.md); default: the embedded paper chain.
    request: Option<PathBuf>,
    /// Output directory for the plate chain, report and plots.
    #[arg(long, value_name = "DIR", default_value = "out/design")]
    out_dir: PathBuf,
    /// Skip the optimiser even if the request asks for it.
    #[arg(long)]
    no_optimise: bool,
    /// Skip the plots.
    #[arg(long)]
    no_plots: bool,
    /// Print the JSON report instead of text.
    #[arg(long)]
    json: bool,
}

pub fn angles(a: &AnglesArgs) -> Result<()> {
    let r = angles::angles(&AnglesInput {
        angle_deg: a.angle,
        velocity_km_s: a.velocity,
        thickness_mm: a.thickness,
        diameter_mm: a.diameter,
        material: a.material.choice(),
    })?;
    if a.json {
        crate::emit_line(&json(&r)?)?;
    } else {
        crate::emit(&r.text())?;
    }
    Ok(())
}

pub fn angle_plot(a: &AnglePlotArgs) -> Result<()> {
    angles::angle_plot(
        &AnglePlotInput {
            velocity_km_s: a.velocity,
            t_over_d: a.t_over_d.clone(),
            material: a.material.choice(),
            max_curves: a.max_curves,
        },
        &a.out,
    )?;
    crate::emit_line(&format!("wrote {}", a.out.display()))?;
    Ok(())
}

pub fn materials(a: &MaterialsArgs) -> Result<()> {
    match &a.name {
        None if a.json => crate::emit_line(&json(&materials::list()?)?)?,
        None => crate::emit(&materials::list_text(&materials::list()?))?,
        Some(name) if a.json => crate::emit_line(&json(&materials::show(name)?)?)?,
        Some(name) => crate::emit(&materials::show_text(&materials::show(name)?))?,
    }
    Ok(())
}

pub fn design(a: &DesignArgs) -> Result<()> {
    let study = DesignStudy {
        request: DesignStudy::request(a.request.as_deref())?,
        out_dir: a.out_dir.clone(),
        no_optimise: a.no_optimise,
        no_plots: a.no_plots,
        material_file: None,
    };
    let o = design::run(&study)?;
    if a.json {
        crate::emit_line(&json(&o.report)?)?;
    } else {
        crate::emit(&o.text())?;
    }
    Ok(())
}
