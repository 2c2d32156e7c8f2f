//! Analytic plate-angle design in the section plane of a lattice cell.
//!
//! A [`Chain`] is the sequence of plates the main (transmitted) debris path meets: the bumper,
//! the inclined plates and the side plate. Directions are angles from the +z axis (depth, toward
//! the rear wall), positive toward +x; a plate's inclination is the angle of its normal from +z,
//! which is also the angle of its surface from the bumper plane (0 = parallel to the bumper,
//! 90 deg = a side plate). The crate knows the trajectory equations but not the material file:
//! callers pass sound speeds in.
//!
//! - [`trace`]: forward path from an incidence angle (impact angle and direction after each plate).
//! - [`inverse_design`]: inclinations from wanted impact angles on the normal-incidence path.
//! - [`infer_thicknesses`]: plate thicknesses that make a wanted angle set come out (the paper
//!   gives angles but no thicknesses).
//! - [`envelope`] and [`optimise`]: rear-wall normal energy over an incidence range, and the
//!   inclinations that minimise its worst case within bounds.

mod chain;
mod envelope;
mod inverse;
mod path;
mod request;

pub use chain::{Chain, ChainFile, Plate, PlateFile, Role};
pub use envelope::{
    envelope, optimise, pattern_search, Envelope, EnvelopeRow, Found, OptimiseOptions, Optimised,
};
pub use inverse::{
    infer_thicknesses, inverse_design, Inference, InverseSpec, ObliqueTarget, WantedPlate,
};
pub use path::{trace, Path, PathEnd, PathStep, RearWall};
pub use request::{DesignRequest, EnvelopeRange, OptimiseRequest};

use ricochet_schonberg::{CoefficientSet, DebrisSplit, TrajectoryError};
use ricochet_units::{RangeError, Real};

/// Errors of the design crate.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A field of a chain or request is invalid.
    /// A value outside its range (field, value, allowed range).
    #[error(transparent)]
    Invalid(#[from] RangeError),
    /// The file could not be parsed.
    #[error("{0}")]
    Parse(String),
    /// The trajectory equations rejected an input.
    #[error("plate `{plate}`: {source}")]
    Trajectory {
        plate: String,
        #[source]
        source: TrajectoryError,
    },
    /// A root or minimum could not be bracketed.
    #[error("cannot infer `{what}`: {why}")]
    Infer { what: String, why: String },
}

pub(crate) fn invalid(
    field: impl Into<String>,
    value: impl ToString,
    allowed: &str,
) -> DesignError {
    RangeError::new(field, value, allowed).into()
}

/// `v` when it is finite and positive, else an error naming `field` with the range in `unit`.
pub(crate) fn positive(field: String, v: Real, unit: &str) -> Result<Real, DesignError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(field, v, &format!("(0, inf) {unit}")))
    }
}

/// The impacting projectile (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Projectile {
    /// Impact speed (m/s); the paper's analysis keeps it for every plate.
    pub velocity: Real,
    /// Diameter (m), the d of t_s/d for every plate.
    pub diameter: Real,
}

/// The physics choices of an analysis: coefficient set and debris split model.
#[derive(Clone, Copy)]
pub struct Model<'a> {
    pub coefficients: &'a CoefficientSet,
    pub split: &'a dyn DebrisSplit,
}

/// The embedded default design request (the paper's chain), `data/designs/zheng2025-request.json`.
pub const DEFAULT_REQUEST_JSON: &str = include_str!("../../../data/designs/zheng2025-request.json");
