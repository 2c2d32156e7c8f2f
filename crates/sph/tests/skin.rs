//! The pair list's Verlet skin changes the cost of a run, not its physics (`sim/skin.rs`): the
//! pass checks the true support, and the r-z axis band and the block steps' bins use the
//! support, not the list. Runs with different skins agree to round-off.

mod common;

use ricochet_sph::{ArtificialStress, Options, Simulation, Skin};

const DX: f64 = 0.25e-3;

/// A 2 mm x 4 mm Al 6061-T6 flyer at 3 km/s on a 20 mm x 4 mm bar, elastic-plastic with
/// artificial stress; in r-z the same section as a cylinder on the axis, flying along it.
fn impact(skin: Skin, axi: bool) -> Simulation<2> {
    let (mut p, mat) = common::flyer_on_bar([8, 16], DX, 3000.0, [80, 16], DX);
    if axi {
        // (x, y) -> (r, z) = (y, x): the flyer moves along the axis.
        for i in 0..p.len() {
            p.x[i].swap(0, 1);
            p.v[i].swap(0, 1);
            p.mass[i] *= std::f64::consts::TAU * p.x[i][0];
        }
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(DX)),
        axisymmetric: axi,
        skin,
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o).unwrap()
}

/// The largest difference of the positions (m) and of the speeds (m/s) of two runs.
fn difference(a: &Simulation<2>, b: &Simulation<2>) -> (f64, f64) {
    let (pa, pb) = (&a.particles, &b.particles);
    let mut d = (0.0f64, 0.0f64);
    for i in 0..pa.len() {
        for k in 0..2 {
            d.0 = d.0.max((pa.x[i][k] - pb.x[i][k]).abs());
            d.1 = d.1.max((pa.v[i][k] - pb.v[i][k]).abs());
        }
    }
    d
}

#[test]
fn the_skin_changes_the_builds_not_the_physics() {
    for axi in [false, true] {
        let mut runs: Vec<Simulation<2>> = [Skin::Fixed(0.1), Skin::Auto, Skin::Fixed(0.4)]
            .into_iter()
            .map(|s| impact(s, axi))
            .collect();
        for r in &mut runs {
            for _ in 0..300 {
                r.step().unwrap();
            }
        }
        let builds: Vec<u64> = runs.iter().map(|r| r.list_builds).collect();
        eprintln!("axi {axi}: builds {builds:?}");
        // The impact moves fast: a wider skin lasts longer, and the chosen one is wider than
        // the former fixed 0.1.
        assert!(builds[2] < builds[1] && builds[1] < builds[0], "{builds:?}");
        for r in &runs[1..] {
            // Round-off only: the sums run in another order. The flyer moves 3 km/s x 1 us
            // = 3 mm = 12 dx in these steps; 1e-9 of a spacing and 1e-9 of its speed would
            // catch any pair gained or lost. (Before the r-z axis band was tied to the support,
            // a skin of 0.2 changed the r-z Whipple shot's final kinetic energy by 4 %.)
            let (dx, dv) = difference(&runs[0], r);
            eprintln!(
                "axi {axi}: {:?} against 0.1: {dx:.2e} m, {dv:.2e} m/s",
                r.options.skin
            );
            // The steps follow the state, so they too differ by round-off.
            assert!((runs[0].time - r.time).abs() <= 1e-12 * r.time);
            assert!(dx < 1e-9 * DX && dv < 1e-9 * 3000.0, "{dx:e} m, {dv:e} m/s");
        }
    }
}
