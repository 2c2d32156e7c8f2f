//! A failed particle (damage 1) carries no deviator: the forces, the artificial stress and the
//! signal speed take (1 - D) S, which is zero, so its S has no effect on the run, and the solver
//! zeroes it and skips its stress rate and radial return (`sim/plasticity.rs`).

mod common;

use ricochet_sph::{ArtificialStress, Options, Simulation};

const DX: f64 = 0.25e-3;

/// A 2 mm x 4 mm Al 6061-T6 flyer at 1.5 km/s on a 20 mm x 4 mm bar (2-D, elastic-plastic with
/// artificial stress, no sleeping), with the bar's first eight columns failed and holding the
/// deviator `s_failed` (Pa).
fn impact(s_failed: f64) -> Simulation<2> {
    let (mut p, mat) = common::flyer_on_bar([8, 16], DX, 1500.0, [80, 16], DX);
    // After the flyer's 128 particles, bar row j column i is 128 + 80 j + i.
    let failed = (0..16).flat_map(|j| (0..8).map(move |i| 128 + 80 * j + i));
    for k in failed {
        p.damage[k] = 1.0;
        p.s[k] = [[s_failed, 0.3 * s_failed], [0.3 * s_failed, -s_failed]];
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(DX)),
        sleep: None,
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o).unwrap()
}

#[test]
fn a_failed_particles_deviator_has_no_effect_and_is_zeroed() {
    // 200 MPa of deviator on the failed particles against none: the same run to the bit.
    let (mut with, mut without) = (impact(2e8), impact(0.0));
    for _ in 0..60 {
        with.step().unwrap();
        without.step().unwrap();
    }
    let (a, b) = (&with.particles, &without.particles);
    assert!(with.time > 0.0 && with.time == without.time);
    assert!(a.x == b.x, "positions differ");
    assert!(a.v == b.v, "velocities differ");
    assert!(a.rho == b.rho, "densities differ");
    assert!(a.e == b.e, "energies differ");
    assert!(a.eps_p == b.eps_p, "plastic strains differ");
    assert!(a.damage == b.damage, "damage differ");
    assert!(a.s == b.s, "deviators differ");
    // The flyer has reached the failed columns and moved them; their deviator is zero.
    let failed: Vec<usize> = (0..a.len()).filter(|&i| a.damage[i] >= 1.0).collect();
    assert!(failed.len() >= 128, "{} failed", failed.len());
    assert!(
        failed.iter().any(|&i| a.v[i][0] > 10.0),
        "the flyer did not arrive"
    );
    for &i in &failed {
        assert_eq!(a.s[i], [[0.0; 2]; 2], "particle {i}");
    }
}
