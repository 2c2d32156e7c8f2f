//! What the integration tests share: asserting a verification case's records, and running on
//! a given number of threads. (Each test binary uses some of it.)
#![allow(dead_code)]

use ricochet_sph::verification::Record;

/// Prints every record (seen with --nocapture or on failure), then asserts that each passed.
pub fn check(records: Vec<Record>) {
    for r in &records {
        eprintln!(
            "{}: {} = {:.6} (reference {:.6}, tolerance {}{}) {}",
            r.name,
            r.quantity,
            r.measured,
            r.reference,
            r.tolerance,
            if r.relative { " relative" } else { "" },
            if r.passed { "ok" } else { "FAILED" }
        );
    }
    for r in &records {
        assert!(r.passed, "{r:?}");
    }
}

/// Runs `f` inside a rayon pool of `threads` threads and returns its result.
pub fn on_threads<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// The flyer-on-bar impact of the block, sleep and failed-particle tests, 2-D Al 6061-T6
/// (`fixtures::al6061_t6`): a flyer of `flyer` = [columns, rows] at spacing `flyer_dx` (m)
/// filling x in [-columns dx, 0] and moving at `speed` (m/s) along +x (body 0), then a bar at
/// rest of `bar` = [columns, rows] at spacing `dx` from x = 0 (body 1); both from y = 0. The
/// particles and the material.
pub fn flyer_on_bar(
    flyer: [usize; 2],
    flyer_dx: f64,
    speed: f64,
    bar: [usize; 2],
    dx: f64,
) -> (ricochet_sph::Particles<2>, ricochet_sph::SphMaterial) {
    use ricochet_sph::{BodyId, MaterialId, ParticleInit, Particles};
    let (mat, density) = ricochet_sph::fixtures::al6061_t6();
    let mut p = Particles::<2>::default();
    let blocks = [
        (flyer, flyer_dx, -(flyer[0] as f64) * flyer_dx, speed, 0),
        (bar, dx, 0.0, 0.0, 1),
    ];
    for ([columns, rows], dx, x0, v, body) in blocks {
        for j in 0..rows {
            for i in 0..columns {
                p.add(ParticleInit {
                    x: [x0 + (i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx],
                    v: [v, 0.0],
                    mass: density * dx * dx,
                    rho: density,
                    e: 0.0,
                    h: 1.3 * dx,
                    body: BodyId(body),
                    material: MaterialId(0),
                });
            }
        }
    }
    (p, mat)
}
