//! Studies travel: a sweep description survives JSON, and slices run from the description
//! alone (as another process would run them) give exactly the cells of the whole sweep.

use ricochet_pipeline::inputs::lattice_file;
use ricochet_pipeline::trace::{run_sweep, Physics, SweepStudy, TraceLimits};

#[test]
fn a_sweep_runs_in_slices_from_its_json_description() {
    let study = SweepStudy {
        lattice_name: "zheng2025".into(),
        lattice: lattice_file("zheng2025").unwrap(),
        angles_deg: vec![0.0, 20.0, 40.0, 60.0],
        offsets_mm: vec![-10.0, 0.0, 7.5],
        offsets_y_mm: vec![0.0],
        azimuth_deg: 0.0,
        physics: Physics::default(),
        limits: TraceLimits::default(),
    };
    let text = serde_json::to_string(&study).unwrap();
    let worker: SweepStudy = serde_json::from_str(&text).unwrap();
    assert_eq!(worker, study);
    let whole = run_sweep(&study, None, None).unwrap().report;
    let mut cells = worker.run_range(0..5).unwrap();
    cells.extend(worker.run_range(5..worker.len()).unwrap());
    assert_eq!(cells.len(), whole.cells.len());
    for (c, w) in cells.iter().zip(&whole.cells) {
        // Bit for bit: each trace is independent of where and with whom it runs.
        assert_eq!(c.normal_energy, w.normal_energy_fraction);
        assert_eq!(c.segments, w.segments);
        assert_eq!(c.reached, w.reached);
    }
    assert!(worker.run_range(0..worker.len() + 1).is_err());
}

/// A ballistic-limit study with a user's materials file travels with it (its JSON) and hands
/// the file to every run's scene, whose library then knows the user's material.
#[test]
fn a_blc_study_carries_its_materials_file_into_each_run() {
    use ricochet_pipeline::blc::{BlcShield, BlcStudy};
    use ricochet_pipeline::scene::Dimension;
    let file = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/examples/steel-4340-materials.json");
    let mut study = BlcStudy::new(
        BlcShield::Whipple {
            bumper_thickness_mm: 1.0,
            spacing_mm: 20.0,
            wall_thickness_mm: 2.0,
            bumper_material: "al6061-t6".into(),
            wall_material: "al6061-t6".into(),
        },
        Dimension::Axi,
    );
    study.projectile_material = "steel-4340".into();
    study.material_file = Some(ricochet_pipeline::inputs::material_file(&file).unwrap());
    let back: BlcStudy = serde_json::from_str(&serde_json::to_string(&study).unwrap()).unwrap();
    assert_eq!(back, study);
    let scene = back.scene(6.0, 0.0, 2.0).unwrap();
    assert_eq!(scene.material_file, study.material_file);
    let lib = scene.library().unwrap();
    assert!((lib.get("steel-4340").unwrap().density - 7810.0).abs() < 1e-9);
}
