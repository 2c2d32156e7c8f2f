//! Loading and validation of lattice files.

use super::*;
use ricochet_units::Vec3;

fn lib() -> MaterialLibrary {
    MaterialLibrary::embedded().unwrap()
}

/// A two-plate minimal lattice with one extra plate spliced in.
fn with_plates(extra: &str, solid: &str) -> String {
    format!(
        r#"{{ "name": "t", "cell_width_mm": 40.0, "depth_mm": 30.0,
        "plates": [
          {{ "name": "bumper", "role": "bumper", "from_mm": [-20, 0], "to_mm": [20, 0], "thickness_mm": 1.0, "material": "alsi10mg-slm" }},
          {{ "name": "rear", "role": "rear_wall", "from_mm": [-20, 30], "to_mm": [20, 30], "thickness_mm": 2.0, "material": "alsi10mg-slm" }}
          {extra}
        ],
        "solid": {solid} }}"#
    )
}

fn plate(name: &str, from: [f64; 2], to: [f64; 2], t: f64) -> String {
    format!(
        r#", {{ "name": "{name}", "role": "inclined", "from_mm": [{}, {}], "to_mm": [{}, {}], "thickness_mm": {t}, "material": "alsi10mg-slm" }}"#,
        from[0], from[1], to[0], to[1]
    )
}

fn load(text: &str) -> Result<Lattice, LatticeError> {
    Lattice::from_json(text, &lib())
}

fn err(text: &str) -> String {
    load(text).unwrap_err().to_string()
}

#[test]
fn the_paper_lattice_loads_and_is_mirror_symmetric() {
    let l = Lattice::zheng2025(&lib()).unwrap();
    assert_eq!(l.name, "zheng2025");
    assert_eq!(l.repeat, (3, 3));
    assert!((l.cell_width - 0.0755).abs() < 1e-15);
    assert!((l.depth - 0.075).abs() < 1e-15);
    assert!(l.unmirrored_plate().is_none());
    // Bumper, five inclined pairs, side pair, rear wall (paper section 2).
    let count = |r: Role| l.plates.iter().filter(|p| p.role == r).count();
    assert_eq!(count(Role::Bumper), 1);
    assert_eq!(count(Role::Inclined), 10);
    assert_eq!(count(Role::Side), 2);
    assert_eq!(count(Role::RearWall), 1);
    // The inclinations of the analytic design (docs/analytic-design.md), to the file's rounding.
    for (name, deg) in [
        ("p1-right", 20.0),
        ("p2-right", 52.934),
        ("p3-right", 64.764),
        ("side-right", 90.0),
    ] {
        let p = &l.plates[l.plate_index(name).unwrap()];
        assert!((p.inclination().to_degrees() - deg).abs() < 2e-3, "{name}");
    }
    // p3 is connected to the rear wall: its lower end is on the rear wall's centre line.
    let p3 = &l.plates[l.plate_index("p3-right").unwrap()];
    assert!((p3.from.y.max(p3.to.y) - l.depth).abs() < 1e-9);
}

#[test]
fn the_revolved_paper_lattice_builds_cones_and_discs() {
    let text = include_str!("../../../data/lattices/zheng2025-revolved.json");
    let l = load(text).unwrap();
    assert_eq!(l.solid, Solid::Revolve { segments: 64 });
    let panel = l.panel();
    // One shell per mirror pair plus the two discs: 6 pairs + bumper + rear wall.
    assert_eq!(panel.solids.len(), 8);
    for s in &panel.solids {
        let Shape3::Revolved { pieces, .. } = &s.shape else {
            panic!("not revolved")
        };
        assert_eq!(pieces.len(), 64);
    }
}

#[test]
fn a_panel_repeats_cells_and_keeps_one_copy_of_shared_plates() {
    let l = Lattice::zheng2025(&lib()).unwrap();
    let panel = l.panel();
    // 3 cells along x, the y repeat is one long extrusion; nothing of this section is shared.
    assert_eq!(panel.solids.len(), 3 * l.plates.len());
    let ((x0, x1), (y0, y1)) = panel.extent;
    assert!((x1 - x0 - 3.0 * 0.0755).abs() < 1e-12);
    assert!((y1 - y0 - 3.0 * 0.0755).abs() < 1e-12);
    assert!((panel.front_z + 0.958e-3 / 2.0).abs() < 1e-12);
    // A cell-edge plate shared by two neighbours is built once.
    let text = with_plates(
        r#", { "name": "edge", "role": "side", "from_mm": [20, 0], "to_mm": [20, 30], "thickness_mm": 1.0, "material": "alsi10mg-slm" },
             { "name": "edge2", "role": "side", "from_mm": [-20, 0], "to_mm": [-20, 30], "thickness_mm": 1.0, "material": "alsi10mg-slm" }"#,
        r#"{ "extrude_mm": 10 }, "repeat": { "nx": 2, "ny": 1 }"#,
    );
    let panel = load(&text).unwrap().panel();
    assert_eq!(panel.solids.len(), 2 * 4 - 1);
}

#[test]
fn bad_plates_are_rejected_naming_the_plate() {
    let ext = r#"{ "extrude_mm": 10 }"#;
    let e = err(&with_plates(&plate("z", [1.0, 5.0], [1.0, 5.0], 1.0), ext));
    assert!(e.contains("plate `z`") && e.contains("zero length"), "{e}");
    let e = err(&with_plates(&plate("t", [0.0, 5.0], [5.0, 10.0], 0.0), ext));
    assert!(
        e.contains("plate `t`") && e.contains("thickness_mm = 0"),
        "{e}"
    );
    let e = err(&with_plates(
        &plate("o", [0.0, 5.0], [25.0, 10.0], 1.0),
        ext,
    ));
    assert!(
        e.contains("plate `o`") && e.contains("outside the cell"),
        "{e}"
    );
    let e = err(&with_plates(
        &plate("m", [0.0, 5.0], [5.0, 10.0], 1.0).replace("alsi10mg-slm", "unobtainium"),
        ext,
    ));
    assert!(e.contains("plate `m`") && e.contains("unobtainium"), "{e}");
}

#[test]
fn overlaps_beyond_joints_are_rejected_and_joints_are_not() {
    let ext = r#"{ "extrude_mm": 10 }"#;
    // Crossing plates (an X) share material away from any end.
    let x =
        plate("a", [-10.0, 5.0], [10.0, 15.0], 1.0) + &plate("b", [-10.0, 15.0], [10.0, 5.0], 1.0);
    let e = err(&with_plates(&x, ext));
    assert!(e.contains("`a` and `b` overlap"), "{e}");
    // Two parallel plates closer than their half thicknesses.
    let p =
        plate("a", [-10.0, 5.0], [10.0, 5.0], 1.0) + &plate("b", [-10.0, 5.6], [10.0, 5.6], 1.0);
    assert!(err(&with_plates(&p, ext)).contains("overlap"));
    // A plate lying along another after their joint.
    let v =
        plate("a", [0.0, 10.0], [10.0, 10.0], 1.0) + &plate("b", [0.0, 10.0], [10.0, 10.4], 1.0);
    assert!(err(&with_plates(&v, ext)).contains("overlap"));
    // A short thick plate laid along another, joined to it at both ends (the discs around
    // the two joints cover it whole; found by the stress battery).
    let both =
        plate("a", [0.0, 10.0], [-6.0, 14.0], 3.0) + &plate("b", [0.0, 10.1], [-6.0, 14.0], 3.0);
    let e = err(&with_plates(&both, ext));
    assert!(e.contains("at both ends"), "{e}");
    // A V joint, a T joint on the bumper and an end-to-end butt joint are fine.
    let ok = plate("a", [0.0, 20.0], [-10.0, 10.0], 1.0)
        + &plate("b", [0.0, 20.0], [10.0, 10.0], 1.0)
        + &plate("c", [15.0, 0.0], [15.0, 10.0], 1.0)
        + &plate("d", [-18.0, 25.0], [-8.0, 25.0], 1.0)
        + &plate("e", [-8.0, 25.0], [2.0, 25.0], 1.0);
    load(&with_plates(&ok, ext)).unwrap();
}

#[test]
fn structural_and_solid_errors_name_the_field() {
    let e = err(
        r#"{ "name": "t", "cell_width_mm": 40, "depth_mm": 30, "plates": [
        { "name": "b", "role": "bumper", "from_mm": [-20, 0], "to_mm": [20, 0], "thickness_mm": 1, "material": "alsi10mg-slm" }],
        "solid": { "extrude_mm": 10 } }"#,
    );
    assert!(e.contains("rear_wall"), "{e}");
    let e = err(&with_plates("", r#"{ "extrude_mm": 10, "revolve": true }"#));
    assert!(e.contains("`solid`"), "{e}");
    let e = err(&with_plates("", r#"{ "extrude_mm": -1 }"#));
    assert!(e.contains("solid.extrude_mm") && e.contains("-1"), "{e}");
    let e = err(&with_plates(
        "",
        r#"{ "revolve": true }, "repeat": { "nx": 2, "ny": 2 }"#,
    ));
    assert!(e.contains("repeat"), "{e}");
    let e = err(&with_plates("", r#"{ "revolve": true, "segments": 3 }"#));
    assert!(e.contains("solid.segments"), "{e}");
    let e = err(&with_plates(
        &plate("lonely", [2.0, 5.0], [8.0, 10.0], 1.0),
        r#"{ "revolve": true }"#,
    ));
    assert!(e.contains("lonely") && e.contains("mirror"), "{e}");
    let e = err(&with_plates("", r#"{ "extrude_mm": 10 }, "cell": 3"#));
    assert!(e.contains("unknown field"), "{e}");
    let e = err(&with_plates("", r#"{ "extrude_mm": 10 }"#).replace("40.0", "0"));
    assert!(e.contains("cell_width_mm"), "{e}");
}

/// The point-in-solid query that fills plates with particles: a point on the bumper's mid-plane
/// is inside, one half a thickness plus a hair off it is not, and the 2-D, extruded and revolved
/// forms agree on the section plane.
#[test]
fn point_in_solid_follows_the_plate_faces() {
    let l = load(&with_plates("", r#"{ "extrude_mm": 40 }"#)).unwrap();
    let panel = l.panel();
    let bumper = l.plate_index("bumper").unwrap();
    let at = |x: f64, z: f64| panel.solid_at(Vec3::new(mm(x), 0.0, mm(z)));
    assert_eq!(at(3.0, 0.0), Some(bumper));
    assert_eq!(at(3.0, 0.499), Some(bumper));
    assert_eq!(at(3.0, 0.501), None);
    assert_eq!(at(3.0, 15.0), None, "the void between the plates");
    assert!(at(0.0, 30.99).is_some() && at(0.0, 31.01).is_none());
    let p = &l.plates[bumper];
    assert!(p.section_contains(Vec2::new(mm(19.9), mm(0.4)), 0.0));
    assert!(!p.section_contains(Vec2::new(mm(20.1), mm(0.0)), 0.0));
    assert!(p.section_contains(Vec2::new(mm(50.0), mm(0.0)), mm(40.0)));
    let r = load(&with_plates("", r#"{ "revolve": true }"#)).unwrap();
    let panel = r.panel();
    let inside = |x: f64, y: f64, z: f64| panel.solid_at(Vec3::new(mm(x), mm(y), mm(z)));
    assert!(
        inside(10.0, 10.0, 0.3).is_some(),
        "off the section plane, within radius 20"
    );
    assert!(
        inside(15.0, 15.0, 0.3).is_none(),
        "radius 21.2 lies beyond the disc"
    );
    assert!(
        inside(0.0, 0.0, 30.0).is_some(),
        "on the axis of the rear wall"
    );
}
