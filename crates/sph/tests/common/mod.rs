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
