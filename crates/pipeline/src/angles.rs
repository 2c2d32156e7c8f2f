//! `angles`: the transmitted and ricochet debris-cloud angles of one oblique impact, and the
//! angle relations figure (the paper's Figure 4).

use std::path::Path;

use ricochet_materials::MaterialLibrary;
use ricochet_schonberg::{coefficient_set, trajectory_angles, Impact};
use ricochet_units::{deg, km_s, mm, to_deg, to_km_s, Real};
use serde::{Deserialize, Serialize};

use crate::error::{message, Result};
use crate::figures;
use crate::inputs::{bounded, positive, MAX_LENGTH_MM, MAX_VELOCITY_KM_S};

/// The plate material and the trajectory equations' settings, as a user names them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MaterialChoice {
    /// Target (plate) material key or database name.
    pub material: String,
    /// Explicit sound speed C (km/s), overriding the material's.
    pub sound_speed_km_s: Option<Real>,
    /// Which sound speed of the material is C.
    pub sound_speed_definition: String,
    /// Trajectory coefficient set.
    pub coefficients: String,
}

/// One impact, in the engineer's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnglesInput {
    pub angle_deg: Real,
    pub velocity_km_s: Real,
    pub thickness_mm: Real,
    pub diameter_mm: Real,
    pub material: MaterialChoice,
}

/// The angles of one impact (the `angles --json` schema).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AnglesReport {
    pub incidence_deg: Real,
    pub transmitted_deg: Real,
    pub ricochet_deg: Real,
    pub regime: &'static str,
    pub warnings: Vec<String>,
    pub warning_codes: Vec<&'static str>,
    pub v_over_c: Real,
    pub t_over_d: Real,
    pub velocity_km_s: Real,
    pub sound_speed_km_s: Real,
    pub sound_speed_definition: String,
    pub material: String,
    pub coefficients: String,
}

/// The sound speed (m/s) and its definition's name for a material choice.
pub fn resolve(lib: &MaterialLibrary, m: &MaterialChoice) -> Result<(Real, String)> {
    crate::inputs::sound_speed(
        lib,
        &m.material,
        m.sound_speed_km_s,
        ("--sound-speed", "--sound-speed-definition"),
        &m.sound_speed_definition,
    )
}

/// The trajectory angles of one impact.
pub fn angles(a: &AnglesInput) -> Result<AnglesReport> {
    let lib = MaterialLibrary::embedded()?;
    let (c, def) = resolve(&lib, &a.material)?;
    let set = coefficient_set(&a.material.coefficients)?;
    if !(a.angle_deg.is_finite() && (0.0..90.0).contains(&a.angle_deg)) {
        return Err(message(format!(
            "--angle = {} deg is outside the allowed range [0, 90) deg",
            a.angle_deg
        )));
    }
    bounded("--velocity", a.velocity_km_s, MAX_VELOCITY_KM_S, "km/s")?;
    bounded("--thickness", a.thickness_mm, MAX_LENGTH_MM, "mm")?;
    bounded("--diameter", a.diameter_mm, MAX_LENGTH_MM, "mm")?;
    let impact = Impact::new(
        deg(a.angle_deg),
        km_s(a.velocity_km_s),
        c,
        mm(a.thickness_mm),
        mm(a.diameter_mm),
    )?;
    let r = trajectory_angles(&impact, set);
    Ok(AnglesReport {
        incidence_deg: a.angle_deg,
        transmitted_deg: to_deg(r.transmitted),
        ricochet_deg: to_deg(r.ricochet),
        regime: r.regime.name(),
        warnings: r.warning_messages(),
        warning_codes: r.warnings.iter().map(|w| w.code()).collect(),
        v_over_c: impact.v_over_c(),
        t_over_d: impact.t_over_d(),
        velocity_km_s: a.velocity_km_s,
        sound_speed_km_s: to_km_s(c),
        sound_speed_definition: def,
        material: a.material.material.clone(),
        coefficients: set.name.clone(),
    })
}

impl AnglesReport {
    /// The text form.
    pub fn text(&self) -> String {
        let mut s = format!("incidence        {:8.3} deg\n", self.incidence_deg);
        s += &format!(
            "transmitted      {:8.3} deg from the plate normal\n",
            self.transmitted_deg
        );
        s += &format!(
            "ricochet         {:8.3} deg from the plate surface\n",
            self.ricochet_deg
        );
        s += &format!("regime           {}\n", self.regime);
        s += &format!(
            "V/C              {:8.4}   (C = {:.3} km/s, {} sound speed of {})\n",
            self.v_over_c, self.sound_speed_km_s, self.sound_speed_definition, self.material
        );
        s += &format!("t/d              {:8.4}\n", self.t_over_d);
        s += &format!("coefficients     {}\n", self.coefficients);
        for w in &self.warnings {
            s += &format!("warning: {w}\n");
        }
        s
    }
}

/// The angle relations figure: angles against incidence for several t/d at one velocity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AnglePlotInput {
    pub velocity_km_s: Real,
    pub t_over_d: Vec<Real>,
    pub material: MaterialChoice,
    /// The most curves the plot takes (two per t/d).
    pub max_curves: usize,
}

/// Draws the angle relations figure to `out` (.png or .svg).
pub fn angle_plot(a: &AnglePlotInput, out: &Path) -> Result<()> {
    let lib = MaterialLibrary::embedded()?;
    let (c, def) = resolve(&lib, &a.material)?;
    let set = coefficient_set(&a.material.coefficients)?;
    positive("--velocity", a.velocity_km_s, "km/s")?;
    if a.t_over_d.is_empty() || a.t_over_d.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        return Err(message(format!(
            "--t-over-d = {:?} must be positive numbers",
            a.t_over_d
        )));
    }
    figures::check_curves("--t-over-d", 2 * a.t_over_d.len(), a.max_curves)?;
    let chart = figures::angle_chart(set, km_s(a.velocity_km_s), c, &def, &a.t_over_d)?;
    figures::write_line_chart(&chart, out)
}
