//! `ricochet blc`: a shield's ballistic-limit curve from SPH verdicts (docs/ballistic-limit-sph.md).
//! At each velocity and angle a bracket search on the projectile diameter (`blc_search`);
//! every finished run appended to `DIR/runs.jsonl` (`blc_log`) so an interrupted sweep resumes
//! where it stopped; runs in parallel on this machine's cores ([`LocalWorkers`]) or on MPI
//! ranks (`blc_mpi`, feature `mpi`); the fit and the Whipple comparison in `blc_curve`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};

use ricochet_ballistic::{whipple_limit, Equation, Impact, WhippleShield};
use ricochet_materials::MaterialLibrary;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use crate::blc_curve::{build_report, BlcReport};
use crate::blc_log::{RunLog, RunRecord};
use crate::blc_search::{self, Limits, Next, Status};
use crate::error::{message, Result};
use crate::scene::{Body, Dimension, LatticeCells, Scene};
use crate::sph_check::{LatticeShot, WhippleShot};

/// The shield a sweep is run on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum BlcShield {
    /// A lattice file or `zheng2025` (`zheng2025-revolved` in r-z), shot at `offset_mm`.
    Lattice {
        lattice: String,
        offset_mm: Real,
        cells: LatticeCells,
    },
    Whipple {
        bumper_thickness_mm: Real,
        spacing_mm: Real,
        wall_thickness_mm: Real,
        bumper_material: String,
        wall_material: String,
    },
    /// A scene file's text whose projectile's `diameter_mm` is `"{diameter_mm}"`; the sweep
    /// also sets the projectile's speed and angle (`"{velocity_km_s}"`, `"{angle_deg}"` may
    /// stand for them too).
    Scene { name: String, text: String },
}

/// Which side a `critical` verdict (damage or bulge of the rear wall, no perforation) counts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CriticalSide {
    Fail,
    Pass,
}

/// A ballistic-limit sweep, everything a worker on another machine needs to rebuild its runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlcStudy {
    pub shield: BlcShield,
    pub projectile_material: String,
    /// Ignored for a scene (it has its own).
    pub dimension: Dimension,
    pub velocities_km_s: Vec<Real>,
    pub angles_deg: Vec<Real>,
    pub tolerance_mm: Real,
    pub critical_counts_as: CriticalSide,
    /// The shield's spacing (mm); `None`: three particles through the thinnest plate.
    pub particle_spacing_mm: Option<Real>,
    pub min_diameter_mm: Real,
    pub max_diameter_mm: Real,
    pub max_runs_per_point: usize,
    /// Threads of each run: part of the study because the pair pass sums in per-thread order,
    /// so the same run on another thread count can end on other bits.
    pub threads_per_run: usize,
    /// The first diameter of a point with no calibrated start (mm); `None`: from NNO.
    pub initial_guess_mm: Option<Real>,
}

impl BlcStudy {
    /// The defaults of `ricochet blc` for a shield.
    pub fn new(shield: BlcShield, dimension: Dimension) -> Self {
        Self {
            shield,
            projectile_material: "al2017-t4".into(),
            dimension,
            velocities_km_s: (3..=8).map(Real::from).collect(),
            angles_deg: vec![0.0],
            tolerance_mm: 0.1,
            critical_counts_as: CriticalSide::Fail,
            particle_spacing_mm: None,
            min_diameter_mm: 0.3,
            max_diameter_mm: 20.0,
            max_runs_per_point: 12,
            threads_per_run: 1,
            initial_guess_mm: None,
        }
    }

    /// Checks every field; errors name the flag, the value and the allowed range.
    pub fn check(&self) -> Result<()> {
        use crate::inputs::{bounded, MAX_VELOCITY_KM_S};
        if self.velocities_km_s.is_empty() || self.angles_deg.is_empty() {
            return Err(message(
                "--velocities and --angles need at least one value each",
            ));
        }
        for &v in &self.velocities_km_s {
            bounded("--velocities", v, MAX_VELOCITY_KM_S, "km/s")?;
        }
        for &a in &self.angles_deg {
            if !(a.is_finite() && (0.0..90.0).contains(&a)) {
                return Err(message(format!(
                    "--angles = {a} deg is outside the allowed range [0, 90) deg"
                )));
            }
        }
        if !(self.tolerance_mm.is_finite() && (0.005..=5.0).contains(&self.tolerance_mm)) {
            return Err(message(format!(
                "--tolerance-mm = {} mm is outside the allowed range [0.005, 5] mm",
                self.tolerance_mm
            )));
        }
        bounded("--min-diameter-mm", self.min_diameter_mm, 100.0, "mm")?;
        bounded("--max-diameter-mm", self.max_diameter_mm, 100.0, "mm")?;
        if self.max_diameter_mm <= self.min_diameter_mm {
            return Err(message(format!(
                "--max-diameter-mm = {} mm must be above --min-diameter-mm = {} mm",
                self.max_diameter_mm, self.min_diameter_mm
            )));
        }
        if !(1..=100).contains(&self.max_runs_per_point) {
            return Err(message(format!(
                "--max-runs-per-point = {} is outside the allowed range [1, 100]",
                self.max_runs_per_point
            )));
        }
        if !(1..=256).contains(&self.threads_per_run) {
            return Err(message(format!(
                "--threads-per-run = {} is outside the allowed range [1, 256]",
                self.threads_per_run
            )));
        }
        if let Some(g) = self.initial_guess_mm {
            bounded("--initial-guess-mm", g, 100.0, "mm")?;
        }
        // Every point's first scene must build (bad materials, files, spacings stop here).
        let d = self
            .initial_guess_mm
            .unwrap_or(self.min_diameter_mm.max(1.0));
        self.scene(self.velocities_km_s[0], self.angles_deg[0], d)?;
        Ok(())
    }

    /// The dimension the runs are made in.
    pub fn run_dimension(&self) -> Dimension {
        match &self.shield {
            BlcShield::Scene { text, .. } => Scene::parse_unchecked(&fill(text, 1.0, 1.0, 0.0))
                .map_or(self.dimension, |s| s.dimension),
            _ => self.dimension,
        }
    }

    /// The scene of one run: the shield, a projectile of `diameter_mm` at `velocity_km_s` and
    /// `angle_deg`, with the early stop at perforation on.
    pub fn scene(&self, velocity_km_s: Real, angle_deg: Real, diameter_mm: Real) -> Result<Scene> {
        let mut s = match &self.shield {
            BlcShield::Lattice {
                lattice,
                offset_mm,
                cells,
            } => LatticeShot {
                lattice: lattice.clone(),
                angle_deg,
                velocity_km_s,
                diameter_mm,
                offset_mm: *offset_mm,
                projectile_material: self.projectile_material.clone(),
                dimension: self.dimension,
                particle_spacing_mm: self.particle_spacing_mm,
                end_time_us: Some(lattice_end_time_us(velocity_km_s)),
                cells: *cells,
                allow_thin: false,
            }
            .scene()?,
            BlcShield::Whipple {
                bumper_thickness_mm,
                spacing_mm,
                wall_thickness_mm,
                bumper_material,
                wall_material,
            } => WhippleShot {
                bumper_thickness_mm: *bumper_thickness_mm,
                spacing_mm: *spacing_mm,
                wall_thickness_mm: *wall_thickness_mm,
                bumper_material: bumper_material.clone(),
                wall_material: wall_material.clone(),
                projectile_material: self.projectile_material.clone(),
                diameter_mm,
                velocity_km_s,
                angle_deg,
                dimension: self.dimension,
                particle_spacing_mm: self.particle_spacing_mm,
                end_time_us: None,
                radius_mm: None,
                allow_thin: false,
            }
            .scene()?,
            BlcShield::Scene { text, .. } => {
                if !text.contains("{diameter_mm}") {
                    return Err(message(
                        "--scene: the scene's projectile needs \"diameter_mm\": \"{diameter_mm}\" \
                         (the diameter the sweep varies)",
                    ));
                }
                let mut s =
                    Scene::parse_unchecked(&fill(text, diameter_mm, velocity_km_s, angle_deg))?;
                let n = s
                    .bodies
                    .iter()
                    .filter(|b| matches!(b, Body::Projectile(_)))
                    .count();
                if n != 1 {
                    return Err(message(format!(
                        "--scene: a ballistic-limit sweep needs exactly one projectile body, the \
                         scene has {n}"
                    )));
                }
                for b in &mut s.bodies {
                    if let Body::Projectile(p) = b {
                        p.diameter_mm = diameter_mm;
                        p.speed_km_s = velocity_km_s;
                        p.angle_deg = angle_deg;
                    }
                }
                s
            }
        };
        // A scene's projectile gets the shots' rule (`sph_check::projectile_spacing_mm`): the
        // smallest diameters a search tries stay resolved.
        if let BlcShield::Scene { .. } = &self.shield {
            let dim = s.dimension;
            for b in &mut s.bodies {
                if let Body::Projectile(p) = b {
                    p.particle_spacing_mm = crate::sph_check::projectile_spacing_mm(
                        diameter_mm,
                        p.particle_spacing_mm,
                        dim,
                    );
                }
            }
        }
        s.solver.stop_when_perforated = true;
        s.check()?;
        if !s.bodies.iter().any(|b| match b {
            Body::Whipple(_) | Body::Lattice(_) => true,
            Body::Box(x) => x.role == crate::scene::BodyRole::RearWall,
            _ => false,
        }) {
            return Err(message(
                "the scene has no rear wall (a whipple or lattice body, or a box with role \
                 rear_wall): a sweep needs a verdict",
            ));
        }
        Ok(s)
    }

    /// NNO's critical diameter (mm) of the Whipple a start is taken from: the shield itself, or
    /// a lattice's bumper and rear wall at its depth; `None` for a scene without a Whipple.
    pub fn nno_guess_mm(&self, velocity_km_s: Real, angle_deg: Real) -> Option<Real> {
        let lib = MaterialLibrary::embedded().ok()?;
        let (tb, mb, s, tw, mw) = match &self.shield {
            BlcShield::Whipple {
                bumper_thickness_mm,
                spacing_mm,
                wall_thickness_mm,
                bumper_material,
                wall_material,
            } => (
                *bumper_thickness_mm,
                bumper_material.clone(),
                *spacing_mm,
                *wall_thickness_mm,
                wall_material.clone(),
            ),
            BlcShield::Lattice { lattice, .. } => {
                let w = crate::blc_curve::same_thickness_whipple(lattice).ok()?;
                (
                    w.bumper_thickness_mm,
                    w.material.clone(),
                    w.spacing_mm,
                    w.wall_thickness_mm,
                    w.material,
                )
            }
            BlcShield::Scene { text, .. } => {
                let s = Scene::parse_unchecked(&fill(text, 1.0, velocity_km_s, angle_deg)).ok()?;
                s.bodies.iter().find_map(|b| match b {
                    Body::Whipple(w) => Some((
                        w.bumper_thickness_mm,
                        w.bumper_material.clone(),
                        w.spacing_mm,
                        w.wall_thickness_mm,
                        w.wall_material.clone(),
                    )),
                    _ => None,
                })?
            }
        };
        let (b, w, p) = (
            lib.get(&mb).ok()?,
            lib.get(&mw).ok()?,
            lib.get(&self.projectile_material).ok()?,
        );
        let l = whipple_limit(
            Equation::Nno,
            &WhippleShield {
                bumper_thickness: tb * 1e-3,
                bumper_density: b.density,
                spacing: s * 1e-3,
                wall_thickness: tw * 1e-3,
                wall_density: w.density,
                wall_yield: w.yield_strength,
            },
            &Impact {
                velocity: velocity_km_s * 1e3,
                obliquity: angle_deg.to_radians(),
                projectile_density: p.density,
            },
        )
        .ok()?;
        Some(l.diameter * 1e3)
    }

    fn limits(&self) -> Limits {
        Limits {
            tolerance_mm: self.tolerance_mm,
            min_mm: self.min_diameter_mm,
            max_mm: self.max_diameter_mm,
            max_runs: self.max_runs_per_point,
        }
    }
}

/// The scene text with its placeholders filled in.
fn fill(text: &str, d: Real, v: Real, a: Real) -> String {
    let mut t = text.to_string();
    for (k, x) in [("diameter_mm", d), ("velocity_km_s", v), ("angle_deg", a)] {
        t = t
            .replace(&format!("\"{{{k}}}\""), &format!("{x}"))
            .replace(&format!("{{{k}}}"), &format!("{x}"));
    }
    t
}

/// A lattice run's end (us): the paper's 30 us at 6.23 km/s, scaled with the transit time
/// depth / V, within [20, 60] us.
pub fn lattice_end_time_us(velocity_km_s: Real) -> Real {
    (30.0 * 6.23 / velocity_km_s.max(0.1))
        .clamp(20.0, 60.0)
        .ceil()
}

/// One run of a sweep, as a worker receives it: the study and the point's diameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlcRun {
    pub study: BlcStudy,
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub diameter_mm: Real,
    /// The sweep's folder relative to the workers' root ("" for the main sweep).
    pub sweep: String,
}

impl BlcRun {
    /// The run's folder under the workers' root, named by its inputs.
    pub fn dir(&self, root: &Path) -> PathBuf {
        root.join(&self.sweep).join("runs").join(format!(
            "v{}-a{}-d{:.3}",
            self.velocity_km_s, self.angle_deg, self.diameter_mm
        ))
    }
}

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
            scene_hash: crate::blc_log::scene_hash(&scene),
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

/// Progress of a sweep: a finished run and how many have finished in all.
pub type Progress<'a> = &'a mut dyn FnMut(&RunRecord, usize);

/// The same callback borrowed for a shorter time than it lives (a sweep within a run).
pub type OnRun<'a> = dyn FnMut(&RunRecord, usize) + 'a;

/// One point of the sweep while it runs.
struct Point {
    velocity_km_s: Real,
    angle_deg: Real,
    /// The point whose result calibrates this one's start: its neighbour toward the middle
    /// velocity of its angle (the middle one has none).
    seed: Option<usize>,
    /// Diameters in flight.
    flying: Vec<Real>,
    retries: usize,
    done: Option<Status>,
}

/// What a sweep cost: runs on the search paths, runs made ahead of the search that it did not
/// need, and the wall time (`DIR/sweep.json`; not in curve.json, which does not depend on the
/// workers).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SweepStats {
    pub workers: usize,
    pub runs_on_paths: usize,
    pub runs_ahead_unused: usize,
    pub runs_this_session: usize,
    pub wall_time_s: Real,
    pub run_wall_time_s: Real,
}

/// The sweep in `root/sub` (DIR), with the runs handed to `workers` (whose root is `root`):
/// resumes from `DIR/runs.jsonl`, writes `DIR/study.json`, `DIR/curve.json`, the plots and
/// `DIR/sweep.json`. `Ok(None)` when `stop` interrupted it (every finished run is in
/// runs.jsonl).
///
/// Each point's search is replayed from its start through the recorded verdicts
/// ([`blc_search::replay`]), so it depends on the study alone. Workers left idle (while the
/// seeds calibrate the other points' starts, or at the end) run ahead: the next diameter of
/// either outcome of a run in flight. Their records only spare the search a run when it gets
/// there; they never change its path.
pub fn sweep(
    study: &BlcStudy,
    root: &Path,
    sub: &str,
    workers: &mut dyn Workers,
    stop: Option<&AtomicBool>,
    progress: Option<&mut OnRun<'_>>,
) -> Result<Option<(BlcReport, SweepStats)>> {
    study.check()?;
    let started = std::time::Instant::now();
    let out = &root.join(sub);
    crate::write_json(&out.join("study.json"), study)?;
    let mut log = RunLog::open(&out.join("runs.jsonl"))?;
    let mut progress = progress;
    let mut points = Vec::new();
    for &a in &study.angles_deg {
        let first = points.len();
        let mid = first + (study.velocities_km_s.len() - 1) / 2;
        for (k, &v) in study.velocities_km_s.iter().enumerate() {
            // Outward from the middle velocity: each point starts from its neighbour toward it.
            let i = first + k;
            let seed = match i.cmp(&mid) {
                std::cmp::Ordering::Less => Some(i + 1),
                std::cmp::Ordering::Equal => None,
                std::cmp::Ordering::Greater => Some(i - 1),
            };
            points.push(Point {
                velocity_km_s: v,
                angle_deg: a,
                seed,
                flying: Vec::new(),
                retries: 0,
                done: None,
            });
        }
    }
    let limits = study.limits();
    let mut in_flight = 0;
    let mut session_runs = 0;
    let mut interrupted = false;
    loop {
        let stopping = stop.is_some_and(|s| s.load(Ordering::Relaxed)) || interrupted;
        // Where each point stands, replayed from the records.
        let mut wanted: Vec<(usize, Real, bool)> = Vec::new();
        for i in 0..points.len() {
            if points[i].done.is_some() {
                continue;
            }
            let Some((guess, step)) = start(study, &log, &points, i) else {
                continue;
            };
            let p = &points[i];
            let recs = log.results(study, p.velocity_km_s, p.angle_deg);
            if recs.iter().any(|r| r.counted_as == "error") {
                points[i].done = Some(Status::Error);
                continue;
            }
            let known = |d: Real| {
                recs.iter()
                    .find(|r| (r.diameter_mm - d).abs() < 5e-4)
                    .map(|r| r.counted_as == "fail")
            };
            let (path, next) = blc_search::replay(&known, guess, step, &limits);
            match next {
                Next::Done(s) => points[i].done = Some(s),
                Next::Run(d) => {
                    if !p.flying.iter().any(|x| (x - d).abs() < 5e-4) {
                        wanted.push((i, d, false));
                    }
                    // Ahead: the next diameter after either verdict at d; while the search
                    // is still widening, the same verdict again first (the start was far).
                    let widening = path.iter().all(|r| r.1) || path.iter().all(|r| !r.1);
                    let same = path.first().is_some_and(|r| r.1);
                    let order = if widening && !path.is_empty() {
                        [same, !same]
                    } else {
                        [true, false]
                    };
                    for f in order {
                        let mut q = path.clone();
                        q.push((d, f));
                        if let Next::Run(x) = blc_search::next(&q, guess, step, &limits) {
                            if known(x).is_none() && !p.flying.iter().any(|y| (y - x).abs() < 5e-4)
                            {
                                wanted.push((i, x, true));
                            }
                        }
                    }
                }
            }
        }
        // Runs the searches need first, then runs ahead.
        wanted.sort_by_key(|w| w.2);
        for (i, d, _) in wanted {
            if stopping || in_flight >= workers.capacity() {
                break;
            }
            if points[i].flying.iter().any(|x| (x - d).abs() < 5e-4) {
                continue;
            }
            workers.start(BlcRun {
                study: study.clone(),
                velocity_km_s: points[i].velocity_km_s,
                angle_deg: points[i].angle_deg,
                diameter_mm: d,
                sweep: sub.to_string(),
            })?;
            points[i].flying.push(d);
            in_flight += 1;
        }
        if in_flight == 0 {
            if !stopping && points.iter().any(|p| p.done.is_none()) {
                // Points that closed in this pass release the others: go round again.
                if points
                    .iter()
                    .any(|p| p.done.is_none() && p.seed.is_none_or(|s| points[s].done.is_some()))
                {
                    continue;
                }
                return Err(message("the sweep's schedule is stuck (a bug)"));
            }
            break;
        }
        let f = workers.wait()?;
        in_flight -= 1;
        let (v, a, d) = match &f {
            Finished::Done(r) => (r.velocity_km_s, r.angle_deg, r.diameter_mm),
            Finished::Interrupted(r) | Finished::Lost(r, _) => {
                (r.velocity_km_s, r.angle_deg, r.diameter_mm)
            }
        };
        let i = points
            .iter()
            .position(|p| (p.velocity_km_s, p.angle_deg) == (v, a))
            .ok_or_else(|| message("a worker returned a run of another sweep"))?;
        points[i].flying.retain(|x| (x - d).abs() >= 5e-4);
        match f {
            Finished::Done(r) => {
                log.append(&r)?;
                session_runs += 1;
                if let Some(cb) = progress.as_mut() {
                    cb(&r, log.len());
                }
            }
            Finished::Interrupted(_) => interrupted = true,
            Finished::Lost(r, why) => {
                points[i].retries += 1;
                if points[i].retries > 1 {
                    return Err(message(format!(
                        "the run at {} km/s, {} deg, {} mm failed twice: {why}",
                        r.velocity_km_s, r.angle_deg, r.diameter_mm
                    )));
                }
            }
        }
    }
    if interrupted || stop.is_some_and(|s| s.load(Ordering::Relaxed)) {
        return Ok(None);
    }
    let mut paths = Vec::new();
    for i in 0..points.len() {
        let (guess, step) = start(study, &log, &points, i).unwrap_or((1.0, 0.3));
        let p = &points[i];
        let recs = log.results(study, p.velocity_km_s, p.angle_deg);
        let known = |d: Real| {
            recs.iter()
                .find(|r| (r.diameter_mm - d).abs() < 5e-4 && r.counted_as != "error")
                .map(|r| r.counted_as == "fail")
        };
        let (path, _) = blc_search::replay(&known, guess, step, &limits);
        let errors: Vec<String> = recs
            .iter()
            .filter(|r| r.counted_as == "error")
            .filter_map(|r| r.error.clone())
            .collect();
        paths.push(PointResult {
            velocity_km_s: p.velocity_km_s,
            angle_deg: p.angle_deg,
            status: p.done.unwrap_or(Status::Error),
            path,
            verdicts: recs
                .iter()
                .map(|r| (r.diameter_mm, r.verdict.clone()))
                .collect(),
            errors,
        });
    }
    let report = build_report(study, &paths, out)?;
    let on_paths: usize = paths.iter().map(|p| p.path.len()).sum();
    let valid: usize = points
        .iter()
        .map(|p| log.results(study, p.velocity_km_s, p.angle_deg).len())
        .sum();
    let stats = SweepStats {
        workers: workers.capacity(),
        runs_on_paths: on_paths,
        runs_ahead_unused: valid.saturating_sub(on_paths),
        runs_this_session: session_runs,
        wall_time_s: started.elapsed().as_secs_f64(),
        run_wall_time_s: log.records().iter().map(|r| r.wall_time_s).sum(),
    };
    crate::write_json(&out.join("sweep.json"), &stats)?;
    Ok(Some((report, stats)))
}

/// One point's search as the report takes it.
pub struct PointResult {
    pub velocity_km_s: Real,
    pub angle_deg: Real,
    pub status: Status,
    /// (diameter mm, failed) in the search's order.
    pub path: Vec<(Real, bool)>,
    /// Every verdict recorded for the point, runs ahead included, in the order they finished.
    pub verdicts: Vec<(Real, String)>,
    pub errors: Vec<String>,
}

/// The start (guess mm, first step) of point `i`: calibrated by its seed once the seed is
/// bracketed, else from [`first_guess`]; `None` while its seed is still searching.
fn start(study: &BlcStudy, log: &RunLog, points: &[Point], i: usize) -> Option<(Real, Real)> {
    let p = &points[i];
    let Some(si) = p.seed else {
        return Some((first_guess(study, p), 0.3));
    };
    let s = &points[si];
    s.done?;
    let recs = log.results(study, s.velocity_km_s, s.angle_deg);
    let (sg, ss) = start(study, log, points, si)?;
    let known = |d: Real| {
        recs.iter()
            .find(|r| (r.diameter_mm - d).abs() < 5e-4 && r.counted_as != "error")
            .map(|r| r.counted_as == "fail")
    };
    let (path, _) = blc_search::replay(&known, sg, ss, &study.limits());
    let b = crate::blc_search::bracket(&path);
    // The neighbour's own diameter, not scaled by NNO's ratio: on the 2-D paper lattice the
    // SPH curve is flat (4.3-4.8 mm over 3-8 km/s) where NNO's Whipple rises 60 %.
    match (b.pass_mm, b.fail_mm, s.done) {
        (Some(lo), Some(hi), Some(Status::Bracketed)) => Some((0.5 * (lo + hi), 0.1)),
        _ => Some((first_guess(study, p), 0.3)),
    }
}

/// The start of a point without a calibrated neighbour: the study's guess, else NNO's
/// diameter, else the geometric middle of the range.
fn first_guess(study: &BlcStudy, p: &Point) -> Real {
    study
        .initial_guess_mm
        .or_else(|| study.nno_guess_mm(p.velocity_km_s, p.angle_deg))
        .unwrap_or((study.min_diameter_mm * study.max_diameter_mm).sqrt())
}

/// The sweep in `out` (the workers' root), then (`compare_sph`, a lattice only) the two
/// comparison Whipples swept the same way into `DIR/whipple-same-total-thickness/` and
/// `DIR/whipple-same-areal-density/`, their
/// critical diameters added to the lattice's comparison.
pub fn run(
    study: &BlcStudy,
    out: &Path,
    compare_sph: bool,
    workers: &mut dyn Workers,
    stop: Option<&AtomicBool>,
    mut progress: Option<Progress<'_>>,
) -> Result<Option<(BlcReport, SweepStats)>> {
    let Some((mut report, stats)) = sweep(study, out, "", workers, stop, progress.as_deref_mut())?
    else {
        return Ok(None);
    };
    if compare_sph {
        let mut others = Vec::new();
        for (name, s) in crate::blc_curve::comparison_studies(study)? {
            let sub = format!("whipple-{name}");
            match sweep(&s, out, &sub, workers, stop, progress.as_deref_mut())? {
                Some((r, _)) => others.push((name, r)),
                None => return Ok(None),
            }
        }
        crate::blc_curve::add_sph_comparison(&mut report, &others, out)?;
    }
    Ok(Some((report, stats)))
}

/// [`run`] on `jobs` threads of this machine.
pub fn run_local(
    study: &BlcStudy,
    out: &Path,
    compare_sph: bool,
    jobs: usize,
    stop: Option<Arc<AtomicBool>>,
    progress: Option<Progress<'_>>,
) -> Result<Option<(BlcReport, SweepStats)>> {
    let mut w = LocalWorkers::new(jobs, out, stop.clone());
    run(study, out, compare_sph, &mut w, stop.as_deref(), progress)
}
