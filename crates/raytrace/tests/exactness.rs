//! Exactness on scenes whose answer is known by hand: one inclined plate, plates at exactly 45
//! and 75 deg, a ray along a plate, a ray through a joint, a grazing ray, out-of-plane rays.
//! No plate is missed, none is hit twice, and the plate just left is never hit again.

use ricochet_lattice::Lattice;
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_raytrace::{
    trace, PlugModel, Scene, Segment, SegmentEnd, SegmentKind, Trace, TraceOptions,
};
use ricochet_schonberg::{coefficient_set, trajectory_angles, CoefficientSet, Impact};
use ricochet_units::{deg, mm, Real, Vec3};

const C: Real = 4963.700207242033; // bulk sound speed of alsi10mg-slm (materials crate)

fn lib() -> MaterialLibrary {
    MaterialLibrary::embedded().unwrap()
}

/// A 60 x 40 mm cell with a bumper at z = 0, a rear wall at z = 40 and extra plates.
fn scene(extra: &[(&str, [Real; 2], [Real; 2], Real)]) -> Scene {
    let mut plates = vec![
        r#"{ "name": "bumper", "role": "bumper", "from_mm": [-30, 0], "to_mm": [30, 0], "thickness_mm": 1.0, "material": "alsi10mg-slm" }"#.to_string(),
        r#"{ "name": "rear", "role": "rear_wall", "from_mm": [-30, 40], "to_mm": [30, 40], "thickness_mm": 2.0, "material": "alsi10mg-slm" }"#.to_string(),
    ];
    for (name, a, b, t) in extra {
        plates.push(format!(
            r#"{{ "name": "{name}", "role": "inclined", "from_mm": [{}, {}], "to_mm": [{}, {}], "thickness_mm": {t}, "material": "alsi10mg-slm" }}"#,
            a[0], a[1], b[0], b[1]
        ));
    }
    let text = format!(
        r#"{{ "name": "t", "cell_width_mm": 60, "depth_mm": 40, "plates": [{}], "solid": {{ "extrude_mm": 60 }} }}"#,
        plates.join(",")
    );
    let l = Lattice::from_json(&text, &lib()).unwrap();
    Scene::new(&l, &lib(), SoundSpeed::Bulk).unwrap()
}

/// A plate through `(0, z)` whose surface is inclined `beta` deg from the bumper plane.
fn tilted(
    name: &'static str,
    beta: Real,
    z: Real,
    half_len: Real,
) -> (&'static str, [Real; 2], [Real; 2], Real) {
    let (s, c) = deg(beta).sin_cos();
    (
        name,
        [-half_len * c, z + half_len * s],
        [half_len * c, z - half_len * s],
        1.0,
    )
}

fn cs() -> &'static CoefficientSet {
    coefficient_set("printed").unwrap()
}

fn run(scene: &Scene, angle_deg: Real, azimuth_deg: Real, offset_mm: (Real, Real)) -> Trace {
    let cs = cs();
    let model = PlugModel::default();
    let mut opts = TraceOptions::new(6230.0, 5e-3, 2700.0, cs, &model);
    // Follow every branch, however faint: these tests are about geometry.
    opts.min_energy = 0.0;
    trace(
        scene,
        &opts,
        deg(angle_deg),
        deg(azimuth_deg),
        (mm(offset_mm.0), mm(offset_mm.1)),
    )
    .unwrap()
}

fn name_of<'a>(scene: &'a Scene, s: &Segment) -> Option<&'a str> {
    s.plate.map(|p| scene.solid(p).name.as_str())
}

fn children(t: &Trace, id: u32) -> impl Iterator<Item = &Segment> {
    t.segments.iter().filter(move |s| s.parent == Some(id))
}

/// The segment that ends on `plate`, the only one.
fn only_hit<'a>(scene: &Scene, t: &'a Trace, plate: &str) -> &'a Segment {
    let hits: Vec<_> = t
        .segments
        .iter()
        .filter(|s| name_of(scene, s) == Some(plate))
        .collect();
    assert_eq!(hits.len(), 1, "{plate} hit {} times", hits.len());
    hits[0]
}

/// Every segment stays out of every plate's interior: no plate was passed through unseen.
fn assert_no_plate_missed(scene: &Scene, t: &Trace) {
    for s in &t.segments {
        assert!(s.energy.is_finite() && s.direction.iter().all(|c| c.is_finite()));
        // A ray that leaves one plate inside another (a T joint) meets it at once: that
        // segment has zero length and starts in the joint's shared material.
        if (s.end - s.start).norm() < 1e-12 {
            continue;
        }
        for f in [0.25, 0.5, 0.75] {
            let p = s.start + (s.end - s.start) * f;
            for (k, solid) in scene.panel.solids.iter().enumerate() {
                if let ricochet_lattice::Shape3::Slab { centre, axes, half } = &solid.shape {
                    let d = p - centre;
                    let inside = (0..3).all(|i| d.dot(&axes[i]).abs() < half[i] - 1e-9);
                    assert!(
                        !inside,
                        "segment {} passes inside plate {} ({k})",
                        s.id, solid.name
                    );
                }
            }
        }
        assert!(s.energy.is_finite() && s.direction.iter().all(|c| c.is_finite()));
    }
    assert!(
        (t.budget.total() - 1.0).abs() < 1e-12,
        "budget {:?}",
        t.budget
    );
}

#[test]
fn one_inclined_plate_is_hit_where_and_at_the_angle_the_geometry_says() {
    let beta = 30.0;
    let sc = scene(&[tilted("p", beta, 20.0, 15.0)]);
    for x0 in [-5.0, 0.0, 7.5] {
        let t = run(&sc, 0.0, 0.0, (x0, 0.0));
        assert_no_plate_missed(&sc, &t);
        let hit = only_hit(&sc, &t, "p");
        // Entry face: the centre line z = 20 - x tan(beta) lifted by t/2 / cos(beta).
        let (s, c) = deg(beta).sin_cos();
        let z_in = 20.0 - x0 * s / c - 0.5 / c;
        assert!(
            (hit.end.z * 1e3 - z_in).abs() < 1e-9,
            "{} vs {z_in}",
            hit.end.z * 1e3
        );
        assert!((hit.end.x * 1e3 - x0).abs() < 1e-9);
        assert!((hit.impact_angle.unwrap() - deg(beta)).abs() < 1e-12);
        // The transmitted child leaves the exit face, t / cos(beta) further along the ray,
        // at gamma1 from the normal, on the same side as the incoming ray.
        let tr: Vec<_> = children(&t, hit.id).collect();
        assert_eq!(tr.len(), 1);
        assert_eq!(tr[0].kind, SegmentKind::Transmitted);
        assert!((tr[0].start.z * 1e3 - (z_in + 1.0 / c)).abs() < 1e-9);
        let a = trajectory_angles(
            &Impact::new(deg(beta), 6230.0, C, 1e-3, 5e-3).unwrap(),
            cs(),
        );
        let n = Vec3::new(s, 0.0, c);
        assert!((tr[0].direction.dot(&n) - a.transmitted.cos()).abs() < 1e-12);
        assert!(tr[0].direction.x > 0.0 && tr[0].direction.y == 0.0);
        // It then meets the rear wall and nothing else.
        let next: Vec<_> = children(&t, tr[0].id).collect();
        assert!(next.is_empty());
        assert_eq!(name_of(&sc, tr[0]), Some("rear"));
        assert_eq!(tr[0].end_kind, SegmentEnd::RearWall);
    }
}

#[test]
fn plates_at_exactly_45_and_75_deg_switch_the_branches() {
    let kinds = |beta: Real| {
        let sc = scene(&[tilted("p", beta, 20.0, 12.0)]);
        let t = run(&sc, 0.0, 0.0, (0.0, 0.0));
        assert_no_plate_missed(&sc, &t);
        let hit = only_hit(&sc, &t, "p");
        assert!((hit.impact_angle.unwrap() - deg(beta)).abs() < 1e-12);
        let mut k: Vec<_> = children(&t, hit.id).map(|s| s.kind).collect();
        k.sort_by_key(|k| k.name());
        k
    };
    use SegmentKind::{Ricochet, Transmitted};
    assert_eq!(kinds(44.999), vec![Transmitted]);
    assert_eq!(kinds(45.0), vec![Ricochet, Transmitted]);
    assert_eq!(kinds(74.999), vec![Ricochet, Transmitted]);
    assert_eq!(kinds(75.0), vec![Ricochet]);
}

#[test]
fn a_ray_along_a_plate_meets_its_edge_or_passes_beside_it() {
    // A vertical plate 1 mm thick on x = 10, from z = 10 to z = 30.
    let sc = scene(&[("v", [10.0, 10.0], [10.0, 30.0], 1.0)]);
    // Along the centre line: the ray meets the top edge edge-on and stops there.
    let t = run(&sc, 0.0, 0.0, (10.0, 0.0));
    let hit = only_hit(&sc, &t, "v");
    assert_eq!(hit.end_kind, SegmentEnd::EdgeOn);
    assert!((hit.impact_angle.unwrap() - deg(90.0)).abs() < 1e-12);
    assert!((hit.end.z * 1e3 - 10.0).abs() < 1e-9);
    assert_eq!(children(&t, hit.id).count(), 0);
    assert_no_plate_missed(&sc, &t);
    // 1 um outside the face: it passes beside the plate to the rear wall.
    let t = run(&sc, 0.0, 0.0, (10.501, 0.0));
    assert!(t.segments.iter().all(|s| name_of(&sc, s) != Some("v")));
    assert!(t.rear_wall.reached);
    // Exactly in the face plane: at most one contact, no NaN, the budget closes.
    let t = run(&sc, 0.0, 0.0, (10.5, 0.0));
    assert!(
        t.segments
            .iter()
            .filter(|s| name_of(&sc, s) == Some("v"))
            .count()
            <= 1
    );
    assert_no_plate_missed(&sc, &t);
}

#[test]
fn a_ray_through_a_joint_hits_one_plate_once() {
    // An inverted V (apex toward the bumper) and a V (apex toward the rear wall), both 25 deg.
    let (s, c) = deg(25.0).sin_cos();
    let roof = [
        ("roof-left", [0.0, 8.0], [-12.0 * c, 8.0 + 12.0 * s], 1.0),
        ("roof-right", [0.0, 8.0], [12.0 * c, 8.0 + 12.0 * s], 1.0),
    ];
    let vee = [
        ("vee-left", [0.0, 30.0], [-12.0 * c, 30.0 - 12.0 * s], 1.0),
        ("vee-right", [0.0, 30.0], [12.0 * c, 30.0 - 12.0 * s], 1.0),
    ];
    let sc = scene(&[roof[0], roof[1], vee[0], vee[1]]);
    for x0 in [0.0, 1e-9, -1e-9] {
        let t = run(&sc, 0.0, 0.0, (x0, 0.0));
        assert_no_plate_missed(&sc, &t);
        let names: Vec<_> = t
            .main_path
            .plates
            .iter()
            .map(|&p| sc.solid(p).name.clone())
            .collect();
        // bumper, one roof arm, one vee arm, the rear wall: never both arms of a joint.
        assert_eq!(names.len(), 4, "{names:?}");
        assert!(
            names[1].starts_with("roof") && names[2].starts_with("vee"),
            "{names:?}"
        );
        for a in &t.main_path.impact_angles[1..3] {
            assert!((a.to_degrees() - 25.0).abs() < 3.0, "{names:?} {a}");
        }
    }
    // On the axis the tie goes to the lower index: the left arm.
    let t = run(&sc, 0.0, 0.0, (0.0, 0.0));
    assert_eq!(sc.solid(t.main_path.plates[1]).name, "roof-left");
}

#[test]
fn a_grazing_ray_ricochets_off_the_entry_side_without_hitting_the_plate_again() {
    let sc = scene(&[tilted("g", 89.5, 20.0, 19.0)]);
    let t = run(&sc, 0.0, 0.0, (0.0, 0.0));
    assert_no_plate_missed(&sc, &t);
    let hit = only_hit(&sc, &t, "g");
    assert!((hit.impact_angle.unwrap() - deg(89.5)).abs() < 1e-12);
    let kids: Vec<_> = children(&t, hit.id).collect();
    assert_eq!(kids.len(), 1);
    assert_eq!(kids[0].kind, SegmentKind::Ricochet);
    // It leaves the entry side (back toward the bumper side of the plate) ...
    let (s, c) = deg(89.5).sin_cos();
    let n_in = Vec3::new(s, 0.0, c); // normal along the incoming travel
    assert!(kids[0].direction.dot(&n_in) < 0.0);
    // ... and its next hit is another plate.
    assert_ne!(name_of(&sc, kids[0]), Some("g"));
}

#[test]
fn the_out_of_plane_component_is_kept_in_the_plane_of_incidence() {
    let beta = 35.0;
    let sc = scene(&[tilted("p", beta, 20.0, 15.0)]);
    for az in [20.0, 90.0, 145.0] {
        let t = run(&sc, 30.0, az, (0.0, 0.0));
        assert_no_plate_missed(&sc, &t);
        for s in &t.segments {
            let Some(parent) = s.parent else { continue };
            let p = &t.segments[parent as usize];
            let solid = sc.solid(p.plate.unwrap());
            let n = solid.shape.normal_at(p.end);
            // The child lies in the plane spanned by the incoming ray and the plate normal.
            let plane = p.direction.cross(&n);
            if plane.norm() > 1e-9 {
                assert!(s.direction.dot(&plane.normalize()).abs() < 1e-12);
            }
            // And its angle to the normal is the one the equations give.
            let theta = p.impact_angle.unwrap();
            let a = trajectory_angles(
                &Impact::new(theta, 6230.0, C, solid.thickness, 5e-3).unwrap(),
                cs(),
            );
            let cos_n = s.direction.dot(&n).abs();
            let want = match s.kind {
                SegmentKind::Transmitted => a.transmitted.cos(),
                _ => a.ricochet.sin(),
            };
            assert!((cos_n - want).abs() < 1e-12, "{:?}", s.kind);
        }
    }
}

#[test]
fn a_ray_through_a_t_joint_meets_both_plates_once_each_in_order() {
    // Plate "bar" at 20 deg through (0, 15); plate "leg" from its centre line down at 60 deg.
    let (s, c) = deg(60.0).sin_cos();
    let sc = scene(&[
        tilted("bar", 20.0, 15.0, 15.0),
        ("leg", [0.0, 15.0], [12.0 * c, 15.0 + 12.0 * s], 1.0),
    ]);
    for x0 in [0.0, 0.2, 0.4] {
        let t = run(&sc, 0.0, 0.0, (x0, 0.0));
        assert_no_plate_missed(&sc, &t);
        let names: Vec<_> = t
            .main_path
            .plates
            .iter()
            .map(|&p| sc.solid(p).name.clone())
            .collect();
        assert_eq!(names, ["bumper", "bar", "leg", "rear"], "offset {x0}");
        // Each plate's own normal sets its impact angle.
        assert!((t.main_path.impact_angles[1] - deg(20.0)).abs() < 1e-9);
        // The main path meets each plate once (the leg's ricochet may come back to the bar
        // from the joint: that is another ray).
        let into_leg = &t.segments[t.main_path.segments[2] as usize];
        let n_leg = Vec3::new(-s, 0.0, c);
        let want = into_leg.direction.dot(&n_leg).abs().acos();
        assert!((t.main_path.impact_angles[2] - want).abs() < 1e-9);
    }
}

/// Stress: a 5 um foil and a plate at 88.9 deg: finite numbers, closed budget, no panic.
#[test]
fn foils_and_near_grazing_plates_stay_finite() {
    let (s, c) = deg(60.0).sin_cos();
    let foil = (
        "foil",
        [-10.0 * c, 10.0 + 10.0 * s],
        [10.0 * c, 10.0 - 10.0 * s],
        0.005,
    );
    let sc = scene(&[foil, tilted("steep", 88.9, 28.0, 10.0)]);
    for (a, x) in [
        (0.0, 0.0),
        (30.0, 3.0),
        (60.0, -4.0),
        (88.0, 1.0),
        (-88.0, 0.0),
    ] {
        let t = run(&sc, a, 0.0, (x, 0.0));
        assert_no_plate_missed(&sc, &t);
    }
}
