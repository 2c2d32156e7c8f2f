//! The colliding rubber rings at PySPH's resolution, for the back-to-back comparison with
//! PySPH's `solid_mech.rings` (docs/perf/rings-vs-pysph.md): the scene
//! `data/scenes/rubber-rings-2d.json` at 0.5 mm spacing (17,608 particles, PySPH's 17,592), 500
//! steps on one thread; prints the wall time, the cost per particle and right-hand side, and
//! where it goes.
//! `cargo bench -p ricochet-pipeline --bench rings [-- STEPS] [--heun] [--h-factor X] [--axi]
//! [--reorder K] [--skin X]`
//! - `--heun`: the predictor-corrector, two right-hand sides a step as PySPH's PEC integrator
//!   (default: the scene's leapfrog, one).
//! - `--h-factor X`: h / spacing (the scene's 1.3, about 19 neighbours; PySPH's 1.5, about 28).
//! - `--axi`: the same particles in r-z, as two tori around the axis colliding along it (centres
//!   at r = 60 mm): the axisymmetric pass on the same problem, for its cost per particle.
//! - `--reorder K`: Morton reordering every K steps (`solver.reorder_every`; the perf doc's
//!   reordering measurement used 1000, once at the start).
//! - `--skin X`: a fixed Verlet skin (`solver.neighbour_skin`; default: chosen per build).

use ricochet_materials::MaterialLibrary;
use ricochet_pipeline::scene::build::Built;
use ricochet_pipeline::scene::{Body, Dimension, IntegratorName, Scene};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| args.iter().any(|a| a == name);
    let value = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|k| args.get(k + 1))
            .map(|v| v.parse::<f64>().expect("a number after the flag"))
    };
    let steps = args
        .first()
        .and_then(|a| a.parse::<usize>().ok())
        .unwrap_or(500);
    let dx_mm = 0.5;
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/scenes/rubber-rings-2d.json"
    );
    let mut scene = Scene::from_json(&std::fs::read_to_string(path).unwrap()).unwrap();
    let axi = flag("--axi");
    for b in &mut scene.bodies {
        if let Body::Annulus(a) = b {
            a.particle_spacing_mm = dx_mm;
            if axi {
                // (x, 0) moving along x becomes (r = 60 mm, z = x) moving along z.
                let (x, v) = (
                    a.centre_mm[0],
                    a.velocity_km_s.as_ref().map_or(0.0, |v| v[0]),
                );
                a.centre_mm = vec![60.0, x];
                a.velocity_km_s = Some(vec![0.0, v]);
            }
        }
    }
    if axi {
        scene.dimension = Dimension::Axi;
    }
    if flag("--heun") {
        scene.solver.integrator = IntegratorName::Heun;
    }
    if let Some(k) = value("--reorder") {
        scene.solver.reorder_every = Some(k as u64);
    }
    if let Some(k) = value("--skin") {
        scene.solver.neighbour_skin = Some(k);
    }
    if let Some(f) = value("--h-factor") {
        scene.solver.h_factor = f;
    }
    // The whole scene, as PySPH runs it (the rings are symmetric about x = 0, and `auto` would
    // run half of them).
    scene.solver.mirror = ricochet_pipeline::scene::MirrorName::None;
    let lib = MaterialLibrary::embedded().unwrap();
    let Built::Two(mut s) = scene.build(&lib).unwrap().sim else {
        panic!("the rings are 2-D")
    };
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let t = std::time::Instant::now();
    one.install(|| {
        for _ in 0..steps {
            s.step().unwrap();
        }
    });
    let wall = t.elapsed().as_secs_f64();
    let n = s.particles.len();
    let tm = s.timings;
    let pct = |x: f64| 100.0 * x / tm.total();
    println!(
        "rings{}: {n} particles, {steps} steps, {} right-hand sides, {:.1} neighbours, one \
         thread: {wall:.2} s ({:.3} M particle-RHS/s, {:.0} ns per particle-RHS), list builds {}, \
         simulated {:.3} us (mean step {:.2e} s)",
        if axi { " (r-z tori)" } else { "" },
        s.evaluations,
        s.mean_neighbours,
        s.evaluations as f64 * n as f64 / wall / 1e6,
        wall / (s.evaluations as f64 * n as f64) * 1e9,
        s.list_builds,
        s.time * 1e6,
        s.time / steps as f64
    );
    println!(
        "time: search {:.1} %, pack {:.1} %, pairs {:.1} % ({:.2} s), gradients {:.1} %, update {:.1} %",
        pct(tm.search),
        pct(tm.pack),
        pct(tm.pairs),
        tm.pairs,
        pct(tm.gradients),
        pct(tm.update)
    );
}
