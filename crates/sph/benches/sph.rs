//! SPH throughput: one predictor-corrector step (two right-hand sides) of a free block of
//! particles, reported as particle-RHS per second (criterion's elements are 2 N per step).
//! `cargo bench -p ricochet-sph`
//!
//! Cases: an ideal gas in 1, 2 and 3 D (hydrodynamics only), and in 2 and 3 D a cold
//! elastic-plastic solid with artificial stress, the 2 M particle-RHS/s target case of docs/perf/. After criterion's
//! timings, a throughput report per case: particles, mean neighbours, M particle-RHS/s per
//! core, list builds per step and where the time goes (search, packing the pair inputs, the
//! pair pass, the per-particle gradient and stress-rate work, the update); then run time against
//! error for Sod from 200 to 1600 particles per unit length.

use criterion::{criterion_group, criterion_main, BatchSize, BenchmarkId, Criterion, Throughput};
use ricochet_sph::{fixtures, verification, Simulation};
use std::hint::black_box;

fn block<const D: usize>(per_side: usize, solid: bool) -> Simulation<D> {
    fixtures::block::<D>(per_side, solid).unwrap()
}

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

/// Each iteration steps a copy of the same warm state (the copy is not timed), so the numbers
/// do not drift as a gas block expands over hundreds of iterations.
fn bench_case<const D: usize>(c: &mut Criterion, name: &str, per_side: usize, solid: bool) {
    let mut s = block::<D>(per_side, solid);
    s.step().unwrap();
    let n = s.particles.len();
    let mut g = c.benchmark_group("sph_step");
    g.sample_size(10);
    g.throughput(Throughput::Elements(2 * n as u64));
    let step = |mut s: Simulation<D>| {
        black_box(s.step().unwrap());
        s
    };
    g.bench_with_input(BenchmarkId::new(name, n), &n, |b, _| {
        b.iter_batched(|| s.clone(), step, BatchSize::LargeInput)
    });
    let one = one_thread();
    g.bench_with_input(
        BenchmarkId::new(format!("{name}_one_thread"), n),
        &n,
        |b, _| {
            b.iter_batched(
                || s.clone(),
                |s| one.install(|| step(s)),
                BatchSize::LargeInput,
            )
        },
    );
    g.finish();
}

/// One line of the throughput report: `steps` steps on one thread, timed by the solver's own
/// per-stage clocks (the median of three runs).
fn report<const D: usize>(name: &str, per_side: usize, solid: bool, steps: usize) {
    let one = one_thread();
    let mut runs: Vec<(f64, Simulation<D>)> = (0..3)
        .map(|_| {
            let mut s = block::<D>(per_side, solid);
            one.install(|| s.step().unwrap());
            s.timings = Default::default();
            let (b0, e0) = (s.list_builds, s.evaluations);
            let t = std::time::Instant::now();
            one.install(|| {
                for _ in 0..steps {
                    s.step().unwrap();
                }
            });
            let wall = t.elapsed().as_secs_f64();
            s.list_builds -= b0;
            s.evaluations -= e0;
            (wall, s)
        })
        .collect();
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (wall, s) = &runs[1];
    let n = s.particles.len();
    let t = s.timings;
    let pct = |x: f64| 100.0 * x / t.total();
    println!(
        "{name:<14} {D}-D {n:>7} {:>6.1} {:>8.3} {:>7.2} | {:>5.1} {:>5.1} {:>5.1} {:>5.1} {:>5.1}",
        s.mean_neighbours,
        (s.evaluations as f64 * n as f64) / wall / 1e6,
        s.list_builds as f64 / steps as f64,
        pct(t.search),
        pct(t.pack),
        pct(t.pairs),
        pct(t.gradients),
        pct(t.update),
    );
}

/// Run time against error: Sod's L1(rho) error over [0, 1] at t = 0.2 and the wall time of the
/// run, from 200 to 1600 particles per unit length (first order expected: the error halves as
/// the cost grows about fourfold, twice the particles and twice the steps).
fn time_against_error() {
    println!("\nrun time against error, Sod (gamma 1.4, t = 0.2): particles per unit length, wall s, L1(rho)");
    for n in [200, 400, 800, 1600] {
        let t = std::time::Instant::now();
        let (_, l1) = verification::sod(n).unwrap();
        println!("{n:>6} {:>9.3} {l1:>10.5}", t.elapsed().as_secs_f64());
    }
}

fn benches(c: &mut Criterion) {
    bench_case::<1>(c, "1d_gas", 20_000, false);
    bench_case::<2>(c, "2d_gas", 150, false);
    bench_case::<3>(c, "3d_gas", 28, false);
    bench_case::<2>(c, "2d_solid", 150, true);
    bench_case::<3>(c, "3d_solid", 28, true);
    println!(
        "\nthroughput, one thread (median of 3): case, dimension, particles, mean neighbours, \
         M particle-RHS/s per core, list builds per step | % of time in search, pack, pairs, \
         gradients, update"
    );
    report::<1>("gas", 20_000, false, 20);
    report::<2>("gas", 150, false, 10);
    report::<3>("gas", 28, false, 5);
    report::<2>("solid", 150, true, 10);
    report::<3>("solid", 28, true, 5);
    time_against_error();
}

criterion_group!(sph_benches, benches);
criterion_main!(sph_benches);
