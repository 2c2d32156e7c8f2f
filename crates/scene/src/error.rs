//! The scene crate's error: the libraries' errors it meets, plus messages that name the
//! scene's field (or the flag that set it) with its value and allowed range.

use ricochet_units::RangeError;

/// Why a scene could not be read, built or run.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error(transparent)]
    Invalid(#[from] RangeError),
    #[error(transparent)]
    Materials(#[from] ricochet_materials::MaterialError),
    #[error(transparent)]
    Lattice(#[from] ricochet_lattice::LatticeError),
    #[error(transparent)]
    Trajectory(#[from] ricochet_schonberg::TrajectoryError),
    #[error(transparent)]
    Raytrace(#[from] ricochet_raytrace::RaytraceError),
    #[error(transparent)]
    Sph(#[from] ricochet_sph::SphError),
    #[error(transparent)]
    Io(#[from] ricochet_io::IoError),
    #[error(transparent)]
    Json(#[from] serde_json::Error),
    /// A message that already names the input at fault.
    #[error("{0}")]
    Message(String),
    /// Another error with what was being done (`lattice x.json: ...`). The inner error is part
    /// of the message, not a `source`, so a chain printer does not repeat it.
    #[error("{context}: {inner}")]
    Context {
        context: String,
        inner: Box<SceneError>,
    },
}

/// A [`SceneError::Message`].
pub fn message(text: impl Into<String>) -> SceneError {
    SceneError::Message(text.into())
}

/// Adds what was being done to an error.
pub trait Context<T> {
    fn context(self, what: impl std::fmt::Display) -> Result<T, SceneError>;
}

impl<T, E: Into<SceneError>> Context<T> for Result<T, E> {
    fn context(self, what: impl std::fmt::Display) -> Result<T, SceneError> {
        self.map_err(|e| SceneError::Context {
            context: what.to_string(),
            inner: Box::new(e.into()),
        })
    }
}

pub type Result<T, E = SceneError> = std::result::Result<T, E>;
