//! The application layer of Ricochet (the role of rust-analyzer's `ide` crate): every command's
//! work, as typed studies in and typed reports out.
//!
//! - A study is a serde description (`*Study`, `*Input`) that carries everything it needs,
//!   lattice files included, so another process can rebuild it and run a slice of it
//!   ([`trace::SweepStudy::run_range`]).
//! - A report is a `Serialize` struct with the unit in each field name; its `text()` is the
//!   human form. The CLI and the xtask only parse arguments, call one function here and print.
//! - Figures are assembled from results in [`figures`] and written atomically (ricochet-io).
//! - Serialization happens here and in the file formats of the libraries (lattice, chain and
//!   request files, the SPH summary), nowhere else.

pub mod angles;
pub mod ballistic;
pub mod blc;
pub mod check_bench;
pub mod database_validation;
pub mod debris_calibration;
pub mod design;
pub mod design_check;
pub mod design_loop;
mod error;
pub mod figures;
pub mod inputs;
pub mod lattice_optimise;
pub mod materials;
pub mod sph_check;
pub mod sph_figures;
pub mod sph_impact;
pub mod sph_runs;
pub mod sph_validation;
pub mod stress;
pub mod trace;
pub mod verify;

/// Text as HTML: the report pages' (design check, paper table) one escape.
pub fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

pub use error::{message, Context, PipelineError, Result};
/// The scene crate (formats, builders, diagnostics, kept runs), for the commands' callers.
pub use ricochet_scene as scene;

/// Writes `v` as pretty JSON through the atomic writer: every report file goes through here.
/// FNV-1a of `text`, as 16 hex digits: what ties a kept stage or run to its inputs.
pub(crate) fn fnv_hash(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325_u64, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    });
    format!("{h:016x}")
}

pub(crate) fn write_json(path: &std::path::Path, v: &impl serde::Serialize) -> Result<()> {
    Ok(ricochet_io::write_atomic(
        path,
        serde_json::to_string_pretty(v)?.as_bytes(),
    )?)
}
