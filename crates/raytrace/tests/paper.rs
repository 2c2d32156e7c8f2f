//! The paper's lattice: the traced angles of Zheng et al. section 2 (Fig. 6), symmetry, the
//! energy budget over random impacts, and sweeps.
//!
//! The Figure 6 tests check the reconstruction, not an independent prediction: the paper gives
//! no plate thicknesses, and the embedded lattice's were inferred from these very angles
//! (docs/lattice-format.md, docs/analytic-design.md). They hold the tracer and the
//! reconstruction to the figure; agreement with it says nothing about the tracer's accuracy.

use proptest::prelude::*;
use ricochet_lattice::{Lattice, Shape3};
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_raytrace::{sweep, trace, PlugModel, Scene, SweepSpec, Trace, TraceOptions};
use ricochet_schonberg::coefficient_set;
use ricochet_units::{deg, mm, Real};
use std::sync::OnceLock;

fn scene() -> &'static Scene {
    static S: OnceLock<Scene> = OnceLock::new();
    S.get_or_init(|| {
        let lib = MaterialLibrary::embedded().unwrap();
        Scene::new(&Lattice::zheng2025(&lib).unwrap(), &lib, SoundSpeed::Bulk).unwrap()
    })
}

fn revolved() -> &'static Scene {
    static S: OnceLock<Scene> = OnceLock::new();
    S.get_or_init(|| {
        let lib = MaterialLibrary::embedded().unwrap();
        let text = include_str!("../../../data/lattices/zheng2025-revolved.json");
        Scene::new(
            &Lattice::from_json(text, &lib).unwrap(),
            &lib,
            SoundSpeed::Bulk,
        )
        .unwrap()
    })
}

static MODEL: OnceLock<PlugModel> = OnceLock::new();

/// Test 1 of the paper's Table 1: 5 mm Al projectile (2.7 g/cm3) at 6.23 km/s.
fn opts() -> TraceOptions<'static> {
    let model = MODEL.get_or_init(PlugModel::default);
    TraceOptions::new(
        6230.0,
        5e-3,
        2700.0,
        coefficient_set("printed").unwrap(),
        model,
    )
}

fn run(sc: &Scene, angle: Real, offset: Real) -> Trace {
    trace(sc, &opts(), deg(angle), 0.0, (mm(offset), 0.0)).unwrap()
}

fn main_path(sc: &Scene, t: &Trace) -> Vec<(String, Real)> {
    t.main_path
        .plates
        .iter()
        .zip(&t.main_path.impact_angles)
        .map(|(&p, a)| (sc.solid(p).name.clone(), a.to_degrees()))
        .collect()
}

/// Zheng et al. section 2 / Fig. 6a (the reconstruction's check, see the module doc): at normal
/// incidence the debris meets the inclined plates at
/// 20, 50 and 51 deg and the side plate at 65 deg, ending about 45 deg off the incidence
/// direction. Tolerance 3 deg: the paper's own spread between its theory and its test at the
/// first inclined plate (23 vs 20 deg, section 3), since the ray tracer follows that theory.
#[test]
fn normal_incidence_follows_figure_6a() {
    for sc in [scene(), revolved()] {
        let t = run(sc, 0.0, 0.0);
        let path = main_path(sc, &t);
        let want = [("p1", 20.0), ("p2", 50.0), ("p3", 51.0), ("side", 65.0)];
        assert!(path.len() >= 5, "{path:?}");
        assert!(path[0].0 == "bumper" && path[0].1.abs() < 1e-9, "{path:?}");
        for ((name, angle), (want_name, want_angle)) in path[1..5].iter().zip(want) {
            assert!(name.starts_with(want_name), "{path:?}");
            assert!((angle - want_angle).abs() < 3.0, "{path:?}");
        }
        let defl = t.main_path.final_deflection.to_degrees();
        assert!((defl - 45.0).abs() < 3.0, "{defl}");
        assert!(t.rear_wall.reached);
    }
}

/// Fig. 6b (the reconstruction's check): at 30 deg the debris meets the first inclined plate at about 50 deg; the paper also
/// says the transmitted cloud then crosses the later plates at small angles and reaches the rear
/// wall after five layers at 32 deg from its normal (section 3.3, 3 deg as above).
#[test]
fn thirty_degrees_follows_figure_6b() {
    let sc = scene();
    let t = run(sc, 30.0, 0.0);
    let path = main_path(sc, &t);
    assert!(
        path[1].0.starts_with("p1") && (path[1].1 - 50.0).abs() < 3.0,
        "{path:?}"
    );
    let last = path.last().unwrap();
    assert!(last.0.starts_with("rear_wall"), "{path:?}");
    assert_eq!(
        path.len() - 1,
        5,
        "five layers, the bumper the first: {path:?}"
    );
    assert!((last.1 - 32.0).abs() < 3.0, "{path:?}");
    for (_, a) in &path[2..path.len() - 1] {
        assert!(
            *a < 45.0,
            "no ricochet after plate 1 on the transmitted path: {path:?}"
        );
    }
}

/// Fig. 6c (the reconstruction's check): at 60 deg the bumper ricochets and the debris meets plate 1 at about 70 deg.
#[test]
fn sixty_degrees_follows_figure_6c() {
    let sc = scene();
    let t = run(sc, 60.0, 0.0);
    let path = main_path(sc, &t);
    assert!(
        path[1].0.starts_with("p1") && (path[1].1 - 70.0).abs() < 3.0,
        "{path:?}"
    );
    let bumper_children: Vec<_> = t.segments.iter().filter(|s| s.parent == Some(0)).collect();
    assert!(bumper_children.iter().any(|s| s.kind.name() == "ricochet"));
}

/// The paper's worst case is about 30 deg (section 2: "a critical condition"; tests 2 and
/// section 5.1: 30-40 deg is the critical range). On the axis, the rear-wall normal energy at 30
/// deg exceeds that at 0 and 60 deg.
#[test]
fn thirty_degrees_is_the_critical_incidence_on_the_axis() {
    let e = |a: Real| run(scene(), a, 0.0).rear_wall.normal_energy;
    assert!(
        e(30.0) > e(0.0) && e(30.0) > e(60.0),
        "{} {} {}",
        e(0.0),
        e(30.0),
        e(60.0)
    );
}

/// The cell is mirror-symmetric: (angle, offset) and (-angle, -offset) give the same scores.
/// An impact point off the bumper (the revolved cell is round) is refused, naming the field.
#[test]
fn an_impact_point_off_the_bumper_is_refused() {
    let e = trace(revolved(), &opts(), 0.0, 0.0, (mm(37.0), mm(37.0))).unwrap_err();
    assert!(
        e.to_string().contains("offset_mm") && e.to_string().contains("bumper"),
        "{e}"
    );
    let e = trace(scene(), &opts(), 0.0, 0.0, (mm(500.0), 0.0)).unwrap_err();
    assert!(e.to_string().contains("offset_mm"), "{e}");
}

#[test]
fn mirror_images_trace_the_same() {
    for (a, x) in [(0.0, 7.0), (30.0, 0.0), (45.0, 12.5), (60.0, -22.0)] {
        let (p, q) = (run(scene(), a, x), run(scene(), -a, -x));
        assert!((p.rear_wall.normal_energy - q.rear_wall.normal_energy).abs() < 1e-12);
        assert!((p.main_path.final_deflection - q.main_path.final_deflection).abs() < 1e-9);
        assert_eq!(p.segment_count, q.segment_count);
    }
}

/// Sweeps are independent of the thread count (each tree is traced on its own).
#[test]
fn a_sweep_does_not_depend_on_the_thread_count() {
    let spec = SweepSpec {
        angles: (0..=75).step_by(15).map(|a| deg(a as Real)).collect(),
        offsets_x: (-6..=6).map(|i| mm(5.0 * i as Real)).collect(),
        offsets_y: vec![0.0],
        azimuth: 0.0,
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let a = one.install(|| sweep(scene(), &opts(), &spec)).unwrap();
    let b = sweep(scene(), &opts(), &spec).unwrap();
    assert_eq!(a, b);
    // The paper's impact-offset study (0, 12.5, 22 mm at 0 deg) lies on this grid's 0 row
    // except 12.5 and 22; those are checked by trace directly.
    for x in [0.0, 12.5, 22.0] {
        let t = run(scene(), 0.0, x);
        assert!(t.rear_wall.normal_energy < run(scene(), 30.0, 0.0).rear_wall.normal_energy);
    }
}

fn inside_any_slab(sc: &Scene, p: ricochet_units::Vec3) -> Option<String> {
    sc.panel.solids.iter().find_map(|s| match &s.shape {
        Shape3::Slab { centre, axes, half } => {
            let d = p - centre;
            (0..3)
                .all(|i| d.dot(&axes[i]).abs() < half[i] - 1e-9)
                .then(|| s.name.clone())
        }
        _ => None,
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    /// Random impacts on the paper panel: no segment passes through a plate unseen, energies are
    /// finite and never grow down the tree, the budget closes to round-off.
    #[test]
    fn random_impacts_miss_no_plate_and_close_the_budget(
        angle in -80.0..80.0_f64, az in -180.0..180.0_f64, x in -37.0..37.0_f64, y in -37.0..37.0_f64
    ) {
        let t = trace(scene(), &opts(), deg(angle), deg(az), (mm(x), mm(y))).unwrap();
        prop_assert!((t.budget.total() - 1.0).abs() < 1e-12);
        for s in &t.segments {
            prop_assert!(s.energy.is_finite() && s.energy >= 0.0);
            if let Some(p) = s.parent {
                prop_assert!(s.energy <= t.segments[p as usize].energy * (1.0 + 1e-12));
            }
            // A transmitted ray cut at a joint with the rear wall starts on the wall's face,
            // inside the joint: it has zero length and meets the wall at once.
            if (s.end - s.start).norm() < 1e-9 {
                continue;
            }
            for f in [0.2, 0.5, 0.8] {
                let p = s.start + (s.end - s.start) * f;
                prop_assert!(inside_any_slab(scene(), p).is_none(), "segment {} inside {:?}", s.id, inside_any_slab(scene(), p));
            }
        }
        let r = trace(revolved(), &opts(), deg(angle), deg(az), (mm(x * 0.7), mm(y * 0.7))).unwrap();
        prop_assert!((r.budget.total() - 1.0).abs() < 1e-12);
    }

    /// Stress: extreme speeds (0.1-30 km/s), projectile sizes (0.1-20 mm), near-grazing
    /// incidence, any azimuth, anywhere on the panel: the trace finishes with finite numbers
    /// and a closed budget, or returns an error naming the field; it never panics.
    #[test]
    fn extreme_impacts_stay_finite(
        v in 0.1..30.0_f64, d in 0.1..20.0_f64, angle in -88.9..88.9_f64,
        az in -180.0..180.0_f64, x in -113.0..113.0_f64, y in -113.0..113.0_f64,
    ) {
        let model = MODEL.get_or_init(PlugModel::default);
        let o = TraceOptions::new(v * 1e3, d * 1e-3, 2700.0, coefficient_set("printed").unwrap(), model);
        let t = trace(scene(), &o, deg(angle), deg(az), (mm(x), mm(y))).unwrap();
        prop_assert!((t.budget.total() - 1.0).abs() < 1e-12);
        prop_assert!(t.rear_wall.normal_energy.is_finite() && t.rear_wall.normal_energy <= 1.0);
        prop_assert!(t.main_path.final_deflection.is_finite());
    }
}
