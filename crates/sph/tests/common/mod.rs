//! What the integration tests share: asserting a verification case's records.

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
