//! The shots a user names (`sph lattice`, `sph whipple`) as scenes: the projectile placed on
//! its path at the default stand-off, the shield at the default spacing (three particles
//! through the thinnest plate of a lattice; a Whipple's bumper and wall each at their own), the
//! default end times.

use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::error::{Context, Result};
use crate::format::{
    Body, Dimension, LatticeBody, LatticeCells, ProjectileBody, Scene, Solver, WhippleBody,
    SCENE_FORMAT,
};
use crate::input::lattice_file;

/// The thinnest plate of a named lattice (mm).
pub fn thinnest_plate_mm(lattice: &str) -> Result<Real> {
    Ok(thinnest_mm(&lattice_file(lattice)?))
}

/// The thinnest plate of a lattice file (mm; infinite without plates).
pub fn thinnest_mm(f: &ricochet_lattice::LatticeFile) -> Real {
    f.plates
        .iter()
        .map(|p| p.thickness_mm)
        .fold(Real::INFINITY, Real::min)
}

/// Three particles through the thinnest plate, rounded down to 0.001 mm: the coarsest spacing
/// the thin-plate rule accepts (docs/lattice-check.md, the convergence study).
pub fn default_spacing_mm(thinnest_mm: Real) -> Real {
    (thinnest_mm / 3.0 * 1e3).floor() / 1e3
}

/// Particles through a Whipple's rear wall by default, the plate whose response is the
/// verdict. From the convergence study on 32 near-limit dev shots at 3, 6, 9, 12 and 16
/// (docs/lattice-check.md, "Convergence in the wall's resolution"): the wall's bulge is within
/// 10 % of the 16-particle run's on 9 of 16 held walls at 12 (median 9 %), on 1 of 17 at 6
/// (median 36 %); the calls agree with 16's on 29 of 32 at 12 and 28 at 6. Median 12 s a shot.
pub const WALL_PARTICLES: Real = 12.0;

/// The wall's spacing (mm) for `particles` through `thickness_mm`, rounded down to 0.001 mm.
pub fn wall_spacing_mm(thickness_mm: Real, particles: Real) -> Real {
    (thickness_mm / particles * 1e3).floor() / 1e3
}

/// Particles across the projectile's diameter in an r-z run, at least. Near the axis the ring
/// masses are light and a coarse projectile jets: the Whipple shot of docs/lattice-check.md
/// (3.175 mm sphere at 6.9 km/s on 0.787 mm) left the bumper with a 1.16-1.28 V axial jet at 12
/// particles across, 0.98 V at 24 and 0.975 V at 36 (3-D: 1.005 V).
pub const AXI_PROJECTILE_PARTICLES: Real = 24.0;

/// Particles across the projectile's diameter in 2-D and 3-D, at least: a small projectile
/// (a ballistic-limit search tries them) stays resolved. The paper's 5.02 mm sphere has 15.7
/// across at the 2-D lattice's 0.319 mm and 6.7 at the 3-D check's 0.75 mm.
pub const PROJECTILE_PARTICLES: [Real; 2] = [8.0, 6.0];

/// The projectile's spacing (mm) for a shield at `dx` mm: at most its diameter over
/// [`AXI_PROJECTILE_PARTICLES`] in r-z, over [`PROJECTILE_PARTICLES`] in 2-D and 3-D, rounded
/// down to 0.001 mm.
pub fn projectile_spacing_mm(diameter_mm: Real, dx: Real, dimension: Dimension) -> Real {
    let across = match dimension {
        Dimension::Axi => AXI_PROJECTILE_PARTICLES,
        Dimension::Plane => PROJECTILE_PARTICLES[0],
        Dimension::Three => PROJECTILE_PARTICLES[1],
    };
    dx.min((diameter_mm / across * 1e3).floor() / 1e3)
}

/// `sph lattice`: a lattice and an impact, in the engineer's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LatticeShot {
    pub lattice: String,
    pub angle_deg: Real,
    pub velocity_km_s: Real,
    pub diameter_mm: Real,
    pub offset_mm: Real,
    pub projectile_material: String,
    pub dimension: Dimension,
    /// `None`: three particles through the thinnest plate.
    pub particle_spacing_mm: Option<Real>,
    /// `None`: 30 us (the paper's kinetic energy is nearly gone by 27-33 us at 0 deg).
    pub end_time_us: Option<Real>,
    pub cells: LatticeCells,
    /// Accept plates with fewer than 3 particles through them (coarse 3-D runs).
    #[serde(default)]
    pub allow_thin: bool,
}

impl LatticeShot {
    pub fn scene(&self) -> Result<Scene> {
        let lattice = if self.dimension == Dimension::Axi && self.lattice == "zheng2025" {
            "zheng2025-revolved".to_string()
        } else {
            self.lattice.clone()
        };
        let dx = match self.particle_spacing_mm {
            Some(d) => d,
            None => default_spacing_mm(thinnest_plate_mm(&lattice).context("the lattice")?),
        };
        let name = format!(
            "{lattice} {} deg {} km/s {} mm offset {} mm ({})",
            self.angle_deg,
            self.velocity_km_s,
            self.diameter_mm,
            self.offset_mm,
            self.dimension.name()
        );
        let projectile = projectile(
            &self.projectile_material,
            self.diameter_mm,
            self.velocity_km_s,
            self.angle_deg,
            self.offset_mm,
            projectile_spacing_mm(self.diameter_mm, dx, self.dimension),
        );
        let shield = Body::Lattice(LatticeBody {
            name: "lattice".into(),
            lattice,
            cells: self.cells,
            particle_spacing_mm: dx,
        });
        let end = self.end_time_us.unwrap_or(30.0);
        shot_scene(
            name,
            self.dimension,
            end,
            self.allow_thin,
            projectile,
            shield,
        )
    }
}

/// The projectile of a shot: in the x-z plane, aimed `offset_mm` along x, at the default
/// stand-off, at particle spacing `dx` (mm).
fn projectile(
    material: &str,
    diameter_mm: Real,
    speed_km_s: Real,
    angle_deg: Real,
    offset_mm: Real,
    dx: Real,
) -> ProjectileBody {
    ProjectileBody {
        name: "projectile".into(),
        material: material.into(),
        diameter_mm,
        speed_km_s,
        angle_deg,
        azimuth_deg: 0.0,
        offset_mm,
        offset_y_mm: 0.0,
        standoff_mm: None,
        particle_spacing_mm: dx,
    }
}

/// A projectile and a shield as a checked scene with the default solver settings.
fn shot_scene(
    name: String,
    dimension: Dimension,
    end_time_us: Real,
    allow_thin: bool,
    projectile: ProjectileBody,
    shield: Body,
) -> Result<Scene> {
    let s = Scene {
        format: SCENE_FORMAT.into(),
        name,
        dimension,
        end_time_us,
        frame_interval_us: None,
        history_interval_us: None,
        allow_thin,
        ascii_frames: false,
        solver: Solver::default(),
        materials: Default::default(),
        material_file: None,
        bodies: vec![Body::Projectile(projectile), shield],
    };
    s.check()?;
    Ok(s)
}

/// `sph whipple`: a Whipple shield and an impact.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WhippleShot {
    pub bumper_thickness_mm: Real,
    pub spacing_mm: Real,
    pub wall_thickness_mm: Real,
    pub bumper_material: String,
    pub wall_material: String,
    pub projectile_material: String,
    pub diameter_mm: Real,
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub dimension: Dimension,
    /// The bumper's spacing (mm), and the wall's when `wall_particle_spacing_mm` is `None`;
    /// `None`: three particles through the bumper.
    pub particle_spacing_mm: Option<Real>,
    /// The wall's spacing (mm); `None`: `particle_spacing_mm` when that is given, else
    /// [`WALL_PARTICLES`] through the wall.
    #[serde(default)]
    pub wall_particle_spacing_mm: Option<Real>,
    pub end_time_us: Option<Real>,
    /// `None`: four projectile diameters plus the stand-off (the debris cloud's spread).
    pub radius_mm: Option<Real>,
    #[serde(default)]
    pub allow_thin: bool,
}

impl WhippleShot {
    pub fn scene(&self) -> Result<Scene> {
        // Each plate at the spacing its own thickness needs: a thin bumper no longer puts its
        // spacing on a thick wall (nor a thin wall its spacing on the bumper).
        let dx = match self.particle_spacing_mm {
            Some(d) => d,
            None => default_spacing_mm(self.bumper_thickness_mm),
        };
        let wall_dx = match (self.wall_particle_spacing_mm, self.particle_spacing_mm) {
            (Some(d), _) => d,
            (None, Some(d)) => d,
            (None, None) => wall_spacing_mm(self.wall_thickness_mm, WALL_PARTICLES),
        };
        // The debris crosses the stand-off at about the impact speed; then the wall responds
        // for a few of its own wave transits.
        let v = self.velocity_km_s.max(0.1);
        let end = self.end_time_us.unwrap_or(
            (1.5 * (self.spacing_mm + self.bumper_thickness_mm) / v
                + 10.0 * self.diameter_mm / v
                + 5.0)
                .ceil(),
        );
        let name = format!(
            "whipple {}/{}/{} mm, {} mm at {} km/s ({})",
            self.bumper_thickness_mm,
            self.spacing_mm,
            self.wall_thickness_mm,
            self.diameter_mm,
            self.velocity_km_s,
            self.dimension.name()
        );
        let projectile = projectile(
            &self.projectile_material,
            self.diameter_mm,
            self.velocity_km_s,
            self.angle_deg,
            0.0,
            projectile_spacing_mm(self.diameter_mm, dx, self.dimension),
        );
        let shield = Body::Whipple(WhippleBody {
            name: "whipple".into(),
            bumper_material: self.bumper_material.clone(),
            bumper_thickness_mm: self.bumper_thickness_mm,
            wall_material: self.wall_material.clone(),
            wall_thickness_mm: self.wall_thickness_mm,
            spacing_mm: self.spacing_mm,
            radius_mm: self
                .radius_mm
                .unwrap_or(4.0 * self.diameter_mm + self.spacing_mm),
            particle_spacing_mm: dx,
            wall_particle_spacing_mm: (wall_dx != dx).then_some(wall_dx),
        });
        shot_scene(
            name,
            self.dimension,
            end,
            self.allow_thin,
            projectile,
            shield,
        )
    }
}

/// A single plate and an oblique impact (`sph calibrate`): how one impact divides the debris,
/// the ray tracer's debris model per impact. The plate is a block of `plate_thickness_mm`, its
/// struck face on z = 0, reaching three projectile diameters up-range and across and eight
/// down-range (the ricochet runs along it); the projectile comes in the x-z plane at `angle_deg`
/// from the normal toward +x.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlateShot {
    pub plate_thickness_mm: Real,
    pub plate_material: String,
    pub projectile_material: String,
    pub diameter_mm: Real,
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    /// 2-D plane strain or 3-D (r-z only at 0 deg).
    pub dimension: Dimension,
    /// `None`: three particles through the plate.
    pub particle_spacing_mm: Option<Real>,
    /// `None`: the contact plus six projectile transits at the impact speed, when the clouds
    /// have left the plate.
    pub end_time_us: Option<Real>,
    #[serde(default)]
    pub allow_thin: bool,
}

impl PlateShot {
    pub fn scene(&self) -> Result<Scene> {
        let dx = self
            .particle_spacing_mm
            .unwrap_or_else(|| default_spacing_mm(self.plate_thickness_mm));
        let d = self.diameter_mm;
        let v = self.velocity_km_s.max(0.1);
        let end = self
            .end_time_us
            .unwrap_or(((6.0 * d + 4.0 * dx) / v * 10.0).ceil() / 10.0);
        // Whole spacings, so the block is symmetric about y = 0 particle for particle and the
        // run models its half (`solver.mirror` auto).
        let whole = |l: Real| (l / dx).ceil() * dx;
        let (lo, hi, w) = (-whole(3.0 * d), whole(8.0 * d), whole(3.0 * d));
        let (min_mm, max_mm) = match self.dimension {
            Dimension::Three => (vec![lo, -w, 0.0], vec![hi, w, self.plate_thickness_mm]),
            Dimension::Plane => (vec![lo, 0.0], vec![hi, self.plate_thickness_mm]),
            Dimension::Axi => (vec![0.0, 0.0], vec![4.0 * d, self.plate_thickness_mm]),
        };
        let plate = Body::Box(crate::format::BoxBody {
            name: "plate".into(),
            material: self.plate_material.clone(),
            min_mm,
            max_mm,
            velocity_km_s: None,
            role: crate::format::BodyRole::Bumper,
            particle_spacing_mm: dx,
        });
        let name = format!(
            "plate {} mm {}, {} mm {} at {} km/s, {} deg ({})",
            self.plate_thickness_mm,
            self.plate_material,
            d,
            self.projectile_material,
            self.velocity_km_s,
            self.angle_deg,
            self.dimension.name()
        );
        let projectile = projectile(
            &self.projectile_material,
            d,
            self.velocity_km_s,
            self.angle_deg,
            0.0,
            projectile_spacing_mm(d, dx, self.dimension),
        );
        shot_scene(
            name,
            self.dimension,
            end,
            self.allow_thin,
            projectile,
            plate,
        )
    }
}
