//! The savings of the solver on the 2-D paper lattice at 0 and 30 deg: a run with sleeping
//! particles and the run without give the same rear-wall verdict and the same energy history
//! within a stated tolerance.

use ricochet_pipeline::scene::Dimension;
use ricochet_pipeline::sph_check::{run_scene, CheckReport, LatticeShot, SceneRun};

/// The paper's shot at `angle_deg` (5.02 mm at 6.23 / 6.33 km/s), 0.4 mm spacing (2.4
/// particles through the thinnest plate: a coarse, quick run; the comparison needs the same
/// scene twice, not the finest), 30 us, with `solver.sleep` as given.
fn run(angle_deg: f64, sleep: bool) -> (CheckReport, Vec<(f64, f64)>) {
    let mut scene = LatticeShot {
        lattice: "zheng2025".into(),
        angle_deg,
        velocity_km_s: if angle_deg == 0.0 { 6.23 } else { 6.33 },
        diameter_mm: 5.02,
        offset_mm: 0.0,
        projectile_material: "al6061-paper".into(),
        dimension: Dimension::Plane,
        particle_spacing_mm: Some(0.4),
        end_time_us: None,
        cells: Default::default(),
        allow_thin: true,
    }
    .scene()
    .unwrap();
    scene.solver.sleep = sleep;
    let dir = std::env::temp_dir().join(format!(
        "ricochet-savings-{}-{angle_deg}-{sleep}",
        std::process::id()
    ));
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
        .filter(|&k| head[k].starts_with("kinetic_j_body"))
        .collect();
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|c| c.parse().unwrap()).collect();
            (v[0], kinetic.iter().map(|&k| v[k]).sum())
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (r, rows)
}

#[test]
fn sleeping_keeps_the_lattice_verdict_and_energy_history() {
    for angle in [0.0, 30.0] {
        let ((full, hf), (slept, hs)) = rayon::join(|| run(angle, false), || run(angle, true));
        eprintln!(
            "{angle} deg: without sleeping {} ({:.1} s, {:.4} g/m through), with {} ({:.1} s, \
             {:.4} g/m, {:.1} % of particle-steps asleep)",
            full.verdict,
            full.wall_time_s,
            full.rear_wall.as_ref().map_or(0.0, |w| w.mass_through_g),
            slept.verdict,
            slept.wall_time_s,
            slept.rear_wall.as_ref().map_or(0.0, |w| w.mass_through_g),
            100.0 * slept.slept_fraction
        );
        assert_eq!(full.stop_reason, "completed");
        assert_eq!(slept.stop_reason, "completed");
        assert_eq!(full.verdict, slept.verdict, "{angle} deg");
        assert!(slept.slept_fraction > 0.05, "{}", slept.slept_fraction);
        assert_eq!(full.slept_fraction, 0.0);
        // The kinetic energy history: every row within 2e-3 of the initial kinetic energy of
        // the run without sleeping (twice the solver's energy-budget bound, 1e-3). A sleeper
        // misses only tolerance-sized (1e-6) forces, but the debris amplifies differences:
        // measured 7e-6 at 0 deg and 8.4e-4 at 30 deg (2026-12-17).
        assert_eq!(hf.len(), hs.len());
        let k0 = hf[0].1;
        let worst = hf
            .iter()
            .zip(&hs)
            .map(|(a, b)| (b.1 - a.1).abs() / k0)
            .fold(0.0, f64::max);
        eprintln!(
            "{angle} deg: kinetic energy history differs by at most {worst:.2e} of the initial"
        );
        assert!(worst < 2e-3, "{angle} deg: {worst:.2e}");
    }
}
