//! The rear-wall verdict tells a plate joined to the wall, carried by its bulge, from material
//! through the wall.

mod common;

use ricochet_pipeline::check_bench::bench_scene;
use ricochet_pipeline::scene::IntegratorName;

/// The paper's 0-deg shot (5.02 mm at 6.23 km/s) on one cell in 2-D at 0.4 mm, 30 us (the
/// run-time bench's scene at that spacing). The third plate joins the rear wall, its end
/// particles within the wall's thickness; the wall bulges 1.5 mm here, more than three
/// spacings, and carries them past its rear face plus a spacing, intact and joined to the
/// intact wall. Counted as material through the wall they read `fail` with 3.4 g/m "through"
/// (before 2026-12-18). The paper's wall shows no damage at 0 deg and the debris never reaches
/// it (Figure 10(a)): nothing is through.
#[test]
fn a_plate_carried_by_the_bulge_is_not_through_the_wall() {
    let scene = bench_scene("lattice-2d", IntegratorName::Leapfrog, 0.4, true).unwrap();
    let (r, _) = common::run_in(scene, "rear-wall");
    let w = r.rear_wall.expect("a rear wall");
    eprintln!("{} {w:?}", r.verdict);
    // The rule is exercised: the bulge carries the joint more than a spacing past the face.
    assert!(w.max_bulge_mm > 0.4, "{w:?}");
    assert!(!w.perforated, "{w:?}");
    assert_eq!(w.mass_through_g, 0.0, "{w:?}");
    assert_ne!(r.verdict, "fail");
}
