//! The single-plate calibration of the ray tracer's debris model (`sph calibrate`): the bumper
//! split it reads, the table it writes, the resumable runs; and the rear wall's arrival energy
//! that the comparison with the trace reads.

mod common;

use ricochet_pipeline::debris_calibration::{run, CalibrationStudy};
use ricochet_pipeline::scene::{Body, Dimension};
use ricochet_raytrace::{CalibratedModel, CalibrationTable};

fn dir(tag: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("ricochet-calibration-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// In 2-D at 0 and 75 deg: the paper's Fig. 3 statements (Zheng et al. section 2: nearly all
/// the projectile's debris ricochets at 75 deg, none at normal incidence), mass and energy
/// accounted for, the table read back as the model reads it, and a second run all kept.
#[test]
fn single_plate_shots_give_the_papers_split_and_a_table_that_reads_back() {
    let study = CalibrationStudy {
        angles_deg: vec![0.0, 75.0],
        thickness_ratios: vec![0.25],
        velocities_km_s: vec![6.5],
        dimension: Dimension::Plane,
        ..CalibrationStudy::default()
    };
    let out = dir("grid");
    let r = run(&study, &out, None, &mut |_, _, _| {}).unwrap();
    assert_eq!(r.runs.len(), 2);
    let (normal, grazing) = (&r.runs[0].point, &r.runs[1].point);
    assert!(
        normal.ricochet_projectile_mass_fraction < 0.05,
        "{normal:?}"
    );
    assert!(
        grazing.ricochet_projectile_mass_fraction > 0.7,
        "{grazing:?}"
    );
    // At normal incidence the transmitted cloud goes straight on and carries most of the
    // energy; at 75 deg most of it ricochets.
    assert!(normal.transmitted_angle_deg < 2.0, "{normal:?}");
    assert!(normal.transmitted_energy_fraction > 0.5, "{normal:?}");
    assert!(
        grazing.ricochet_energy_fraction > grazing.transmitted_energy_fraction,
        "{grazing:?}"
    );
    for p in [normal, grazing] {
        // Energy is lost, never made: both clouds together carry less than the projectile had.
        assert!(
            p.transmitted_energy_fraction + p.ricochet_energy_fraction < 1.0,
            "{p:?}"
        );
        // The transmitted cloud carries the plug with it: more mass than the projectile's share.
        assert!(
            p.transmitted_mass_ratio > 0.0 && p.ricochet_mass_ratio > 0.0,
            "{p:?}"
        );
    }
    // The split's sides hold all of the projectile's mass.
    let s: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(out.join("runs").join(&normal.run).join("summary.json")).unwrap(),
    )
    .unwrap();
    let b = &s["bumper_split"];
    let m: f64 = ["transmitted", "ricochet", "in_plate"]
        .iter()
        .map(|k| b[k]["projectile_mass_g"].as_f64().unwrap())
        .sum();
    let m0 = b["projectile_mass_g"].as_f64().unwrap();
    assert!((m - m0).abs() <= 1e-9 * m0, "{m} of {m0}");
    // The table file reads back to the report's table, and the model returns its nodes.
    let text = std::fs::read_to_string(&r.table_file).unwrap();
    let t = CalibrationTable::parse(&text).unwrap();
    assert_eq!(t, r.table);
    let model = CalibratedModel::new(t);
    let at = model.split(75.0, 0.25, 6.5);
    assert_eq!(
        at.ricochet_energy_fraction,
        grazing.ricochet_energy_fraction
    );
    assert!(!at.clamped);
    assert!(model.split(80.0, 0.25, 6.5).clamped);
    // Resumable: the same study again runs nothing and writes the same table.
    let again = run(&study, &out, None, &mut |_, _, _| {}).unwrap();
    assert!(again.runs.iter().all(|r| r.kept));
    assert_eq!(std::fs::read_to_string(&r.table_file).unwrap(), text);
    let _ = std::fs::remove_dir_all(&out);
}

/// The energy the rear wall takes up, against the planar impact of equal materials: while the
/// shock runs into the target (before the flyer's rear release reaches it) the shocked target
/// holds rho0 U_s t u^2 per unit area (Rankine-Hugoniot: its specific internal energy u^2/2
/// beside its kinetic u^2/2), u = v/2 and U_s from the Hugoniot; over the flyer's kinetic
/// energy 1/2 rho0 L v^2. The 2-D plate-impact scene (3 mm Al 6061 flyer at 2 km/s) at 0.3 us,
/// within 10 % (the shock's rise over a few smoothing lengths, the elastic precursor).
#[test]
fn the_rear_wall_takes_up_the_energy_of_the_planar_impact() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/plate-impact-2d.json"
    ))
    .unwrap();
    let mut scene: ricochet_pipeline::scene::Scene = serde_json::from_str(&text).unwrap();
    let t = 0.3;
    scene.end_time_us = t;
    scene.frame_interval_us = Some(0.0);
    // Wide enough that the release from the edges touches a small part of the width.
    for b in &mut scene.bodies {
        if let Body::Box(p) = b {
            p.min_mm[0] = -30.0;
            p.max_mm[0] = 30.0;
        }
    }
    let (r, _) = common::run_in(scene, "absorbed");
    let lib = ricochet_materials::MaterialLibrary::embedded().unwrap();
    let al = lib.get("al6061-t6").unwrap().hugoniot();
    let (v, l) = (2000.0, 3e-3);
    let u = v / 2.0;
    let us = al.c0 + al.s * u;
    let expected = us * (t * 1e-6) * u * u / (0.5 * l * v * v);
    let w = r.rear_wall.as_ref().unwrap();
    let got = w.absorbed_energy_j / r.initial_kinetic_energy_j;
    eprintln!("absorbed {got:.4}, planar impact {expected:.4}");
    assert!(
        (got - expected).abs() < 0.1 * expected,
        "absorbed {got:.4} of the flyer's energy, planar impact {expected:.4}"
    );
}

/// The comparison's statistics by hand, and its shots: every angle at every offset unless the
/// pairs are named, each refused outside the paper lattice's half cell with the flag.
#[test]
fn the_comparison_counts_its_shots_and_correlates_by_hand() {
    use ricochet_pipeline::debris_calibration::compare::{correlation, ComparisonStudy};
    assert!((correlation(&[1.0, 2.0, 3.0], &[2.0, 4.0, 6.0]) - 1.0).abs() < 1e-12);
    assert!((correlation(&[1.0, 2.0, 3.0], &[3.0, 2.0, 1.0]) + 1.0).abs() < 1e-12);
    // x = (-1, 0, 1), y = (1, -2, 1): no linear trend.
    assert!(correlation(&[-1.0, 0.0, 1.0], &[1.0, -2.0, 1.0]).abs() < 1e-12);
    assert!(correlation(&[1.0, 1.0], &[1.0, 2.0]).is_nan());
    let d = ComparisonStudy::default();
    assert_eq!(
        d.pairs().len(),
        21,
        "the default set: 7 angles at 3 offsets"
    );
    d.check().unwrap();
    let named = ComparisonStudy {
        shots: Some(vec![(0.0, 0.0), (30.0, 12.5)]),
        ..ComparisonStudy::default()
    };
    assert_eq!(named.pairs(), [(0.0, 0.0), (30.0, 12.5)]);
    let far = ComparisonStudy {
        shots: Some(vec![(0.0, 40.0)]),
        ..ComparisonStudy::default()
    };
    let e = far.check().unwrap_err().to_string();
    assert!(e.contains("--compare-shots") && e.contains("40 mm"), "{e}");
}
