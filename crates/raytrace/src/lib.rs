//! Debris-cloud ray tracing through a lattice panel with parry3d.
//!
//! A [`Scene`] holds the plate solids of a [`ricochet_lattice::Lattice`] in one BVH (all parry
//! calls live in `scene.rs`). [`trace`] follows the tree of transmitted and ricochet rays from
//! one impact by the trajectory equations, with the energy split of a [`DebrisModel`];
//! [`sweep`] maps the rear-wall normal energy over incidence angle and impact offset in
//! parallel with rayon.

mod calibrated;
mod model;
mod scene;
mod sweep;
mod trace;

pub use calibrated::{
    equivalent_ratio, CalibratedModel, CalibratedSplit, CalibrationPoint, CalibrationTable,
    Provenance, CALIBRATION_FORMAT, EMBEDDED_CALIBRATION,
};
pub use model::{Child, DebrisModel, ImpactContext, Outcome, PlugModel};
pub use scene::{CastBuffer, Crossing, PlateProps, Scene};
pub use sweep::{sweep, sweep_range, SweepCell, SweepMap, SweepSpec};
pub use trace::{
    incidence_direction, trace, trace_with, EnergyBudget, EquationSpeed, MainPath, Pruned,
    RearWallScore, Segment, SegmentEnd, SegmentKind, Trace, TraceOptions,
};

use ricochet_materials::MaterialError;
use ricochet_schonberg::TrajectoryError;
use ricochet_units::RangeError;

/// Errors of the ray tracer.
#[derive(Debug, PartialEq, thiserror::Error)]
pub enum RaytraceError {
    /// An input is outside its range.
    /// A value outside its range (field, value, allowed range).
    #[error(transparent)]
    Invalid(#[from] RangeError),
    /// A plate's material is unknown.
    #[error("plate `{plate}`: {source}")]
    Material {
        plate: String,
        #[source]
        source: MaterialError,
    },
    /// A plate solid could not be built.
    #[error("plate `{plate}`: {problem}")]
    Geometry { plate: String, problem: String },
    /// The trajectory equations rejected an impact.
    #[error("segment {segment} on plate `{plate}`: {source}")]
    Trajectory {
        plate: String,
        segment: u32,
        #[source]
        source: TrajectoryError,
    },
    /// A NaN or inf appeared; the trace stops rather than pass it on.
    #[error("non-finite {quantity} in a child of segment {segment} at plate `{plate}`")]
    NonFinite {
        segment: u32,
        plate: String,
        quantity: &'static str,
    },
    /// A debris calibration table is malformed.
    #[error("debris calibration table: {0}")]
    Calibration(String),
}

pub(crate) fn invalid(field: &str, value: impl ToString, allowed: &str) -> RaytraceError {
    RangeError::new(field, value, allowed).into()
}
