//! The Whipple shields a lattice is compared with (the paper's Figure 29: aluminium Whipples of
//! the same total thickness and of the same areal density), the lattice's own thickness and
//! areal density, and NNO's critical diameter of a Whipple.

use ricochet_ballistic::{whipple_limit, Equation, Impact, WhippleShield};
use ricochet_materials::MaterialLibrary;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::error::{message, Result};
use crate::inputs::lattice_file;

/// The comparison Whipples' plates (the paper: "traditional 6061 aluminum alloy Whipple").
pub const WHIPPLE_MATERIAL: &str = "al6061-t6";

/// A comparison Whipple.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonWhipple {
    pub name: String,
    pub material: String,
    pub bumper_thickness_mm: Real,
    pub spacing_mm: Real,
    pub wall_thickness_mm: Real,
    pub total_thickness_mm: Real,
    pub areal_density_kg_m2: Real,
    /// NNO critical diameter (mm) at each curve point's velocity and angle.
    pub nno_mm: Vec<Option<Real>>,
    /// The SPH sweep's critical diameters at the same points, when it was run.
    pub sph_mm: Option<Vec<Option<Real>>>,
    /// Mean over 3-8 km/s of (shield / this Whipple - 1), percent; the paper's +29.1 %.
    pub mean_change_nno_percent: Option<Real>,
    pub mean_change_sph_percent: Option<Real>,
}

/// A lattice's total thickness (bumper front face to rear-wall rear face, mm) and areal
/// density (kg/m2: every plate's section area times its density over the cell width; the
/// joints' overlaps, about t^2 each, counted twice: about 3 % on the paper lattice).
pub fn lattice_mass(lattice: &str) -> Result<(Real, Real)> {
    let f = lattice_file(lattice)?;
    Ok((
        same_thickness_whipple(lattice)?.total_thickness_mm,
        areal_density_kg_m2(&f, &MaterialLibrary::embedded()?)?,
    ))
}

/// A lattice file's areal density (kg/m2), as [`lattice_mass`] counts it, its materials from
/// `lib`.
pub fn areal_density_kg_m2(
    f: &ricochet_lattice::LatticeFile,
    lib: &MaterialLibrary,
) -> Result<Real> {
    let mut mass = 0.0;
    for p in &f.plates {
        let (dx, dz) = (p.to_mm[0] - p.from_mm[0], p.to_mm[1] - p.from_mm[1]);
        mass += (dx * dx + dz * dz).sqrt()
            * 1e-3
            * p.thickness_mm
            * 1e-3
            * lib.get(&p.material)?.density;
    }
    Ok(mass / (f.cell_width_mm * 1e-3))
}

/// The Whipple of the lattice's bumper and rear wall at its depth, in 6061.
pub fn same_thickness_whipple(lattice: &str) -> Result<ComparisonWhipple> {
    let f = lattice_file(lattice)?;
    let find = |role| {
        f.plates
            .iter()
            .find(|p| p.role == role)
            .ok_or_else(|| message(format!("the lattice {lattice} has no {role:?} plate")))
    };
    let b = find(ricochet_lattice::Role::Bumper)?;
    let w = find(ricochet_lattice::Role::RearWall)?;
    let spacing = (w.from_mm[1] - 0.5 * w.thickness_mm) - (b.from_mm[1] + 0.5 * b.thickness_mm);
    whipple(
        "same total thickness",
        b.thickness_mm,
        spacing,
        w.thickness_mm,
    )
}

fn whipple(name: &str, tb: Real, s: Real, tw: Real) -> Result<ComparisonWhipple> {
    let rho = MaterialLibrary::embedded()?.get(WHIPPLE_MATERIAL)?.density;
    Ok(ComparisonWhipple {
        name: name.into(),
        material: WHIPPLE_MATERIAL.into(),
        bumper_thickness_mm: tb,
        spacing_mm: s,
        wall_thickness_mm: tw,
        total_thickness_mm: tb + s + tw,
        areal_density_kg_m2: rho * (tb + tw) * 1e-3,
        nno_mm: Vec::new(),
        sph_mm: None,
        mean_change_nno_percent: None,
        mean_change_sph_percent: None,
    })
}

/// The Whipple of the lattice's depth whose two plates (in the ratio of the lattice's bumper
/// and rear wall) carry the lattice's whole areal density.
pub fn same_areal_density_whipple(lattice: &str) -> Result<ComparisonWhipple> {
    let t = same_thickness_whipple(lattice)?;
    let (_, areal) = lattice_mass(lattice)?;
    let k = areal / t.areal_density_kg_m2;
    let (tb, tw) = (t.bumper_thickness_mm * k, t.wall_thickness_mm * k);
    whipple("same areal density", tb, t.total_thickness_mm - tb - tw, tw)
}

/// NNO's critical diameter (mm) of a Whipple: [(bumper mm, material), (wall mm, material)],
/// the stand-off (mm), the projectile's material, velocity (km/s) and angle (deg).
pub(crate) fn nno_mm(
    plates: [(Real, &str); 2],
    spacing_mm: Real,
    projectile: &str,
    v: Real,
    a: Real,
) -> Option<Real> {
    let lib = MaterialLibrary::embedded().ok()?;
    let (b, w) = (lib.get(plates[0].1).ok()?, lib.get(plates[1].1).ok()?);
    let p = lib.get(projectile).ok()?;
    whipple_limit(
        Equation::Nno,
        &WhippleShield {
            bumper_thickness: plates[0].0 * 1e-3,
            bumper_density: b.density,
            spacing: spacing_mm * 1e-3,
            wall_thickness: plates[1].0 * 1e-3,
            wall_density: w.density,
            wall_yield: w.yield_strength,
        },
        &Impact {
            velocity: v * 1e3,
            obliquity: a.to_radians(),
            projectile_density: p.density,
        },
    )
    .ok()
    .map(|l| l.diameter * 1e3)
}
