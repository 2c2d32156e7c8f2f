//! Sleeping particles: the wake rule is safe (a wave entering a sleeping region arrives when it
//! does without sleeping, and no sleeper is disturbed in the run without sleeping), and a run
//! with sleepers restarts to the bit.

mod common;

use ricochet_sph::{ArtificialStress, Options, Simulation, Sleep};

const DX: f64 = 0.25e-3;
const FLYER_SPEED: f64 = 300.0;
/// The fixed step of both runs (below the Courant limit of about 5.8 ns): the runs go in lock
/// step, so their states can be compared particle by particle after every step.
const DT: f64 = 4e-9;
const TOLERANCE: f64 = 1e-6;

/// A 2 mm x 4 mm Al 6061-T6 flyer at 300 m/s on a 40 mm x 4 mm bar at rest (2-D, elastic-plastic
/// with artificial stress), with or without sleeping.
fn bar(sleep: bool) -> Simulation<2> {
    let (p, mat) = common::flyer_on_bar([8, 16], DX, FLYER_SPEED, [160, 16], DX);
    let density = mat.eos.reference_density().expect("a solid");
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(DX)),
        dt_max: DT,
        sleep: sleep.then(|| Sleep::for_impact(TOLERANCE, FLYER_SPEED, density)),
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o).unwrap()
}

/// The mean axial speed of the bar's particles between 12 and 12.5 mm.
fn probe(s: &Simulation<2>) -> f64 {
    let p = &s.particles;
    let (mut sum, mut n) = (0.0, 0);
    for i in 0..p.len() {
        if p.body[i] == 1 && (12e-3..12.5e-3).contains(&p.x[i][0]) {
            sum += p.v[i][0];
            n += 1;
        }
    }
    sum / n as f64
}

#[test]
fn a_wave_reaches_sleepers_on_time() {
    let (mut a, mut b) = (bar(false), bar(true));
    let rule = b.options.sleep.unwrap();
    // The probe's speed after every step, in both runs.
    let mut history: Vec<(f64, [f64; 2])> = Vec::new();
    let mut first_sleepers = 0;
    let mut disturbed = 0usize;
    while a.time < 8e-6 {
        a.step().unwrap();
        b.step().unwrap();
        if b.steps == 1 {
            first_sleepers = b.sleeping();
        }
        assert_eq!(a.time, b.time, "the runs step in lock step");
        history.push((a.time, [probe(&a), probe(&b)]));
        // No particle asleep in run b is disturbed in run a (same particle order: neither run
        // reorders).
        let pa = &a.particles;
        for (i, _) in b.asleep().iter().enumerate().filter(|(_, &z)| z) {
            let speed = pa.v[i][0].hypot(pa.v[i][1]);
            if speed > rule.quiet_speed || a.p[i].abs() > rule.quiet_stress {
                disturbed += 1;
            }
        }
    }
    // Arrival of the elastic precursor's foot (1 m/s) and of half the reference run's peak
    // (the pulse is spread by the free faces and the release from the flyer's back).
    let peak = history.iter().map(|h| h.1[0]).fold(0.0, f64::max);
    let arrival = |k: usize, level: f64| {
        history
            .iter()
            .find(|h| h.1[k] >= level)
            .map_or(f64::NAN, |h| h.0)
    };
    let arrivals = [0, 1].map(|k| [arrival(k, 1.0), arrival(k, 0.5 * peak)]);
    eprintln!("peak probe speed {peak:.2} m/s");
    eprintln!(
        "arrivals (s): without sleeping {:?}, with {:?}; asleep at the first step {first_sleepers} of {}; particle-steps slept {:.1} %",
        arrivals[0],
        arrivals[1],
        b.particles.len(),
        100.0 * b.slept as f64 / (b.steps as f64 * b.particles.len() as f64)
    );
    // Most of the bar sleeps at first (it is at rest), and the wave wakes all of it.
    assert!(
        first_sleepers > 2000,
        "{first_sleepers} asleep at the first step"
    );
    assert_eq!(b.sleeping(), 0, "the wave has woken the whole bar by 8 us");
    assert!(arrivals[0].iter().all(|t| t.is_finite()), "{arrivals:?}");
    // The same arrival to the step (4 ns) at both levels.
    for l in 0..2 {
        assert_eq!(arrivals[0][l], arrivals[1][l], "{arrivals:?}");
    }
    assert_eq!(
        disturbed, 0,
        "particle-steps asleep while disturbed without sleeping"
    );
    // Energy histories: the total kinetic energy agrees with the run without sleeping to the
    // order of the tolerance (the forces a sleeper misses are tolerance-sized).
    let (ka, kb) = (a.totals().kinetic, b.totals().kinetic);
    let rel = (ka - kb).abs() / ka;
    eprintln!("kinetic energy at 8 us: {ka:.6e} J/m without, {kb:.6e} with sleeping ({rel:.2e})");
    assert!(rel < 1e-4, "kinetic energies differ by {rel:.2e}");
}

/// A run with sleepers, checkpointed and restarted while some still sleep, ends where the
/// uninterrupted run ends, to the bit (one thread); and reordering keeps who sleeps with the
/// particles.
#[test]
fn sleepers_survive_a_restart_and_a_reordering() {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    pool.install(|| {
        let mut whole = bar(true);
        for _ in 0..400 {
            whole.step().unwrap();
        }
        let mut first = bar(true);
        for _ in 0..200 {
            first.step().unwrap();
        }
        assert!(first.sleeping() > 0, "some sleep at the checkpoint");
        let bytes = ricochet_sph::output::checkpoint(&first, "");
        let mut resumed = bar(true);
        ricochet_sph::output::restore(&mut resumed, &bytes).unwrap();
        assert_eq!(resumed.asleep(), first.asleep());
        for _ in 0..200 {
            resumed.step().unwrap();
        }
        assert!(
            resumed.particles == whole.particles,
            "the restarted run differs"
        );
        assert_eq!(resumed.slept, whole.slept);
        // Reordered, the same particles sleep (by id).
        let by_id = |s: &Simulation<2>| {
            let mut v: Vec<(u32, bool)> = s
                .particles
                .id
                .iter()
                .zip(s.asleep())
                .map(|(&i, &z)| (i, z))
                .collect();
            v.sort();
            v
        };
        let before = by_id(&first);
        first.reorder_morton();
        assert!(
            by_id(&first) == before,
            "the sleepers changed with the order"
        );
        first.step().unwrap();
    });
}
