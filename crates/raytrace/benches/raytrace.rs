//! Ray-tracing speed on the paper lattice: one cast, one tree, the 76 x 121 sweep on one thread
//! and on rayon's pool (rays = segments per second), and the revolved lattice's run time against
//! its faceting error (segments per revolved plate).
//!
//! `cargo bench -p ricochet-raytrace`

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use ricochet_lattice::Lattice;
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_raytrace::{sweep, trace, CastBuffer, PlugModel, Scene, SweepSpec, TraceOptions};
use ricochet_schonberg::coefficient_set;
use ricochet_units::{deg, mm, Real, Vec3};
use std::hint::black_box;

fn paper_scene(lib: &MaterialLibrary) -> Scene {
    Scene::new(&Lattice::zheng2025(lib).unwrap(), lib, SoundSpeed::Bulk).unwrap()
}

fn grid() -> SweepSpec {
    SweepSpec {
        angles: (0..=75).map(|a| deg(a as Real)).collect(),
        offsets_x: (0..=120).map(|i| mm(-30.0 + 0.5 * i as Real)).collect(),
        offsets_y: vec![0.0],
        azimuth: 0.0,
    }
}

fn benches(c: &mut Criterion) {
    let lib = MaterialLibrary::embedded().unwrap();
    let scene = paper_scene(&lib);
    let model = PlugModel::default();
    let opts = TraceOptions::new(
        6230.0,
        5e-3,
        2700.0,
        coefficient_set("printed").unwrap(),
        &model,
    );

    let mut g = c.benchmark_group("cast");
    g.throughput(Throughput::Elements(1));
    let mut buf = CastBuffer::default();
    let (o, d) = (
        Vec3::new(0.003, 0.0, 0.001),
        Vec3::new(0.2, 0.0, 1.0).normalize(),
    );
    g.bench_function("first_crossing", |b| {
        b.iter(|| black_box(scene.first_crossing(black_box(o), d, 1.0, &[], &mut buf)))
    });
    g.finish();

    let mut g = c.benchmark_group("trace");
    for a in [0.0, 30.0, 60.0] {
        let t = trace(&scene, &opts, deg(a), 0.0, (0.0, 0.0)).unwrap();
        g.throughput(Throughput::Elements(t.segment_count as u64));
        g.bench_with_input(BenchmarkId::new("tree_deg", a as u32), &a, |b, &a| {
            b.iter(|| black_box(trace(&scene, &opts, deg(a), 0.0, (0.0, 0.0)).unwrap()))
        });
    }
    g.finish();

    let spec = grid();
    let rays = sweep(&scene, &opts, &spec).unwrap().segments();
    eprintln!(
        "sweep 76 x 121 on the paper lattice: {} traces, {rays} segments",
        spec.angles.len() * spec.offsets_x.len()
    );
    let mut g = c.benchmark_group("sweep_76x121");
    g.sample_size(20);
    g.throughput(Throughput::Elements(rays));
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    g.bench_function("one_thread", |b| {
        b.iter(|| one.install(|| black_box(sweep(&scene, &opts, &spec).unwrap())))
    });
    g.bench_function("rayon", |b| {
        b.iter(|| black_box(sweep(&scene, &opts, &spec).unwrap()))
    });
    g.finish();

    // Run time against error: the revolved cell cut into N pieces per plate. The error is the
    // distance from each first-plate hit on the p1 cone to the exact ray-cone intersection; the
    // incidence planes are turned off the piece boundaries, where the facets are exact.
    let text = include_str!("../../../data/lattices/zheng2025-revolved.json");
    let mut g = c.benchmark_group("revolved_segments");
    g.sample_size(10);
    for n in [16u32, 32, 64, 128, 256, 512] {
        let t = text.replace("\"segments\": 64", &format!("\"segments\": {n}"));
        let sc = Scene::new(
            &Lattice::from_json(&t, &lib).unwrap(),
            &lib,
            SoundSpeed::Bulk,
        )
        .unwrap();
        let mut errs = cone_errors(&sc, &opts);
        errs.sort_by(|a, b| a.total_cmp(b));
        let q = |f: f64| errs[((errs.len() - 1) as f64 * f) as usize];
        eprintln!(
            "revolved, {n} pieces per plate: p1 hit error median {:.2e} mm, 90th percentile {:.2e} mm, 99th {:.2e} mm ({} rays)",
            q(0.5),
            q(0.9),
            q(0.99),
            errs.len()
        );
        g.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| black_box(cone_errors(&sc, &opts)))
        });
    }
    g.finish();
}

/// The exact first intersection of `o + t d` with the cone `z - z0 = k r`, z >= z0.
fn cone_hit(o: Vec3, d: Vec3, z0: Real, k: Real) -> Option<Real> {
    let k2 = k * k;
    let a = d.z * d.z - k2 * (d.x * d.x + d.y * d.y);
    let b = 2.0 * ((o.z - z0) * d.z - k2 * (o.x * d.x + o.y * d.y));
    let c = (o.z - z0).powi(2) - k2 * (o.x * o.x + o.y * o.y);
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 || a == 0.0 {
        return None;
    }
    let s = disc.sqrt();
    let mut ts = [(-b - s) / (2.0 * a), (-b + s) / (2.0 * a)];
    ts.sort_by(|p, q| p.total_cmp(q));
    ts.into_iter().find(|&t| t > 0.0 && o.z + t * d.z >= z0)
}

/// Hit-point errors (mm) on the front face of the p1 cone (apex 6 mm deep, 20 deg, 1.256 mm).
fn cone_errors(scene: &Scene, opts: &TraceOptions<'_>) -> Vec<Real> {
    let k = deg(20.0).tan();
    let z0 = 6e-3 - 0.628e-3 / deg(20.0).cos();
    let mut out = Vec::new();
    for a in (0..=60).step_by(5) {
        for i in 0..=24 {
            for az in [3.0, 10.0, 17.0] {
                let (az, x) = (deg(az), mm(-15.0 + 1.25 * i as Real));
                let t = trace(
                    scene,
                    opts,
                    deg(a as Real),
                    az,
                    (x * az.cos(), x * az.sin()),
                )
                .unwrap();
                let g = &t.segments[1];
                if g.plate.map(|p| scene.solid(p).name.as_str()) != Some("p1-right") {
                    continue;
                }
                if let Some(th) = cone_hit(g.start, g.direction, z0, k) {
                    out.push((g.start + g.direction * th - g.end).norm() * 1e3);
                }
            }
        }
    }
    out
}

criterion_group!(raytrace_benches, benches);
criterion_main!(raytrace_benches);
