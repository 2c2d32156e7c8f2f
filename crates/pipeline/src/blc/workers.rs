//! The workers of a ballistic-limit sweep: one run into its folder ([`run_one`]), the
//! [`Workers`] a schedule hands runs to, and [`LocalWorkers`], threads of this process each
//! running on its own pool.

use std::path::Path;
use std::sync::atomic::AtomicBool;
use std::sync::{mpsc, Arc, Mutex};

use serde::{Deserialize, Serialize};

use crate::blc::log::RunRecord;
use crate::blc::{BlcRun, CriticalSide};
use crate::error::{message, Result};

/// How a started run ended.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Finished {
    Done(RunRecord),
    /// Stopped by Ctrl-C: nothing recorded, it runs again on resume.
    Interrupted(BlcRun),
    /// The worker could not run it (a panic, a lost rank): handed out again.
    Lost(BlcRun, String),
}

/// Runs one run of a sweep into its folder (a finished run found there is reused) on a pool
/// of `threads_per_run` threads.
pub fn run_one(run: &BlcRun, root: &Path, stop: Option<&AtomicBool>) -> Finished {
    let go = || -> Result<Finished> {
        let s = &run.study;
        let scene = match s.scene(run.velocity_km_s, run.angle_deg, run.diameter_mm) {
            Ok(scene) => scene,
            // The same on every worker: a result of the point, not a lost run.
            Err(e) => return Ok(Finished::Done(RunRecord::error(run, e.to_string()))),
        };
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(s.threads_per_run)
            .build()
            .map_err(|e| message(format!("a thread pool for the run: {e}")))?;
        let dir = run.dir(root);
        let (summary, _) = pool.install(|| crate::sph_runs::run_kept(&dir, &scene, stop))?;
        let stop_reason = summary["stop_reason"].as_str().unwrap_or("").to_string();
        if stop_reason == "interrupted" {
            return Ok(Finished::Interrupted(run.clone()));
        }
        let verdict = if stop_reason == "failed" {
            "error".to_string()
        } else {
            summary["verdict"].as_str().unwrap_or("none").to_string()
        };
        let counted = match (verdict.as_str(), s.critical_counts_as) {
            ("fail", _) | ("critical", CriticalSide::Fail) => "fail",
            ("pass", _) | ("critical", CriticalSide::Pass) => "pass",
            _ => "error",
        };
        Ok(Finished::Done(RunRecord {
            velocity_km_s: run.velocity_km_s,
            angle_deg: run.angle_deg,
            diameter_mm: run.diameter_mm,
            scene_hash: crate::blc::log::scene_hash(&scene),
            results_version: ricochet_scene::RESULTS_VERSION,
            verdict,
            counted_as: counted.into(),
            stop_reason,
            rear_wall: summary.get("rear_wall").cloned().unwrap_or_default(),
            error: summary["error"].as_str().map(String::from),
            particles: summary["particles"].as_u64().unwrap_or(0),
            steps: summary["steps"].as_u64().unwrap_or(0),
            time_us: summary["time_us"].as_f64().unwrap_or(0.0),
            wall_time_s: summary["wall_time_s"].as_f64().unwrap_or(0.0),
        }))
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(go)) {
        Ok(Ok(f)) => f,
        Ok(Err(e)) => Finished::Lost(run.clone(), e.to_string()),
        Err(p) => Finished::Lost(
            run.clone(),
            p.downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_else(|| "a panic".into()),
        ),
    }
}

/// Where runs go: threads of this process, or MPI ranks.
pub trait Workers {
    /// Runs that may be in flight at once.
    fn capacity(&self) -> usize;
    fn start(&mut self, run: BlcRun) -> Result<()>;
    /// Blocks until a started run ends.
    fn wait(&mut self) -> Result<Finished>;
}

/// `jobs` worker threads of this process, each run on its own pool.
pub struct LocalWorkers {
    jobs: usize,
    send: Option<mpsc::Sender<BlcRun>>,
    done: mpsc::Receiver<Finished>,
    threads: Vec<std::thread::JoinHandle<()>>,
}

impl LocalWorkers {
    pub fn new(jobs: usize, root: &Path, stop: Option<Arc<AtomicBool>>) -> Self {
        let (send, recv) = mpsc::channel::<BlcRun>();
        let (done_send, done) = mpsc::channel();
        let recv = Arc::new(Mutex::new(recv));
        let threads = (0..jobs.max(1))
            .map(|_| {
                let recv = Arc::clone(&recv);
                let done = done_send.clone();
                let root = root.to_path_buf();
                let stop = stop.clone();
                std::thread::spawn(move || loop {
                    let job = match recv.lock() {
                        Ok(r) => r.recv(),
                        Err(_) => return,
                    };
                    let Ok(run) = job else { return };
                    let f = run_one(&run, &root, stop.as_deref());
                    if done.send(f).is_err() {
                        return;
                    }
                })
            })
            .collect();
        Self {
            jobs: jobs.max(1),
            send: Some(send),
            done,
            threads,
        }
    }

    /// A run that ended, if one has (without waiting).
    pub fn try_wait(&mut self) -> Option<Finished> {
        self.done.try_recv().ok()
    }
}

impl Workers for LocalWorkers {
    fn capacity(&self) -> usize {
        self.jobs
    }
    fn start(&mut self, run: BlcRun) -> Result<()> {
        self.send
            .as_ref()
            .and_then(|s| s.send(run).ok())
            .ok_or_else(|| message("the sweep's worker threads have stopped"))
    }
    fn wait(&mut self) -> Result<Finished> {
        self.done
            .recv()
            .map_err(|_| message("the sweep's worker threads have stopped"))
    }
}

impl Drop for LocalWorkers {
    fn drop(&mut self) {
        self.send = None;
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}
