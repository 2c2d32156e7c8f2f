//! SPH scenes of shields (the layer between the solver and the commands): what a scene is
//! ([`format`]) and how it is checked (`check.rs`), reading what a user names ([`input`]), bodies filled with
//! particles and the projectile placed on its path ([`build`], [`plate_fill`]) as the
//! parts the diagnostics read ([`parts`]), the shots a
//! user names as scenes ([`shots`]), symmetry planes ([`mirror`]), trace-driven pruning
//! ([`prune`]), the run's observer with its debris clouds, bumper hole and rear-wall verdict
//! ([`debris`]), the size estimate that refuses a scene before it is built
//! ([`estimate`]), the run itself ([`run`]) and runs kept for reuse ([`kept`]).
//!
//! It depends on the solver, the lattice and the ray tracer, never on the pipeline: the
//! commands above it call it.

pub mod build;
mod check;
pub mod debris;
mod error;
pub mod estimate;
pub mod format;
pub mod input;
pub mod kept;
pub mod mirror;
pub mod parts;
pub mod plate_fill;
pub mod prune;
pub mod run;
pub mod shots;

pub use error::{message, Context, Result, SceneError};
pub use format::*;
pub use kept::RESULTS_VERSION;

/// Writes `v` as pretty JSON through the atomic writer.
pub(crate) fn write_json(path: &std::path::Path, v: &impl serde::Serialize) -> Result<()> {
    Ok(ricochet_io::write_atomic(
        path,
        serde_json::to_string_pretty(v)?.as_bytes(),
    )?)
}
