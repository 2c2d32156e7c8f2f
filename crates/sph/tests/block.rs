//! Block steps (`Options::block_levels`): on an elastic-plastic impact, the multi-rate run
//! conserves momentum to the bound measured here and energy within the solver's 1e-3, and
//! follows the single-rate run to a time-step error.

mod common;

use ricochet_sph::{ArtificialStress, Options, Simulation};

const DX: f64 = 0.25e-3;
const FLYER_SPEED: f64 = 1500.0;

/// A 2 mm x 4 mm Al 6061-T6 flyer at 1.5 km/s, at half the spacing, on a 20 mm x 4 mm bar at
/// rest (2-D, elastic-plastic with artificial stress): the flyer's finer particles set the
/// smallest step, the bar's may take twice that and more.
fn impact(block_levels: u8) -> Simulation<2> {
    let fine = 0.5 * DX;
    let (p, mat) = common::flyer_on_bar([16, 32], fine, FLYER_SPEED, [80, 16], DX);
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(fine)),
        block_levels,
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o).unwrap()
}

#[test]
fn block_steps_conserve_momentum_and_energy_to_a_measured_bound() {
    let t_end = 4e-6;
    let (mut single, mut block) = (impact(0), impact(3));
    let t0 = single.totals();
    single.run_until(t_end).unwrap();
    block.run_until(t_end).unwrap();
    let (ts, tb) = (single.totals(), block.totals());
    let stats = block.block_stats();
    let p0 = t0.momentum[0];
    let momentum =
        |t: &ricochet_sph::Totals<2>| ((t.momentum[0] - p0).abs() + t.momentum[1].abs()) / p0.abs();
    let energy = |t: &ricochet_sph::Totals<2>| (t.energy() - t0.energy()).abs() / t0.kinetic;
    eprintln!(
        "single: {} steps, momentum {:.2e}, energy {:.2e}; block: {} substeps in {} cycles, {} \
         synchronisations, work {:.3}, momentum {:.2e}, energy {:.2e}; kinetic {:.4e} against \
         {:.4e}",
        single.steps,
        momentum(&ts),
        energy(&ts),
        stats.substeps,
        stats.cycles,
        stats.syncs,
        stats.work_fraction(),
        momentum(&tb),
        energy(&tb),
        tb.kinetic,
        ts.kinetic
    );
    assert!(stats.work_fraction() < 0.9, "{stats:?}");
    // The single-rate pass conserves momentum to round-off (6e-15 measured 2026-12-18). Block
    // steps exchange a pair's momentum at each particle's own substeps: 1.0e-4 of the flyer's
    // momentum measured, bound 1e-3; energy 1.3e-4 (single rate 8e-5), kinetic energy within
    // 6e-5 of the single-rate run's.
    assert!(momentum(&ts) < 1e-12, "{:.2e}", momentum(&ts));
    assert!(energy(&ts) < 1e-3 && energy(&tb) < 1e-3);
    assert!(momentum(&tb) < 1e-3, "{:.2e}", momentum(&tb));
    assert!((tb.kinetic - ts.kinetic).abs() < 1e-2 * t0.kinetic);
}

/// Block steps the solver cannot take are refused, naming the option and the allowed values.
#[test]
fn impossible_block_steps_are_refused() {
    let ok = impact(0).options;
    for (o, want) in [
        (
            Options {
                block_levels: ricochet_sph::MAX_BLOCK_LEVELS + 1,
                ..ok
            },
            "0..=6",
        ),
        (
            Options {
                block_levels: 2,
                integrator: ricochet_sph::Integrator::Heun,
                ..ok
            },
            "leapfrog",
        ),
        (
            Options {
                block_levels: 2,
                reorder_every: Some(10),
                ..ok
            },
            "reorder_every",
        ),
    ] {
        let e = o.validate().unwrap_err().to_string();
        assert!(
            e.contains("options.block_levels") && e.contains(want),
            "{e}"
        );
    }
}

/// A block-stepped run checkpointed between two cycles (every particle synchronised) and
/// restarted ends where the uninterrupted run ends, to the bit (one thread).
#[test]
fn a_block_stepped_run_restarts_to_the_bit() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut whole = impact(3);
        for _ in 0..240 {
            whole.step().unwrap();
        }
        let mut first = impact(3);
        for _ in 0..120 {
            first.step().unwrap();
        }
        assert!(first.block_stats().cycles > 0, "block steps ran");
        let bytes = ricochet_sph::output::checkpoint(&first, "");
        let mut resumed = impact(3);
        ricochet_sph::output::restore(&mut resumed, &bytes).unwrap();
        for _ in 0..120 {
            resumed.step().unwrap();
        }
        assert_eq!(resumed.time, whole.time);
        assert!(
            resumed.particles == whole.particles,
            "the restarted run differs"
        );
    });
}
