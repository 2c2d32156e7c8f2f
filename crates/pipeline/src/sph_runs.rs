//! Kept SPH runs: a study that runs many scenes (`sph validate`, `sph bench`, the design
//! check's SPH stage) runs each into its own folder and reuses one finished there before for
//! the same scene and results version (`ricochet_scene::kept`); a stale one is run again.

use std::path::Path;
use std::sync::atomic::AtomicBool;

pub use ricochet_scene::kept::{kept, kinetic_fractions, kinetic_history, Kept};
use ricochet_scene::Scene;

use crate::error::Result;
use crate::sph_check::{run_scene, SceneRun, MAX_PARTICLES};

/// How a kept run's summary came about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reuse {
    /// Run now: nothing was kept for the scene.
    Ran,
    /// Kept from an earlier run of the same scene and results version.
    Kept,
    /// Run again: the kept run was by another results version (`None`: before versioning).
    Stale(Option<u64>),
}

impl Reuse {
    /// Whether the summary is a kept one (not run now).
    pub fn kept(self) -> bool {
        self == Reuse::Kept
    }

    /// What a progress line says of it: nothing for a fresh run.
    pub fn note(self) -> String {
        match self {
            Reuse::Ran => String::new(),
            Reuse::Kept => " (kept)".into(),
            Reuse::Stale(v) => format!(
                " (run again: the kept run was by results version {}, this build's is {})",
                v.map_or("none".to_string(), |v| v.to_string()),
                ricochet_scene::RESULTS_VERSION
            ),
        }
    }
}

/// Runs `scene` into `dir`, or reuses the run of the same scene and results version finished
/// there: (the summary as JSON, how it came about). A stale run is run again. The caller judges
/// the summary's `stop_reason`.
pub fn run_kept(
    dir: &Path,
    scene: &Scene,
    stop: Option<&AtomicBool>,
) -> Result<(serde_json::Value, Reuse)> {
    let reuse = match kept(dir, scene) {
        Kept::Finished(v) => return Ok((v, Reuse::Kept)),
        Kept::Absent => Reuse::Ran,
        Kept::Stale(v) => Reuse::Stale(v),
    };
    let r = run_scene(
        &SceneRun {
            scene: scene.clone(),
            out_dir: dir.to_path_buf(),
            restart: false,
            max_particles: MAX_PARTICLES,
        },
        stop,
        None,
    )?;
    Ok((serde_json::to_value(&r)?, reuse))
}
