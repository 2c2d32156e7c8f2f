//! The calibrated debris model: its table's checks (each bad field named), interpolation
//! between the SPH runs, the edges, the regimes, and the children's energy.

use ricochet_raytrace::{
    CalibratedModel, CalibrationTable, DebrisModel, ImpactContext, RaytraceError,
};
use ricochet_schonberg::Regime;
use ricochet_units::deg;

fn table() -> serde_json::Value {
    let point = |a: f64, td: f64, te: f64, re: f64| {
        serde_json::json!({
            "incidence_deg": a, "thickness_over_diameter": td, "speed_km_s": 6.0,
            "transmitted_mass_ratio": 2.0, "transmitted_energy_fraction": te,
            "transmitted_angle_deg": 10.0, "transmitted_spread_deg": 30.0,
            "ricochet_mass_ratio": 0.5, "ricochet_spread_deg": 45.0,
            "ricochet_energy_fraction": re, "ricochet_angle_deg": 20.0,
            "ricochet_projectile_mass_fraction": 0.3, "run": format!("a{a}-td{td}")
        })
    };
    serde_json::json!({
        "format": "ricochet-debris-calibration/1",
        "about": "test",
        "provenance": {
            "command": "by hand", "results_version": 5, "dimension": "3d",
            "plate_material": "p", "projectile_material": "q", "diameter_mm": 5.0,
            "particles_through_plate": 3.0, "read_at": "end"
        },
        "incidence_deg": [0.0, 60.0],
        "thickness_over_diameter": [0.2, 0.4],
        "speed_km_s": [6.0],
        "points": [
            point(0.0, 0.2, 0.8, 0.0), point(0.0, 0.4, 0.6, 0.02),
            point(60.0, 0.2, 0.4, 0.4), point(60.0, 0.4, 0.2, 0.3)
        ]
    })
}

fn parse(v: &serde_json::Value) -> Result<CalibrationTable, RaytraceError> {
    CalibrationTable::parse(&v.to_string())
}

#[test]
fn the_shipped_table_reads() {
    let m = CalibratedModel::embedded().unwrap();
    let t = &m.table;
    assert!(t.points.len() >= 20, "{} points", t.points.len());
    // Fig. 3 of Zheng et al. (section 2), which the SPH reproduces: the ricochet takes about
    // half the projectile's debris at 60 deg and nearly all at 75 deg, little at normal
    // incidence, for plates as thin as the paper's (t/d up to 0.4: on thicker ones the
    // projectile's own ejecta come back out of the crater) at every speed of the grid.
    for p in t.points.iter().filter(|p| p.thickness_over_diameter <= 0.4) {
        let f = p.ricochet_projectile_mass_fraction;
        match p.incidence_deg as i64 {
            0 => assert!(f < 0.1, "{p:?}"),
            60 => assert!((0.25..=0.75).contains(&f), "{p:?}"),
            75 => assert!(f > 0.7, "{p:?}"),
            _ => {}
        }
    }
}

#[test]
fn bad_tables_are_refused_with_the_field() {
    let mut v = table();
    v["format"] = "other/1".into();
    assert!(parse(&v).unwrap_err().to_string().contains("format"));
    let mut v = table();
    v["incidence_deg"] = serde_json::json!([60.0, 0.0]);
    assert!(parse(&v)
        .unwrap_err()
        .to_string()
        .contains("strictly increasing"));
    let mut v = table();
    v["points"][1]["transmitted_energy_fraction"] = (-0.1).into();
    let e = parse(&v).unwrap_err().to_string();
    assert!(
        e.contains("transmitted_energy_fraction") && e.contains("-0.1"),
        "{e}"
    );
    let mut v = table();
    v["points"].as_array_mut().unwrap().pop();
    assert!(parse(&v).unwrap_err().to_string().contains("3 points"));
    let mut v = table();
    v["points"][3]["incidence_deg"] = 0.0.into();
    v["points"][3]["thickness_over_diameter"] = 0.2.into();
    assert!(parse(&v).unwrap_err().to_string().contains("twice"));
    let mut v = table();
    v["points"][0]["speed_km_s"] = 5.0.into();
    assert!(parse(&v)
        .unwrap_err()
        .to_string()
        .contains("not on the grid"));
}

/// Bilinear between the nodes (by hand: the cell's centre is the mean of its corners), the
/// edges' values outside, flagged as clamped.
#[test]
fn the_model_interpolates_between_runs_and_holds_the_edges() {
    let m = CalibratedModel::new(parse(&table()).unwrap());
    let s = m.split(0.0, 0.2, 6.0);
    assert_eq!(s.transmitted_energy_fraction, 0.8);
    assert!(!s.clamped);
    let c = m.split(30.0, 0.3, 6.0);
    assert!((c.transmitted_energy_fraction - 0.5).abs() < 1e-12, "{c:?}");
    assert!((c.ricochet_energy_fraction - 0.18).abs() < 1e-12, "{c:?}");
    let e = m.split(70.0, 0.5, 8.0);
    assert!(e.clamped);
    assert!((e.transmitted_energy_fraction - 0.2).abs() < 1e-12, "{e:?}");
}

/// The children carry the table's energy (mass times speed squared), and only the clouds the
/// regime has.
#[test]
fn children_carry_the_tables_energy_in_the_regimes_clouds() {
    let m = CalibratedModel::new(parse(&table()).unwrap());
    let ctx = |theta: f64, regime| ImpactContext {
        incidence: deg(theta),
        regime,
        speed: 6000.0,
        plate_density: 2670.0,
        plate_thickness: 1e-3,
        crossed_thickness: 1.5e-3,
        projectile_density: 2700.0,
        projectile_diameter: 5e-3,
        ray_mass: 1.0,
        cloud_diameter: 5e-3,
    };
    let o = m.outcome(&ctx(60.0, Regime::TransmissionAndRicochet));
    let (t, r) = (o.transmitted.unwrap(), o.ricochet.unwrap());
    // t/d = 0.3 (the crossed thickness): halfway between 0.4 and 0.2.
    assert!((t.energy_ratio() - 0.3).abs() < 1e-12, "{t:?}");
    assert!((r.energy_ratio() - 0.35).abs() < 1e-12, "{r:?}");
    assert!((t.mass_ratio - 2.0).abs() < 1e-12);
    // The children spread at the table's half-angles.
    assert!((t.spread - 30f64.to_radians().tan()).abs() < 1e-12, "{t:?}");
    assert!((r.spread - 1.0).abs() < 1e-12, "{r:?}");
    let o = m.outcome(&ctx(30.0, Regime::Transmission));
    assert!(o.ricochet.is_none() && o.transmitted.is_some());
    assert_eq!(m.name(), "calibrated");
}

/// A spread cloud meets a plate as the sphere of its areal density: twice the diameter at the
/// same mass is a quarter of the areal density, four times the plate (by hand); twice the mass
/// at that diameter halves it again. At the first impact it is the plate over the projectile.
#[test]
fn a_spread_cloud_meets_the_plate_as_the_sphere_of_its_areal_density() {
    let mut c = ImpactContext {
        incidence: 0.0,
        regime: Regime::Transmission,
        speed: 6000.0,
        plate_density: 2670.0,
        plate_thickness: 1e-3,
        crossed_thickness: 1e-3,
        projectile_density: 2700.0,
        projectile_diameter: 5e-3,
        ray_mass: 1.0,
        cloud_diameter: 5e-3,
    };
    assert!((ricochet_raytrace::equivalent_ratio(&c) - 0.2).abs() < 1e-12);
    c.cloud_diameter = 10e-3;
    assert!((ricochet_raytrace::equivalent_ratio(&c) - 0.8).abs() < 1e-12);
    c.ray_mass = 2.0;
    assert!((ricochet_raytrace::equivalent_ratio(&c) - 0.4).abs() < 1e-12);
}
