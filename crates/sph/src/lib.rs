//! Smoothed-particle hydrodynamics for hypervelocity impact (docs/sph.md).
//!
//! The dimension is a const parameter (`Simulation<1>`, `<2>`, `<3>`), f64 throughout. This is
//! the hydrodynamic core: continuity density with per-material bounds, symmetric sigma/rho^2
//! pair forces with Monaghan-Gingold viscosity and the energy update by the same pair work (so
//! momentum is conserved to round-off), ideal-gas and Mie-Grueneisen equations of state, a cell
//! list, a second-order predictor-corrector step with CFL and acceleration limits, and a stop
//! with a message naming particle, body and quantity on NaN/inf, collapsing time step or density
//! out of bounds. [`analytic`] holds the references the verification tests compare with.

// Numerical loops index particles and tensor components the way the equations do.
#![allow(clippy::needless_range_loop)]

pub mod analytic;
mod eos;
#[doc(hidden)]
pub mod fixtures;
mod forces;
pub mod frame_read;
pub mod kernel;
mod math;
mod neighbours;
pub mod output;
pub mod run;
pub mod setup;
mod sim;
pub mod strength;
pub mod verification;

pub use eos::Eos;
pub use neighbours::CellList;
pub use setup::{BodyFill, BodyId, MaterialId, MaterialModel, ParticleInit};
pub use sim::{
    ArtificialStress, BlockStats, Integrator, Options, Particles, Simulation, Skin, Sleep,
    SphMaterial, Timings, Totals, AUTO_RANGE, DEFAULT_SKIN, MAX_BLOCK_LEVELS, WAKE_SUPPORTS,
};
pub use strength::{Strength, Yield};

use ricochet_units::{RangeError, Real};

/// Why a run could not start or had to stop.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SphError {
    /// A value outside its range (field, value, allowed range).
    #[error(transparent)]
    Input(#[from] RangeError),
    #[error("t = {time:e} s, step {step}: particle {particle} (body {body}) has non-finite {quantity} ({value})")]
    Blowup {
        time: Real,
        step: u64,
        particle: usize,
        body: u16,
        quantity: &'static str,
        value: Real,
    },
    #[error("t = {time:e} s, step {step}: particle {particle} (body {body}) has density {density} kg/m3 outside its material's bounds {bounds:?}")]
    DensityOutOfBounds {
        time: Real,
        step: u64,
        particle: usize,
        body: u16,
        density: Real,
        bounds: (Real, Real),
    },
    #[error("{path}: {message}")]
    Io { path: String, message: String },
    #[error("t = {time:e} s, step {step}: nothing bounds the time step (no particle has a neighbour or moves relative to the centre of mass); give Options::dt_max or step toward an end time")]
    UnboundedTimeStep { time: Real, step: u64 },
    #[error("t = {time:e} s, step {step}: time step {dt:e} s fell below the floor, set by particle {particle} (body {body})")]
    TimeStepCollapse {
        time: Real,
        step: u64,
        dt: Real,
        particle: usize,
        body: u16,
    },
}

pub(crate) fn input(field: &str, value: impl ToString, allowed: &str) -> SphError {
    RangeError::new(field, value, allowed).into()
}
