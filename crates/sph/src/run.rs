//! The run driver: steps a simulation to its end time and writes what a user keeps of it
//! (energies in the summary and history are per unit area in 1-D and per unit length in 2-D):
//! VTU frames with a PVD index, the CSV history, checkpoints, and a JSON summary (particles,
//! steps, time-step range, wall time, energy budget and its error, why it stopped). A stop flag
//! (set by Ctrl-C in the CLI) ends the run after the current step with a checkpoint and the
//! summary, so an interrupted run loses nothing it had finished.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use ricochet_units::Real;
use serde::Serialize;

use crate::output::{
    history_header, history_row, pvd, vtu_bytes, write_atomic, write_checkpoint, FrameEncoding,
};
use crate::sim::Simulation;
use crate::SphError;

/// What the driver does besides stepping.
pub struct RunControl<'a> {
    /// End time (s).
    pub t_end: Real,
    /// Output folder; `None` writes nothing.
    pub out_dir: Option<&'a Path>,
    /// Time between VTU frames (s); `None` for no frames.
    pub frame_interval: Option<Real>,
    /// Time between history rows (s); 0 for every step.
    pub history_interval: Real,
    /// Time between checkpoints (s); one is always written at the end or on a stop.
    pub checkpoint_interval: Option<Real>,
    /// Set to stop after the current step (Ctrl-C).
    pub stop: Option<&'a AtomicBool>,
    /// Called after every step with (time, end time, steps).
    pub progress: Option<&'a mut dyn FnMut(Real, Real, u64)>,
    /// What the run was made from, recorded in its checkpoints (see `output::checkpoint`).
    pub inputs: String,
    /// Binary (default) or ASCII frames.
    pub frame_encoding: FrameEncoding,
}

/// What a caller measures during a run (the pipeline's debris clouds and rear-wall evidence):
/// sampled at every history row, its columns appended to the history, its fields to the frames,
/// and its state saved beside every checkpoint (`observer.json`) so a restart continues it.
pub trait Observer<const D: usize> {
    /// Names (with units) of the columns `sample` returns.
    fn columns(&self) -> Vec<String>;
    /// Called at every history row; the values of `columns`.
    fn sample(&mut self, sim: &Simulation<D>) -> Vec<Real>;
    /// Per-particle fields for a frame (name, one value per particle in the current order).
    fn fields(&self, sim: &Simulation<D>) -> Vec<(String, Vec<Real>)>;
    /// The state to save beside a checkpoint.
    fn state(&self) -> String;
    /// Called after every step (cheap work only: it runs at the step rate).
    fn after_step(&mut self, _sim: &Simulation<D>) {}
    /// Called after every history row: `Some(reason)` ends the run there, when nothing the
    /// rest of the run can do would change what the observer measures (an early stop).
    fn settled(&self, _sim: &Simulation<D>) -> Option<String> {
        None
    }
}

/// Why the run ended.
#[derive(Debug, Clone, PartialEq)]
pub enum StopReason {
    Completed,
    /// The observer found the outcome settled before the end time (the reason why).
    Settled(String),
    Interrupted,
    Failed(String),
}

impl StopReason {
    pub fn name(&self) -> &'static str {
        match self {
            StopReason::Completed => "completed",
            StopReason::Settled(_) => "settled",
            StopReason::Interrupted => "interrupted",
            StopReason::Failed(_) => "failed",
        }
    }
}

/// The run's record.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Spatial dimension: energies are J per m^2 in 1-D, per m in 2-D, J in 3-D (particle
    /// masses are per unit area or length there).
    pub dimension: usize,
    /// An axisymmetric r-z run (2-D with ring masses: energies in J).
    pub axisymmetric: bool,
    pub particles: usize,
    pub steps: u64,
    pub time: Real,
    pub dt_range: (Real, Real),
    pub wall_time_s: Real,
    pub energy_initial: Real,
    pub energy_final: Real,
    pub kinetic_final: Real,
    pub internal_final: Real,
    pub stop: StopReason,
    pub frames: usize,
    pub checkpoint: Option<PathBuf>,
    /// Right-hand sides evaluated and neighbour lists built over the whole run (a restarted
    /// run counts from the start), the mean neighbour count at the end, and where the wall
    /// time of this invocation went.
    pub evaluations: u64,
    pub list_builds: u64,
    pub mean_neighbours: Real,
    pub timings: crate::Timings,
    /// The share of particle-steps that slept (sleeping particles; 0 without).
    pub slept_fraction: Real,
    /// What the block steps did (all zero without them).
    pub block: crate::BlockStats,
}

impl Summary {
    /// (final - initial) / initial total energy.
    pub fn energy_error(&self) -> Real {
        (self.energy_final - self.energy_initial)
            / self.energy_initial.abs().max(Real::MIN_POSITIVE)
    }

    /// The summary as JSON, units in the field names ([`SummaryFile`]).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(&SummaryFile::from(self)).unwrap_or_default()
    }
}

/// Where the wall time went (s).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimingsFile {
    pub search: Real,
    pub pack: Real,
    pub pairs: Real,
    pub gradients: Real,
    pub update: Real,
}

/// `summary.json`: the run's record with the unit in every field name.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SummaryFile {
    pub dimension: usize,
    /// `plane` (1-D, 2-D plane strain, 3-D) or `axisymmetric` (2-D r-z).
    pub geometry: &'static str,
    /// J/m2 in 1-D, J/m in 2-D plane strain, J in 3-D and axisymmetric runs.
    pub energy_unit: &'static str,
    pub particles: usize,
    pub steps: u64,
    pub time_us: Real,
    pub dt_min_s: Real,
    pub dt_max_s: Real,
    pub wall_time_s: Real,
    pub energy_initial_j: Real,
    pub energy_final_j: Real,
    pub kinetic_final_j: Real,
    pub internal_final_j: Real,
    pub energy_error_relative: Real,
    pub stopped: &'static str,
    pub error: Option<String>,
    pub frames: usize,
    pub checkpoint: Option<String>,
    pub rhs_evaluations: u64,
    pub neighbour_list_builds: u64,
    pub mean_neighbours: Real,
    /// The share of particle-steps that slept (sleeping particles).
    pub slept_fraction: Real,
    /// Block steps (absent without them): cycles, substeps, cycles ended early for a particle
    /// whose limit fell below the substep, and the evaluated particle-substeps over the awake
    /// ones (the share of the single-rate work).
    pub block_steps: Option<BlockStepsFile>,
    pub time_in_s: TimingsFile,
}

/// What the block steps did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlockStepsFile {
    pub cycles: u64,
    pub substeps: u64,
    pub synchronisations: u64,
    pub work_fraction: Real,
}

impl From<&Summary> for SummaryFile {
    fn from(s: &Summary) -> Self {
        Self {
            dimension: s.dimension,
            geometry: if s.axisymmetric {
                "axisymmetric"
            } else {
                "plane"
            },
            energy_unit: if s.axisymmetric {
                "J"
            } else {
                ["J/m2", "J/m", "J"][s.dimension.clamp(1, 3) - 1]
            },
            particles: s.particles,
            steps: s.steps,
            time_us: s.time * 1e6,
            dt_min_s: s.dt_range.0,
            dt_max_s: s.dt_range.1,
            wall_time_s: s.wall_time_s,
            energy_initial_j: s.energy_initial,
            energy_final_j: s.energy_final,
            kinetic_final_j: s.kinetic_final,
            internal_final_j: s.internal_final,
            energy_error_relative: s.energy_error(),
            stopped: s.stop.name(),
            error: match &s.stop {
                StopReason::Failed(m) => Some(m.clone()),
                _ => None,
            },
            frames: s.frames,
            checkpoint: s.checkpoint.as_ref().map(|p| p.display().to_string()),
            rhs_evaluations: s.evaluations,
            neighbour_list_builds: s.list_builds,
            mean_neighbours: s.mean_neighbours,
            slept_fraction: s.slept_fraction,
            block_steps: (s.block.cycles > 0).then(|| BlockStepsFile {
                cycles: s.block.cycles,
                substeps: s.block.substeps,
                synchronisations: s.block.syncs,
                work_fraction: s.block.work_fraction(),
            }),
            time_in_s: TimingsFile {
                search: s.timings.search,
                pack: s.timings.pack,
                pairs: s.timings.pairs,
                gradients: s.timings.gradients,
                update: s.timings.update,
            },
        }
    }
}

/// Steps `sim` to `control.t_end`, writing frames, history, checkpoints and the summary.
/// A failing step is reported in the summary (and returned as the error of the last result);
/// output up to it is kept.
pub fn run<const D: usize>(
    sim: &mut Simulation<D>,
    control: RunControl<'_>,
) -> Result<Summary, SphError> {
    run_observed(sim, control, None)
}

/// [`run`] with an [`Observer`].
pub fn run_observed<const D: usize>(
    sim: &mut Simulation<D>,
    mut control: RunControl<'_>,
    mut observer: Option<&mut dyn Observer<D>>,
) -> Result<Summary, SphError> {
    let start = Instant::now();
    let bodies = sim
        .particles
        .body
        .iter()
        .copied()
        .max()
        .map_or(1, |b| b as usize + 1);
    let e0 = sim.totals().energy();
    let mut history = history_header::<D>(bodies);
    if let Some(o) = observer.as_ref() {
        history.pop();
        for c in o.columns() {
            history.push(',');
            history.push_str(&c);
        }
        history.push('\n');
    }
    let mut frames: Vec<(Real, String)> = Vec::new();
    // A restarted run (its clock past zero) keeps what the earlier run wrote before that time.
    if let (Some(dir), true) = (control.out_dir, sim.time > 0.0) {
        if let Ok(old) = std::fs::read_to_string(dir.join("history.csv")) {
            for line in old.lines().skip(1) {
                let t_us: Real = line
                    .split(',')
                    .next()
                    .and_then(|c| c.parse().ok())
                    .unwrap_or(Real::INFINITY);
                if t_us * 1e-6 < sim.time * (1.0 - 1e-12) {
                    history.push_str(line);
                    history.push('\n');
                }
            }
        }
        if let Ok(old) = std::fs::read_to_string(dir.join("frames.pvd")) {
            for line in old.lines().filter(|l| l.contains("<DataSet")) {
                let attr = |name: &str| {
                    line.split(&format!("{name}=\""))
                        .nth(1)
                        .and_then(|r| r.split('"').next())
                };
                if let (Some(ts), Some(f)) = (
                    attr("timestep").and_then(|s| s.parse::<Real>().ok()),
                    attr("file"),
                ) {
                    if ts < sim.time * (1.0 - 1e-12) {
                        frames.push((ts, f.to_string()));
                    }
                }
            }
        }
    }
    // The frame and row schedules continue where the interrupted run's stood: one interval
    // added per kept frame (row), in the same order of additions, so the restarted run writes
    // its frames at the same steps as the uninterrupted one.
    let mut next_frame = 0.0;
    if let Some(iv) = control.frame_interval {
        for _ in 0..frames.len() {
            next_frame += iv.max(Real::MIN_POSITIVE);
        }
    }
    let mut next_row = 0.0;
    for _ in 0..history.lines().count().saturating_sub(1) {
        next_row += control.history_interval;
    }
    let mut next_ckpt = sim.time;
    if let Some(dir) = control.out_dir {
        std::fs::create_dir_all(dir.join("frames")).map_err(|e| SphError::Io {
            path: dir.display().to_string(),
            message: e.to_string(),
        })?;
    }
    let (out_dir, encoding) = (control.out_dir, control.frame_encoding);
    let write_frame = |sim: &Simulation<D>,
                       extra: &[(String, Vec<Real>)],
                       frames: &mut Vec<(Real, String)>|
     -> Result<(), SphError> {
        if let Some(dir) = out_dir {
            let name = format!("frames/frame_{:05}.vtu", frames.len());
            // (Numbering continues after the frames a restarted run kept.)
            write_atomic(&dir.join(&name), &vtu_bytes(sim, extra, encoding))?;
            frames.push((sim.time, name));
            write_atomic(&dir.join("frames.pvd"), pvd(frames).as_bytes())?;
        }
        Ok(())
    };
    let mut stop = StopReason::Completed;
    let mut checkpoint = None;
    loop {
        if let Some(iv) = control.frame_interval {
            if sim.time >= next_frame * (1.0 - 1e-12) {
                let extra = observer.as_ref().map(|o| o.fields(sim)).unwrap_or_default();
                write_frame(sim, &extra, &mut frames)?;
                next_frame += iv.max(Real::MIN_POSITIVE);
            }
        }
        if sim.time >= next_row * (1.0 - 1e-12) {
            let mut row = history_row(sim, bodies);
            if let Some(o) = observer.as_mut() {
                row.pop();
                for v in o.sample(sim) {
                    let _ = write!(row, ",{v:e}");
                }
                row.push('\n');
            }
            history.push_str(&row);
            next_row += control.history_interval;
            if let Some(why) = observer.as_ref().and_then(|o| o.settled(sim)) {
                stop = StopReason::Settled(why);
                break;
            }
        }
        if let (Some(dir), Some(iv)) = (control.out_dir, control.checkpoint_interval) {
            if sim.time >= next_ckpt * (1.0 - 1e-12) && sim.steps > 0 {
                let path = dir.join("checkpoint.bin");
                write_checkpoint(sim, &control.inputs, &path)?;
                // The history (and the observer's state) up to the checkpoint goes with it, so
                // a killed run keeps both.
                write_atomic(&dir.join("history.csv"), history.as_bytes())?;
                if let Some(o) = observer.as_ref() {
                    write_atomic(&dir.join("observer.json"), o.state().as_bytes())?;
                }
                checkpoint = Some(path);
                next_ckpt += iv;
            }
        }
        if sim.time >= control.t_end * (1.0 - 1e-12) {
            break;
        }
        if control.stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
            stop = StopReason::Interrupted;
            break;
        }
        // Block steps synchronise at the next output.
        let mut horizon = next_row;
        if control.frame_interval.is_some() {
            horizon = horizon.min(next_frame);
        }
        if control.out_dir.is_some() && control.checkpoint_interval.is_some() {
            horizon = horizon.min(next_ckpt);
        }
        sim.set_block_horizon(horizon);
        if let Err(e) = sim.step_toward(control.t_end) {
            stop = StopReason::Failed(e.to_string());
            break;
        }
        if let Some(o) = observer.as_mut() {
            o.after_step(sim);
        }
        if let Some(cb) = control.progress.as_mut() {
            cb(sim.time, control.t_end, sim.steps);
        }
    }
    if let Some(dir) = control.out_dir {
        write_atomic(&dir.join("history.csv"), history.as_bytes())?;
        if !matches!(stop, StopReason::Failed(_)) {
            if control.frame_interval.is_some() && frames.last().is_none_or(|f| f.0 < sim.time) {
                let extra = observer.as_ref().map(|o| o.fields(sim)).unwrap_or_default();
                write_frame(sim, &extra, &mut frames)?;
            }
            let path = dir.join("checkpoint.bin");
            write_checkpoint(sim, &control.inputs, &path)?;
            if let Some(o) = observer.as_ref() {
                write_atomic(&dir.join("observer.json"), o.state().as_bytes())?;
            }
            checkpoint = Some(path);
        }
    }
    let t = sim.totals();
    let summary = Summary {
        dimension: D,
        axisymmetric: sim.options.axisymmetric,
        particles: sim.particles.len(),
        steps: sim.steps,
        time: sim.time,
        dt_range: sim.dt_range,
        wall_time_s: start.elapsed().as_secs_f64(),
        energy_initial: e0,
        energy_final: t.energy(),
        kinetic_final: t.kinetic,
        internal_final: t.internal,
        stop,
        frames: frames.len(),
        checkpoint,
        evaluations: sim.evaluations,
        list_builds: sim.list_builds,
        mean_neighbours: sim.mean_neighbours,
        timings: sim.timings,
        slept_fraction: sim.slept as Real
            / (sim.steps.max(1) as Real * sim.particles.len().max(1) as Real),
        block: sim.block_stats(),
    };
    if let Some(dir) = control.out_dir {
        write_atomic(&dir.join("summary.json"), summary.to_json().as_bytes())?;
    }
    Ok(summary)
}
