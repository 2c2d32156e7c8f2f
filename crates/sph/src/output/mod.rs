//! Run output: VTU frames with a PVD index for ParaView (`frames.rs`), a CSV energy and momentum
//! history per body (`history.rs`), and checkpoints that a continued run restarts from bit for
//! bit (`checkpoint.rs`). Every file is written to a temporary name and renamed, so an
//! interrupted run never leaves a torn file.

mod checkpoint;
mod frames;
mod history;

use std::path::Path;

use crate::SphError;

pub use checkpoint::{checkpoint, read_checkpoint, restore, write_checkpoint};
pub use frames::{pvd, vtu, vtu_bytes, FrameEncoding};
pub use history::{history_header, history_row};

pub(super) fn io(path: &Path, e: std::io::Error) -> SphError {
    SphError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}

/// Writes `bytes` to `path` through the one atomic writer (ricochet-io).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SphError> {
    ricochet_io::write_atomic(path, bytes).map_err(|e| SphError::Io {
        path: e.path.display().to_string(),
        message: e.message,
    })
}
