//! Helpers the pipeline's run tests share: a scene run in a temporary folder with its kinetic
//! energy history, and the comparison of two histories.

use ricochet_pipeline::scene::Scene;
use ricochet_pipeline::sph_check::{run_scene, CheckReport, SceneRun};

/// Runs `scene` in a fresh temporary folder: the report and the total kinetic energy per
/// history row (the observer's columns: the whole scene's, also in a mirrored run).
pub fn run_in(scene: Scene, tag: &str) -> (CheckReport, Vec<(f64, f64)>) {
    let dir = std::env::temp_dir().join(format!("ricochet-savings-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let r = run_scene(
        &SceneRun {
            scene,
            out_dir: dir.clone(),
            restart: false,
            max_particles: 1_000_000,
        },
        None,
        None,
    )
    .unwrap();
    // The total kinetic energy per history row (the sum over the bodies' columns).
    let csv = std::fs::read_to_string(dir.join("history.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let kinetic: Vec<usize> = (0..head.len())
        .filter(|&k| head[k] == "kinetic_j_projectile_material" || head[k] == "kinetic_j_shield")
        .collect();
    assert_eq!(kinetic.len(), 2, "{head:?}");
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            (v[0], kinetic.iter().map(|&k| v[k]).sum())
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (r, rows)
}

/// The largest difference between two kinetic energy histories of the same rows, over the
/// first one's initial kinetic energy.
#[allow(dead_code)] // not every test file compares histories
pub fn worst_difference(a: &[(f64, f64)], b: &[(f64, f64)]) -> f64 {
    assert_eq!(a.len(), b.len());
    let k0 = a[0].1;
    a.iter()
        .zip(b)
        .map(|(x, y)| (y.1 - x.1).abs() / k0)
        .fold(0.0, f64::max)
}
