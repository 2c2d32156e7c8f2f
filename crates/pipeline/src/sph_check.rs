//! `sph run`, `sph lattice`, `sph whipple`: a scene (from a file, or built from a lattice or a
//! Whipple shield and an impact) run by the scene crate with the debris diagnostics, beside
//! the ray tracer's predicted impact angles.

use std::sync::atomic::AtomicBool;

use ricochet_units::Real;

pub use ricochet_scene::run::{
    CheckReport, CloudReport, Extent, Hole, MeasuredAngle, SceneRun, MAX_PARTICLES,
};
pub use ricochet_scene::shots::{
    default_spacing_mm, projectile_spacing_mm, thinnest_mm, thinnest_plate_mm, wall_spacing_mm,
    LatticeShot, PlateShot, WhippleShot, AXI_PROJECTILE_PARTICLES, PROJECTILE_PARTICLES,
    WALL_PARTICLES,
};
use ricochet_scene::{Body, Scene};

use crate::error::Result;
use crate::inputs::lattice_file;

/// Runs a scene with the diagnostics and the ray tracer's angles beside the measured ones.
/// `stop` (Ctrl-C) ends it after the current step with a checkpoint and the summary;
/// `progress` gets (time, end time, steps).
pub fn run_scene<'a>(
    r: &'a SceneRun,
    stop: Option<&'a AtomicBool>,
    progress: Option<&'a mut dyn FnMut(Real, Real, u64)>,
) -> Result<CheckReport> {
    Ok(ricochet_scene::run::run_scene(
        r,
        &traced_angles,
        stop,
        progress,
    )?)
}

/// The ray tracer's main-path impact angles (plate name, deg) for the scene's lattice shot.
fn traced_angles(scene: &Scene) -> Vec<(String, Real)> {
    let (Some(p), Some(l)) = (
        scene.projectile(),
        scene.bodies.iter().find_map(|b| match b {
            Body::Lattice(l) => Some(l),
            _ => None,
        }),
    ) else {
        return Vec::new();
    };
    let Ok(file) = lattice_file(&l.lattice) else {
        return Vec::new();
    };
    let study = crate::trace::TraceStudy {
        lattice_name: l.lattice.clone(),
        lattice: file,
        angle_deg: p.angle_deg,
        azimuth_deg: p.azimuth_deg,
        offset_mm: p.offset_mm,
        offset_y_mm: p.offset_y_mm,
        physics: crate::trace::Physics {
            velocity_km_s: p.speed_km_s,
            diameter_mm: p.diameter_mm,
            projectile_material: p.material.clone(),
            material_file: scene.material_file.clone(),
            ..crate::trace::Physics::default()
        },
        svg: None,
        png: None,
        limits: Default::default(),
    };
    match crate::trace::run_trace(&study) {
        Ok(t) => t
            .report
            .main_path
            .plates
            .iter()
            .cloned()
            .zip(t.report.main_path.impact_angles_deg.iter().copied())
            .collect(),
        Err(_) => Vec::new(),
    }
}
