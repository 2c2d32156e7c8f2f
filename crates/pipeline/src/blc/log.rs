//! `DIR/runs.jsonl`: one line per finished run of a ballistic-limit sweep, the file rewritten
//! atomically (a temporary file renamed over it) after each, so a killed sweep keeps every
//! run that had finished and never a torn line. A record counts for a study only when its
//! scene hash is the hash of the scene the study builds for that run now and it was computed
//! by this build's results version (`ricochet_scene::RESULTS_VERSION`).

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::blc::BlcStudy;
use crate::error::{message, Result};
use crate::scene::Scene;

/// One finished run: its inputs, the verdict and its evidence, and its cost.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub diameter_mm: Real,
    /// FNV-1a of the resolved scene's JSON.
    pub scene_hash: String,
    /// The results version of the build that ran it (0: a build before the versioning); a
    /// record of another version is stale and its run is done again.
    #[serde(default)]
    pub results_version: u32,
    /// `pass`, `critical`, `fail`, or `error` (the run failed).
    pub verdict: String,
    /// `pass` or `fail` after the study's rule for `critical`; `error`.
    pub counted_as: String,
    /// `completed`, `settled` (stopped at perforation) or `failed`.
    pub stop_reason: String,
    /// `summary.json`'s `rear_wall`: perforation, bulge, damage, mass through, spall.
    pub rear_wall: serde_json::Value,
    pub error: Option<String>,
    pub particles: u64,
    pub steps: u64,
    pub time_us: Real,
    pub wall_time_s: Real,
}

impl RunRecord {
    /// A run whose scene could not be built.
    pub fn error(run: &crate::blc::BlcRun, why: String) -> Self {
        Self {
            velocity_km_s: run.velocity_km_s,
            angle_deg: run.angle_deg,
            diameter_mm: run.diameter_mm,
            scene_hash: String::new(),
            results_version: ricochet_scene::RESULTS_VERSION,
            verdict: "error".into(),
            counted_as: "error".into(),
            stop_reason: "not started".into(),
            rear_wall: serde_json::Value::Null,
            error: Some(why),
            particles: 0,
            steps: 0,
            time_us: 0.0,
            wall_time_s: 0.0,
        }
    }
}

/// The hash that ties a record to its scene.
pub fn scene_hash(scene: &Scene) -> String {
    crate::fnv_hash(&serde_json::to_string(&scene.resolved()).unwrap_or_default())
}

/// The records of a sweep folder.
pub struct RunLog {
    path: PathBuf,
    records: Vec<RunRecord>,
    /// The lines as read or written: kept, not re-serialised, so a line never changes.
    lines: Vec<String>,
    /// Whether a record's scene is the study's (by index), computed once.
    valid: RefCell<HashMap<usize, bool>>,
}

impl RunLog {
    /// Reads `path` if it exists; a line that does not parse is an error naming it.
    pub fn open(path: &Path) -> Result<Self> {
        let mut records = Vec::new();
        let mut lines = Vec::new();
        if let Ok(text) = std::fs::read_to_string(path) {
            for (k, line) in text.lines().enumerate() {
                if line.trim().is_empty() {
                    continue;
                }
                lines.push(line.to_string());
                records.push(serde_json::from_str(line).map_err(|e| {
                    message(format!(
                        "{} line {}: {e} (delete the line or the file to run it again)",
                        path.display(),
                        k + 1
                    ))
                })?);
            }
        }
        Ok(Self {
            path: path.to_path_buf(),
            records,
            lines,
            valid: RefCell::new(HashMap::new()),
        })
    }

    pub fn len(&self) -> usize {
        self.records.len()
    }

    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    pub fn records(&self) -> &[RunRecord] {
        &self.records
    }

    /// Appends a record and rewrites the file atomically.
    pub fn append(&mut self, r: &RunRecord) -> Result<()> {
        self.records.push(r.clone());
        self.lines.push(serde_json::to_string(r)?);
        let mut text = String::new();
        for l in &self.lines {
            text += l;
            text.push('\n');
        }
        ricochet_io::write_atomic(&self.path, text.as_bytes())?;
        Ok(())
    }

    /// The records of one point whose scene is the study's, in the order they finished.
    pub fn results(
        &self,
        study: &BlcStudy,
        velocity_km_s: Real,
        angle_deg: Real,
    ) -> Vec<&RunRecord> {
        let mut valid = self.valid.borrow_mut();
        self.records
            .iter()
            .enumerate()
            .filter(|(_, r)| r.velocity_km_s == velocity_km_s && r.angle_deg == angle_deg)
            .filter(|(i, r)| {
                *valid.entry(*i).or_insert_with(|| {
                    if r.results_version != ricochet_scene::RESULTS_VERSION {
                        return false;
                    }
                    match study.scene(r.velocity_km_s, r.angle_deg, r.diameter_mm) {
                        Ok(s) => scene_hash(&s) == r.scene_hash,
                        Err(_) => r.scene_hash.is_empty(),
                    }
                })
            })
            .map(|(_, r)| r)
            .collect()
    }
}
