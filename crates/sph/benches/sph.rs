//! SPH throughput: one predictor-corrector step (two right-hand sides) of a periodic-free block
//! of ideal gas in 1, 2 and 3 D, reported as particle-RHS per second (criterion's elements are
//! 2 N per step). `cargo bench -p ricochet-sph`
//!
//! Cases: an ideal gas in 1, 2 and 3 D, and in 3 D an elastic-plastic solid with artificial
//! stress (the target case): the baseline the performance work of issue 4 starts from.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ricochet_sph::{
    ArtificialStress, Eos, Options, Particles, Simulation, SphMaterial, Strength, Yield,
};
use std::hint::black_box;

fn block<const D: usize>(per_side: usize) -> Simulation<D> {
    block_with::<D>(per_side, false)
}

/// The same block as an elastic-plastic solid with artificial stress (the target case).
fn block_with<const D: usize>(per_side: usize, solid: bool) -> Simulation<D> {
    let dx = 1.0 / per_side as f64;
    let n = per_side.pow(D as u32);
    let mut p = Particles::<D>::default();
    for k in 0..n {
        let mut x = [0.0; D];
        let mut rem = k;
        for c in x.iter_mut() {
            *c = ((rem % per_side) as f64 + 0.5) * dx;
            rem /= per_side;
        }
        // A gentle velocity field so the viscosity branch is exercised.
        let mut v = [0.0; D];
        v[0] = 0.01 * (6.0 * x[0]).sin();
        p.push(x, v, dx.powi(D as i32), 1.0, 1.0, 1.3 * dx, 0, 0);
    }
    let mut mat = SphMaterial::fluid("gas", Eos::IdealGas { gamma: 1.4 }, (1e-3, 1e3));
    let mut o = Options::default();
    if solid {
        mat = SphMaterial {
            name: "solid",
            eos: Eos::MieGruneisen {
                rho0: 1.0,
                c0: 1.0,
                s: 1.3,
                gamma0: 2.0,
                p_min: -0.1,
            },
            density_bounds: (0.1, 10.0),
            strength: Some(Strength {
                shear_modulus: 0.3,
                yield_model: Yield::VonMises(0.01),
                damage: None,
            }),
        };
        o.artificial_stress = Some(ArtificialStress {
            epsilon: 0.3,
            exponent: 4,
            spacing: dx,
        });
    }
    Simulation::new(p, vec![mat], o).unwrap()
}

fn bench_dim<const D: usize>(c: &mut Criterion, per_side: usize) {
    let mut s = block::<D>(per_side);
    s.step().unwrap();
    let n = s.particles.len();
    eprintln!(
        "{D}-D: {n} particles, mean neighbours {:.1}",
        s.mean_neighbours
    );
    let mut g = c.benchmark_group("sph_step");
    g.sample_size(10);
    g.throughput(Throughput::Elements(2 * n as u64));
    g.bench_with_input(BenchmarkId::new(format!("{D}d"), n), &n, |b, _| {
        b.iter(|| black_box(s.step().unwrap()))
    });
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_with_input(
        BenchmarkId::new(format!("{D}d_one_thread"), n),
        &n,
        |b, _| b.iter(|| one.install(|| black_box(s.step().unwrap()))),
    );
    g.finish();
}

fn bench_solid_3d(c: &mut Criterion) {
    let mut s = block_with::<3>(28, true);
    s.step().unwrap();
    let n = s.particles.len();
    let mut g = c.benchmark_group("sph_step");
    g.sample_size(10);
    g.throughput(Throughput::Elements(2 * n as u64));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_with_input(BenchmarkId::new("3d_solid_one_thread", n), &n, |b, _| {
        b.iter(|| one.install(|| black_box(s.step().unwrap())))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    bench_dim::<1>(c, 20_000);
    bench_dim::<2>(c, 150);
    bench_dim::<3>(c, 28);
    bench_solid_3d(c);
}

criterion_group!(sph_benches, benches);
criterion_main!(sph_benches);
