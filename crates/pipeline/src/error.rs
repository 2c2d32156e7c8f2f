//! The pipeline's error: every library error, plus messages that name the user's input (a flag
//! or a JSON field) with its value and allowed range.

use ricochet_units::RangeError;

/// Why a study could not run.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Invalid(#[from] RangeError),
    #[error(transparent)]
    Materials(#[from] ricochet_materials::MaterialError),
    #[error(transparent)]
    Trajectory(#[from] ricochet_schonberg::TrajectoryError),
    #[error(transparent)]
    Design(#[from] ricochet_design::DesignError),
    #[error(transparent)]
    Lattice(#[from] ricochet_lattice::LatticeError),
    #[error(transparent)]
    Raytrace(#[from] ricochet_raytrace::RaytraceError),
    #[error(transparent)]
    Ballistic(#[from] ricochet_ballistic::BleError),
    #[error(transparent)]
    Sph(#[from] ricochet_sph::SphError),
    #[error(transparent)]
    Scene(#[from] ricochet_scene::SceneError),
    #[error(transparent)]
    Plot(#[from] ricochet_plot::PlotError),
    #[error(transparent)]
    Io(#[from] ricochet_io::IoError),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A message that already names the input at fault.
    #[error("{0}")]
    Message(String),
    /// Another error with what was being done (`reading lattice x.json: ...`). The inner
    /// error is part of the message, not a `source`, so a chain printer does not repeat it.
    #[error("{context}: {inner}")]
    Context {
        context: String,
        inner: Box<PipelineError>,
    },
}

/// A [`PipelineError::Message`].
pub fn message(text: impl Into<String>) -> PipelineError {
    PipelineError::Message(text.into())
}

/// Adds what was being done to an error.
pub trait Context<T> {
    fn context(self, what: impl std::fmt::Display) -> Result<T, PipelineError>;
}

impl<T, E: Into<PipelineError>> Context<T> for Result<T, E> {
    fn context(self, what: impl std::fmt::Display) -> Result<T, PipelineError> {
        self.map_err(|e| PipelineError::Context {
            context: what.to_string(),
            inner: Box::new(e.into()),
        })
    }
}

pub type Result<T, E = PipelineError> = std::result::Result<T, E>;
