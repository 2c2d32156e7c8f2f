//! Kept SPH runs: a study that runs many scenes (`sph validate`, `sph bench`, the design
//! check's SPH stage) runs each into its own folder, reuses one finished there before for the
//! same scene, and reads the kinetic-energy history back from its `history.csv`.

use std::path::Path;
use std::sync::atomic::AtomicBool;

use ricochet_units::Real;

use crate::error::Result;
use crate::scene::Scene;
use crate::sph_check::{run_scene, SceneRun, MAX_PARTICLES};

/// A finished run's summary, when `dir` holds one for the same scene.
pub fn finished(dir: &Path, scene: &Scene) -> Option<serde_json::Value> {
    let s: Scene =
        serde_json::from_str(&std::fs::read_to_string(dir.join("scene.json")).ok()?).ok()?;
    if s != scene.resolved() {
        return None;
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).ok()?).ok()?;
    matches!(v.get("stop_reason")?.as_str()?, "completed" | "settled").then_some(v)
}

/// Runs `scene` into `dir`, or reuses the run of the same scene finished there: (the summary
/// as JSON, whether it was reused). The caller judges the summary's `stop_reason`.
pub fn run_kept(
    dir: &Path,
    scene: &Scene,
    stop: Option<&AtomicBool>,
) -> Result<(serde_json::Value, bool)> {
    if let Some(v) = finished(dir, scene) {
        return Ok((v, true));
    }
    let r = run_scene(
        &SceneRun {
            scene: scene.clone(),
            out_dir: dir.to_path_buf(),
            restart: false,
            max_particles: MAX_PARTICLES,
        },
        stop,
        None,
    )?;
    Ok((serde_json::to_value(&r)?, false))
}

/// (time us, kinetic energy of projectile material and shield as a fraction of the first row)
/// from a lattice check's `history.csv`; empty without one.
pub fn kinetic_history(dir: &Path) -> Vec<(Real, Real)> {
    let Ok(text) = std::fs::read_to_string(dir.join("history.csv")) else {
        return Vec::new();
    };
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap_or_default().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n);
    let (Some(kp), Some(ks)) = (
        col("kinetic_j_projectile_material"),
        col("kinetic_j_shield"),
    ) else {
        return Vec::new();
    };
    let rows: Vec<(Real, Real)> = lines
        .filter_map(|l| {
            let c: Vec<Real> = l.split(',').filter_map(|x| x.parse().ok()).collect();
            (c.len() > kp.max(ks)).then(|| (c[0], c[kp] + c[ks]))
        })
        .collect();
    let k0 = rows.first().map_or(0.0, |r| r.1);
    if k0 <= 0.0 {
        return Vec::new();
    }
    rows.into_iter().map(|(t, k)| (t, k / k0)).collect()
}

/// The kinetic-energy fractions at 10, 20 and 30 us (the first rows at or after them).
pub fn kinetic_fractions(dir: &Path) -> [Option<Real>; 3] {
    let h = kinetic_history(dir);
    let at = |t: Real| h.iter().find(|r| r.0 >= t - 1e-6).map(|r| r.1);
    [at(10.0), at(20.0), at(30.0)]
}
