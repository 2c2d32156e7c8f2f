//! `design-check`: one command from a candidate lattice to a verdict, stage by stage
//! (docs/design-check.md). Today's stages: the analytic design (trajectory angles along the
//! design paths, the envelope), the ray-trace sweep over angle and offset (the rear-wall
//! normal-energy map, the worst case), the SPH lattice check (2-D at the angles that matter and
//! the trace's worst angle; r-z at 0 deg for the embedded paper lattice) and the
//! ballistic-limit comparison with the equivalent Whipple shield.
//! Each finished stage is kept in `DIR/stages/` with the hash of its inputs, so a re-run after
//! an interruption starts where it stopped.

use std::path::{Path, PathBuf};
use std::time::Instant;

use ricochet_lattice::LatticeFile;
use ricochet_materials::MaterialLibrary;
use ricochet_units::Real;
use serde::{Deserialize, Serialize};

use ricochet_plot::{palette, Dash, LineChart, Series};

use crate::ballistic::{run_whipple, WhippleReport, WhippleStudy};
use crate::design::{DesignStudy, OptimisedReport};
use crate::error::{message, Result};
use crate::figures::write_line_chart;
use crate::scene::{Dimension, LatticeCells};
use crate::sph_check::LatticeShot;
use crate::sph_runs::{kinetic_fractions, kinetic_history, run_kept};
use crate::trace::{run_sweep, Physics, SweepStudy, TraceLimits};

/// The design check's inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignCheckStudy {
    pub lattice_name: String,
    pub lattice: LatticeFile,
    /// The design request of the lattice's plate chain (the paper's for `zheng2025`); without
    /// one the analytic stage is not run.
    pub request: Option<ricochet_design::DesignRequest>,
    pub criteria: Criteria,
    pub physics: Physics,
    /// Which SPH checks run (docs/design-check.md).
    #[serde(default)]
    pub sph: SphPlan,
    /// The lattice's own ballistic-limit curve by SPH in the ballistic stage (`--blc`);
    /// `None`: NNO of the equivalent Whipple only.
    #[serde(default)]
    pub blc: Option<BlcPlan>,
}

/// The SPH ballistic-limit sweep of the ballistic stage (docs/ballistic-limit-sph.md): 2-D at
/// 0 deg at the SPH checks' spacing, kept in `DIR/ballistic/blc/` (an interrupted sweep
/// continues there).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlcPlan {
    pub velocities_km_s: Vec<Real>,
    pub tolerance_mm: Real,
    /// Runs at once, each on cores / jobs threads.
    pub jobs: usize,
    pub threads_per_run: usize,
}

/// The SPH stage's runs: 2-D plane strain at each angle (and the trace's worst angle), at zero
/// offset (the 2-D check at an offset is not trusted: docs/lattice-check.md), and the r-z run at
/// 0 deg on the revolved paper lattice.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SphPlan {
    pub angles_deg: Vec<Real>,
    /// Add the angle of the trace's worst case.
    pub worst_angle: bool,
    /// The r-z run at 0 deg (the embedded paper lattice only: it has a revolved form).
    pub axisymmetric: bool,
    /// `None`: the lattice check's default (three particles through the thinnest plate).
    pub particle_spacing_mm: Option<Real>,
    /// `None`: the lattice check's 30 us.
    pub end_time_us: Option<Real>,
    /// 3-D runs (one cell) at `angles_deg` at this spacing (mm), `--full`; `None`: none.
    /// The spacing is coarse (1.3 particles through the bumper at 0.75 mm): the thin-plate rule
    /// is waived for them and their verdicts are reported, not judged (docs/design-check.md).
    pub three_d_spacing_mm: Option<Real>,
    /// 2-D runs at 0 deg at these impact offsets (mm; the paper's Figure 28 has 12.5 and 22),
    /// `--full`. Reported, not judged: the 2-D check at an offset is not trusted
    /// (docs/lattice-check.md).
    pub offsets_mm: Vec<Real>,
    /// The 2-D 0-deg check again at these multiples of its spacing, for the run time against
    /// error of this lattice's check (errors against the finest run) and its verdict at a
    /// second spacing. Reported, not judged.
    pub spacing_factors: Vec<Real>,
    /// The 2-D checks of the optimised candidate (the `candidate` stage): normal incidence and
    /// the paper's critical 30 deg by default, the plan's angles with `--full`.
    pub candidate_angles_deg: Vec<Real>,
}

impl Default for SphPlan {
    fn default() -> Self {
        Self {
            angles_deg: vec![0.0, 30.0, 60.0],
            worst_angle: true,
            axisymmetric: true,
            particle_spacing_mm: None,
            end_time_us: None,
            three_d_spacing_mm: None,
            offsets_mm: Vec::new(),
            spacing_factors: vec![1.4],
            candidate_angles_deg: vec![0.0, 30.0],
        }
    }
}

impl SphPlan {
    /// `--full`: the quick plan plus 3-D runs at its angles (0.75 mm) and the paper's offsets.
    pub fn full() -> Self {
        Self {
            three_d_spacing_mm: Some(0.75),
            offsets_mm: vec![12.5, 22.0],
            spacing_factors: vec![1.4, 0.8],
            candidate_angles_deg: vec![0.0, 30.0, 60.0],
            ..Self::default()
        }
    }
}

impl BlcPlan {
    /// The quick curve: 3-8 km/s by 1, 0.1 mm brackets, every core.
    pub fn quick(cores: usize) -> Self {
        Self {
            velocities_km_s: (3..=8).map(Real::from).collect(),
            tolerance_mm: 0.1,
            jobs: cores.max(1),
            threads_per_run: 1,
        }
    }
}

/// What the design is judged by (docs/design-check.md). The threshold is Ricochet's default,
/// not the paper's: the paper gives no number, and a shield engineer sets their own.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Criteria {
    /// The most of the incident kinetic energy that may reach the rear wall along its normal,
    /// in the worst case over incidence (and offset).
    pub max_normal_energy_fraction: Real,
}

impl Default for Criteria {
    /// Half the incident kinetic energy.
    fn default() -> Self {
        Self {
            max_normal_energy_fraction: 0.5,
        }
    }
}

/// How a stage or criterion ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Pass,
    Fail,
    /// Reported without a criterion.
    Info,
    NotRun,
}

/// One row of the verdict table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Verdict {
    pub stage: String,
    pub criterion: String,
    pub value: Option<Real>,
    pub limit: Option<Real>,
    pub unit: String,
    pub status: Status,
    pub note: String,
}

/// A finished stage as kept in `DIR/stages/NAME.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    pub stage: String,
    /// FNV-1a of the study JSON: a stage is reused only for the same inputs.
    pub inputs_hash: String,
    /// The results version of the build that computed it (`ricochet_scene::RESULTS_VERSION`;
    /// 0 before the versioning): a stage is reused only from the same version.
    #[serde(default)]
    pub results_version: u32,
    pub wall_time_s: Real,
    pub verdicts: Vec<Verdict>,
    pub figures: Vec<String>,
    /// Captions of figures whose text depends on the results (the rest have fixed captions).
    #[serde(default)]
    pub captions: std::collections::BTreeMap<String, String>,
    /// The stage's own report (analytic design, sweep, Whipple) as JSON.
    pub report: serde_json::Value,
}

/// `DIR/report.json` (schema in docs/design-check.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignCheckReport {
    pub format: &'static str,
    pub lattice: String,
    pub verdict: Status,
    pub verdicts: Vec<Verdict>,
    pub stages: Vec<StageRecord>,
    pub inputs: DesignCheckStudy,
    pub wall_time_s: Real,
}

/// The report's format tag.
pub const REPORT_FORMAT: &str = "ricochet-design-check/1";

/// What `run` tells its caller while it works (the command prints it).
#[derive(Debug, Clone, PartialEq)]
pub enum Event<'a> {
    /// A stage starts (`stage` of `of`).
    Start {
        stage: usize,
        of: usize,
        name: &'a str,
    },
    /// A stage's estimate of its own wall time, before its work starts (s).
    Estimate { name: &'a str, eta_s: Real },
    /// A piece of a stage finished (an SPH run, a sweep run): `done` of `total` (when known),
    /// the stage's seconds so far and its estimate of the seconds left.
    Step {
        name: &'a str,
        what: String,
        done: usize,
        total: Option<usize>,
        elapsed_s: Real,
        eta_s: Option<Real>,
    },
    /// A stage kept for the same inputs was computed by another results version: it is run
    /// again.
    Stale {
        stage: usize,
        of: usize,
        name: &'a str,
        version: u32,
    },
    /// A stage ended, or was kept from an earlier run of the same inputs.
    Done {
        stage: usize,
        of: usize,
        name: &'a str,
        wall_time_s: Real,
        reused: bool,
    },
}

fn analytic(study: &DesignCheckStudy, dir: &Path) -> Result<StageRecord> {
    let Some(request) = &study.request else {
        return Ok(StageRecord {
            stage: "analytic".into(),
            inputs_hash: String::new(),
            results_version: 0,
            wall_time_s: 0.0,
            verdicts: vec![Verdict {
                stage: "analytic".into(),
                criterion: "worst rear-wall normal energy over the design envelope".into(),
                value: None,
                limit: None,
                unit: "fraction of incident kinetic energy".into(),
                status: Status::NotRun,
                note: "no design request for this lattice (give --request)".into(),
            }],
            figures: Vec::new(),
            captions: Default::default(),
            report: serde_json::Value::Null,
        });
    };
    let out = dir.join("analytic");
    let o = crate::design::run(&DesignStudy {
        request: request.clone(),
        out_dir: out.clone(),
        no_optimise: false,
        no_plots: false,
    })?;
    let worst = o.report.envelope_worst.normal_energy_fraction;
    let limit = study.criteria.max_normal_energy_fraction;
    let mut verdicts = vec![Verdict {
        stage: "analytic".into(),
        criterion: format!(
            "worst rear-wall normal energy over incidence {:.0}-{:.0} deg (straight flight, the design chain)",
            o.envelope_span_deg.0, o.envelope_span_deg.1
        ),
        value: Some(worst),
        limit: Some(limit),
        unit: "fraction of incident kinetic energy".into(),
        status: if worst <= limit { Status::Pass } else { Status::Fail },
        note: format!("at {:.1} deg", o.report.envelope_worst.incidence_deg),
    }];
    if let Some(OptimisedReport {
        worst_normal_energy_fraction_after,
        ..
    }) = &o.report.optimised
    {
        verdicts.push(Verdict {
            stage: "analytic".into(),
            criterion: "the optimised chain's worst case (candidate beside the original)".into(),
            value: Some(*worst_normal_energy_fraction_after),
            limit: None,
            unit: "fraction of incident kinetic energy".into(),
            status: Status::Info,
            note: "the chain optimiser's straight-flight objective (the rear wall only); the \
                   `candidate` stage optimises the lattice by the ray trace and judges it by \
                   trace and SPH"
                .into(),
        });
    }
    Ok(StageRecord {
        stage: "analytic".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts,
        figures: vec![
            "analytic/trajectory-angles.svg".into(),
            "analytic/envelope.svg".into(),
        ],
        captions: Default::default(),
        report: serde_json::to_value(&o.report)?,
    })
}

/// The trace stage's sweep: incidence 0-75 deg by 1, offsets across the centre cell.
fn sweep_study(study: &DesignCheckStudy) -> SweepStudy {
    let half = study.lattice.cell_width_mm / 2.0;
    let step = (half / 60.0).max(0.25);
    let n = (half / step).floor() as i64;
    SweepStudy {
        lattice_name: study.lattice_name.clone(),
        lattice: study.lattice.clone(),
        angles_deg: (0..=75).map(|a| a as Real).collect(),
        offsets_mm: (-n..=n).map(|k| k as Real * step).collect(),
        offsets_y_mm: vec![0.0],
        azimuth_deg: 0.0,
        physics: study.physics.clone(),
        limits: TraceLimits::default(),
    }
}

fn trace_stage(study: &DesignCheckStudy, dir: &Path) -> Result<StageRecord> {
    let sweep = sweep_study(study);
    let (png, svg) = (dir.join("trace/sweep.png"), dir.join("trace/sweep.svg"));
    let o = run_sweep(&sweep, Some(&png), Some(&svg))?;
    let w = &o.report.worst;
    let limit = study.criteria.max_normal_energy_fraction;
    Ok(StageRecord {
        stage: "trace".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts: vec![Verdict {
            stage: "trace".into(),
            criterion: format!(
                "worst rear-wall normal energy over incidence 0-75 deg and offsets within the centre cell ({} traces, ricochets included)",
                o.report.traces
            ),
            value: Some(w.normal_energy_fraction),
            limit: Some(limit),
            unit: "fraction of incident kinetic energy".into(),
            status: if w.normal_energy_fraction <= limit {
                Status::Pass
            } else {
                Status::Fail
            },
            note: format!(
                "at {:.1} deg, offset {:.2} mm{}",
                w.incidence_deg,
                w.offset_mm,
                if o.report.warnings.is_empty() {
                    String::new()
                } else {
                    format!("; warnings: {}", o.report.warning_codes.join(", "))
                }
            ),
        }],
        figures: {
            offset_chart(study, &o.report, dir)?;
            vec!["trace/sweep.svg".into(), "trace/offsets.svg".into()]
        },
        captions: Default::default(),
        report: {
            // The (angle, offset) map stays; the per-cell list (its rows again, with the
            // deflections and segment counts) would make report.json megabytes.
            let mut v = serde_json::to_value(&o.report)?;
            if let Some(m) = v.as_object_mut() {
                m.remove("cells");
            }
            v
        },
    })
}

/// The trace's rear-wall normal energy against the impact offset at the SPH stage's angles
/// (the ray-trace side of the paper's Figure 28, which has SPH at 0, 12.5 and 22 mm).
fn offset_chart(study: &DesignCheckStudy, r: &crate::trace::SweepReport, dir: &Path) -> Result<()> {
    let mut angles = study.sph.angles_deg.clone();
    if angles.is_empty() {
        angles = vec![0.0, 30.0, 60.0];
    }
    let series: Vec<Series> = angles
        .iter()
        .enumerate()
        .filter_map(|(k, &a)| {
            let row = r.angles_deg.iter().position(|&x| (x - a).abs() < 1e-9)?;
            Some(Series {
                label: format!("{a} deg"),
                points: r
                    .offsets_mm
                    .iter()
                    .zip(&r.normal_energy_fraction[row])
                    .map(|(&x, &e)| (x, e))
                    .collect(),
                color: palette(k),
                dash: Dash::Solid,
            })
        })
        .collect();
    let (x0, x1) = (
        r.offsets_mm.first().copied().unwrap_or(-1.0),
        r.offsets_mm.last().copied().unwrap_or(1.0),
    );
    let y1 = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .fold(study.criteria.max_normal_energy_fraction, Real::max);
    let mut series = series;
    series.push(Series {
        label: "criterion".into(),
        points: vec![
            (x0, study.criteria.max_normal_energy_fraction),
            (x1, study.criteria.max_normal_energy_fraction),
        ],
        color: (0, 0, 0),
        dash: Dash::Dashed,
    });
    let chart = LineChart {
        title: "Ray trace: rear-wall normal energy against impact offset".into(),
        x_label: "impact offset from the cell axis (mm)".into(),
        y_label: "normal energy (fraction of incident)".into(),
        x_range: (x0.min(x1 - 1.0), x1),
        y_range: (0.0, 1.05 * y1),
        series,
        markers: Vec::new(),
        shade_above: None,
    };
    write_line_chart(&chart, &dir.join("trace/offsets.png"))?;
    write_line_chart(&chart, &dir.join("trace/offsets.svg"))
}

/// One SPH run of the plan.
#[derive(Debug, Clone, PartialEq)]
struct SphCase {
    dim: Dimension,
    angle: Real,
    offset: Real,
    spacing: Option<Real>,
    kind: CaseKind,
}

/// Why a run is in the plan: a check judged by the rear-wall criterion, or reported only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CaseKind {
    Check,
    /// 2-D at an offset (not trusted there).
    Offset,
    /// 3-D at the coarse spacing.
    Coarse3d,
    /// The 0-deg check at another spacing.
    Spacing,
}

impl SphCase {
    fn name(&self) -> String {
        match (self.kind, self.spacing) {
            (CaseKind::Spacing, Some(dx)) => {
                format!("{}-{}deg-dx{dx}mm", self.dim.name(), self.angle)
            }
            _ if self.offset != 0.0 => {
                format!("{}-{}deg-{}mm", self.dim.name(), self.angle, self.offset)
            }
            _ => format!("{}-{}deg", self.dim.name(), self.angle),
        }
    }
    fn label(&self) -> String {
        let d = match self.dim {
            Dimension::Plane => "2-D",
            Dimension::Axi => "r-z",
            Dimension::Three => "3-D",
        };
        match (self.kind, self.spacing) {
            (CaseKind::Spacing, Some(dx)) => format!("{d} {} deg at {dx} mm", self.angle),
            _ if self.offset != 0.0 => {
                format!("{d} {} deg, offset {} mm", self.angle, self.offset)
            }
            _ => format!("{d} {} deg", self.angle),
        }
    }
}

/// The plan's runs: 2-D at each angle and the trace's worst, r-z at 0 deg (the paper lattice),
/// 2-D at the offsets, 3-D at each angle.
fn sph_cases(study: &DesignCheckStudy, done: &[StageRecord]) -> Vec<SphCase> {
    let plan = &study.sph;
    let case = |dim, angle, offset, spacing, kind| SphCase {
        dim,
        angle,
        offset,
        spacing,
        kind,
    };
    use CaseKind::{Check, Coarse3d, Offset, Spacing};
    let sp = plan.particle_spacing_mm;
    let mut runs: Vec<SphCase> = plan
        .angles_deg
        .iter()
        .map(|&a| case(Dimension::Plane, a, 0.0, sp, Check))
        .collect();
    if plan.worst_angle {
        let worst = done
            .iter()
            .find(|r| r.stage == "trace")
            .and_then(|r| r.report.get("worst"))
            .and_then(|w| w.get("incidence_deg"))
            .and_then(|a| a.as_f64());
        if let Some(a) = worst {
            let a = a.round();
            if !runs.iter().any(|r| r.angle == a) {
                runs.push(case(Dimension::Plane, a, 0.0, sp, Check));
            }
        }
    }
    if plan.axisymmetric && study.lattice_name == crate::inputs::BUILTIN_LATTICE {
        runs.push(case(Dimension::Axi, 0.0, 0.0, sp, Check));
    }
    for &o in &plan.offsets_mm {
        runs.push(case(Dimension::Plane, 0.0, o, sp, Offset));
    }
    // The spacing study needs the 0-deg check it is measured against.
    if runs
        .iter()
        .any(|r| r.kind == Check && r.dim == Dimension::Plane && r.angle == 0.0)
    {
        let thinnest = crate::sph_check::thinnest_mm(&study.lattice);
        let dx = sp.or_else(|| {
            thinnest
                .is_finite()
                .then(|| crate::sph_check::default_spacing_mm(thinnest))
        });
        if let Some(dx) = dx {
            for &f in &plan.spacing_factors {
                // Rounded to 0.001 mm, as the default spacing is.
                let s = (dx * f * 1e3).round() / 1e3;
                runs.push(case(Dimension::Plane, 0.0, 0.0, Some(s), Spacing));
            }
        }
    }
    if let Some(s3) = plan.three_d_spacing_mm {
        for &a in &plan.angles_deg {
            runs.push(case(Dimension::Three, a, 0.0, Some(s3), Coarse3d));
        }
    }
    runs
}

/// Work units of a run, for its time estimate: particles x end time x (impact speed plus a
/// sound speed) / the finest spacing, the number of particle-steps up to a factor the
/// stage measures as it goes.
fn work_units(built: &crate::scene::build::BuiltScene, end_time_s: Real, speed_m_s: Real) -> Real {
    let n: usize = built.parts.iter().map(|p| p.particles).sum();
    let dx = built
        .parts
        .iter()
        .map(|p| p.spacing_m)
        .fold(Real::INFINITY, Real::min);
    n as Real * end_time_s * (speed_m_s + 5.4e3) / dx
}

/// Seconds per work unit before a run of that dimension has been timed; the units count the
/// modelled particles (a mirrored run's half). Measured on this 2-core machine on 2026-12-18 with
/// the build of 18a59e5: the design check's own runs, one thread each and two side by side,
/// 2.0-2.5e-6 in 2-D (0, 30, 60 deg and the spacing study) and 1.9e-6 in r-z; the one-cell 3-D
/// checks at 0.75 mm on two threads, 2.6-3.5e-6. A second thread is taken as 1.3x (the sweep's
/// runs: 3.2 s against 2.5 s). The rates of 2026-12-17 (4.7e-6 in 2-D and 7.3e-6 in r-z on two
/// threads) predated sleeping, the mirrors and the skin, and put the quick check's SPH stage
/// at 86 s when it took 29 s.
fn default_rate(dim: Dimension, threads: usize) -> Real {
    let one = match dim {
        Dimension::Plane => 2.3e-6,
        Dimension::Axi => 2.0e-6,
        Dimension::Three => 3.0e-6 * 1.3,
    };
    if threads >= 2 {
        one / 1.3
    } else {
        one
    }
}

/// The SPH checks of the plan, each kept in `DIR/sph/<case>/` (a finished run is reused), with
/// their figures: snapshots by body and by speed, the clouds' representative speeds and (2-D)
/// the measured debris paths over the traced ones.
fn sph_stage(
    study: &DesignCheckStudy,
    dir: &Path,
    done: &[StageRecord],
    progress: &mut dyn FnMut(Event),
) -> Result<StageRecord> {
    let plan = &study.sph;
    let sph_dir = dir.join("sph");
    let lattice = if study.lattice_name == crate::inputs::BUILTIN_LATTICE {
        study.lattice_name.clone()
    } else {
        // The run reads its lattice by path: the study's own copy, written beside the runs.
        let path = sph_dir.join("lattice.json");
        crate::write_json(&path, &study.lattice)?;
        path.to_string_lossy().into_owned()
    };
    let runs = sph_cases(study, done);
    if runs.is_empty() {
        return Ok(StageRecord {
            stage: "sph".into(),
            inputs_hash: String::new(),
            results_version: 0,
            wall_time_s: 0.0,
            verdicts: vec![Verdict {
                stage: "sph".into(),
                criterion: "SPH rear wall: no perforation, no detached spall".into(),
                value: None,
                limit: None,
                unit: String::new(),
                status: Status::NotRun,
                note: "no SPH checks in the plan (--no-sph)".into(),
            }],
            figures: Vec::new(),
            captions: Default::default(),
            report: serde_json::Value::Null,
        });
    }
    let lib = MaterialLibrary::embedded()?;
    let mut scenes = Vec::new();
    for c in &runs {
        let shot = LatticeShot {
            lattice: lattice.clone(),
            angle_deg: c.angle,
            velocity_km_s: study.physics.velocity_km_s,
            diameter_mm: study.physics.diameter_mm,
            offset_mm: c.offset,
            projectile_material: study.physics.projectile_material.clone(),
            dimension: c.dim,
            particle_spacing_mm: c.spacing,
            end_time_us: plan.end_time_us,
            cells: LatticeCells::One,
            // The 3-D runs' coarse spacing and the spacing study's coarser runs are below
            // the thin-plate rule by design (the bench does the same).
            allow_thin: matches!(c.kind, CaseKind::Coarse3d | CaseKind::Spacing),
        };
        let scene = shot.scene()?;
        let resolved = scene.resolved();
        let units = work_units(
            &resolved.build(&lib)?,
            resolved.end_time_us * 1e-6,
            study.physics.velocity_km_s * 1e3,
        );
        scenes.push((scene, units));
    }
    // Runs at once, each on cores / jobs threads: 2-D runs gain more from a second run beside
    // them than from a second thread (the sweep measured 1.55x, docs/ballistic-limit-sph.md).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = cores.min(runs.len()).max(1);
    let threads = (cores / jobs).max(1);
    // Measured seconds per unit by dimension, once a run of it has been timed.
    let mut rates: Vec<(Dimension, Real)> = Vec::new();
    // The runs left, shared by the runs at once, but never less than the longest of them.
    let eta = |rates: &[(Dimension, Real)], left: &[bool]| -> Real {
        let (sum, longest) = runs
            .iter()
            .zip(&scenes)
            .zip(left)
            .filter(|(_, &l)| l)
            .map(|((c, (_, u)), _)| {
                u * rates
                    .iter()
                    .find(|r| r.0 == c.dim)
                    .map_or(default_rate(c.dim, threads), |r| r.1)
            })
            .fold((0.0, 0.0), |(s, m): (Real, Real), t| (s + t, m.max(t)));
        (sum / jobs as Real).max(longest)
    };
    let mut left = vec![true; runs.len()];
    progress(Event::Estimate {
        name: "sph",
        eta_s: eta(&rates, &left),
    });
    let t0 = Instant::now();
    let dirs: Vec<PathBuf> = runs.iter().map(|c| sph_dir.join(c.name())).collect();
    let mut results: Vec<Option<(serde_json::Value, bool)>> = vec![None; runs.len()];
    {
        let next = std::sync::atomic::AtomicUsize::new(0);
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::scope(|scope| -> Result<()> {
            for _ in 0..jobs {
                let (tx, next, dirs, scenes) = (tx.clone(), &next, &dirs, &scenes);
                scope.spawn(move || {
                    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build();
                    loop {
                        let k = next.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
                        if k >= dirs.len() {
                            break;
                        }
                        let t = Instant::now();
                        let r = match &pool {
                            Ok(p) => p.install(|| run_kept(&dirs[k], &scenes[k].0, None)),
                            Err(e) => Err(message(format!("a thread pool for the run: {e}"))),
                        };
                        let failed = r.is_err();
                        if tx.send((k, r, t.elapsed().as_secs_f64())).is_err() || failed {
                            break;
                        }
                    }
                });
            }
            drop(tx);
            for (done, (k, r, wall)) in rx.iter().enumerate() {
                let (report, reuse) = r?;
                let reused = reuse.kept();
                let c = &runs[k];
                if !reused {
                    let rate = wall / scenes[k].1;
                    match rates.iter_mut().find(|r| r.0 == c.dim) {
                        Some(r) => r.1 = rate,
                        None => rates.push((c.dim, rate)),
                    }
                }
                left[k] = false;
                progress(Event::Step {
                    name: "sph",
                    what: format!(
                        "{}: {}{}",
                        c.label(),
                        report
                            .get("verdict")
                            .and_then(|v| v.as_str())
                            .unwrap_or("none"),
                        reuse.note()
                    ),
                    done: done + 1,
                    total: Some(runs.len()),
                    elapsed_s: t0.elapsed().as_secs_f64(),
                    eta_s: Some(eta(&rates, &left)),
                });
                results[k] = Some((report, reused));
            }
            Ok(())
        })?;
    }
    let mut verdicts = Vec::new();
    let mut reports = Vec::new();
    let mut series = Vec::new();
    let mut figures = Vec::new();
    let mut captions = std::collections::BTreeMap::new();
    // The 0-deg check at each spacing (None: the check's own): for the spacing study.
    let mut spacing_runs: Vec<(Option<Real>, PathBuf, serde_json::Value)> = Vec::new();
    for (k, c) in runs.iter().enumerate() {
        let case = c.name();
        let out = dirs[k].clone();
        let (report, _) = results[k]
            .take()
            .ok_or_else(|| message(format!("SPH run {case} did not finish")))?;
        let text = |k: &str| report.get(k).and_then(|v| v.as_str()).unwrap_or("none");
        let wall = report.get("rear_wall");
        let num = |k: &str| wall.and_then(|w| w.get(k)).and_then(|v| v.as_f64());
        let verdict = text("verdict");
        let ke = kinetic_fractions(&out);
        let ke_last = ke.iter().rev().flatten().next().copied();
        let status = match (text("stop_reason"), verdict) {
            _ if c.kind != CaseKind::Check => Status::Info,
            ("completed", "pass" | "critical") => Status::Pass,
            ("completed", "fail") => Status::Fail,
            _ => Status::NotRun,
        };
        let why_not_judged = match c.kind {
            CaseKind::Check => String::new(),
            CaseKind::Coarse3d => format!(
                "; reported, not judged: at {} mm the 3-D plates are 1-2 particles thick (docs/design-check.md)",
                c.spacing.unwrap_or(Real::NAN)
            ),
            CaseKind::Offset => {
                "; reported, not judged: the 2-D check at an offset is not trusted (docs/lattice-check.md)"
                    .into()
            }
            CaseKind::Spacing => {
                "; reported, not judged: the 0-deg check at another spacing, for the run time against error".into()
            }
        };
        verdicts.push(Verdict {
            stage: "sph".into(),
            criterion: format!(
                "SPH {} rear wall, {} km/s, {} mm: no perforation, no detached spall (mass \
                 through the rear face)",
                c.label(),
                study.physics.velocity_km_s,
                study.physics.diameter_mm
            ),
            value: num("mass_through_g"),
            limit: None,
            unit: if c.dim == Dimension::Plane {
                "g/m"
            } else {
                "g"
            }
            .into(),
            status,
            note: format!(
                "{verdict} (bulge {:.2} mm, damage {:.2}, spall {:.4}); kinetic energy left {}; \
                 near the ballistic limit the verdict can change with the spacing \
                 (docs/perf/lattice-check-bench.md){}{why_not_judged}",
                num("max_bulge_mm").unwrap_or(Real::NAN),
                num("max_damage").unwrap_or(Real::NAN),
                num("spall_mass_g").unwrap_or(Real::NAN),
                ke_last.map_or("-".into(), |f| format!("{:.0} %", 100.0 * f)),
                report
                    .get("error")
                    .and_then(|e| e.as_str())
                    .map_or(String::new(), |e| format!("; stopped: {e}"))
            ),
        });
        series.push(Series {
            label: c.label(),
            points: kinetic_history(&out)
                .into_iter()
                .map(|(t, f)| (t, 100.0 * f))
                .collect(),
            color: palette(k),
            dash: match c.dim {
                Dimension::Plane => Dash::Solid,
                _ => Dash::Dashed,
            },
        });
        if c.kind == CaseKind::Spacing {
            spacing_runs.push((c.spacing, out.clone(), report.clone()));
        } else {
            run_figures(study, c, &out, &report, &mut figures, &mut captions)?;
        }
        if c.kind == CaseKind::Check && c.dim == Dimension::Plane && c.angle == 0.0 {
            spacing_runs.push((None, out.clone(), report.clone()));
        }
        reports.push(serde_json::json!({ "case": case, "summary": report }));
    }
    if spacing_runs.len() > 1 {
        let (f, cap, rows) = spacing_chart(&spacing_runs, dir)?;
        captions.insert(f.clone(), cap);
        figures.push(f);
        verdicts.extend(rows);
    }
    let t_max = series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.0))
        .fold(1.0, Real::max);
    let chart = LineChart {
        title: "SPH: kinetic energy left (projectile and shield) against time".into(),
        x_label: "time (us)".into(),
        y_label: "kinetic energy (% of initial)".into(),
        x_range: (0.0, t_max),
        y_range: (0.0, 105.0),
        series,
        markers: Vec::new(),
        shade_above: None,
    };
    write_line_chart(&chart, &dir.join("sph/energy.png"))?;
    write_line_chart(&chart, &dir.join("sph/energy.svg"))?;
    figures.insert(0, "sph/energy.svg".into());
    Ok(StageRecord {
        stage: "sph".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts,
        figures,
        captions,
        report: serde_json::Value::Array(reports),
    })
}

/// The 0-deg check at its spacings: wall time against the error of the kinetic energy left (at
/// 10 us and at the end) against the finest run, and a row per coarser spacing saying whether
/// its verdict is the finest run's. Returns the figure, its caption and the rows.
fn spacing_chart(
    runs: &[(Option<Real>, PathBuf, serde_json::Value)],
    dir: &Path,
) -> Result<(String, String, Vec<Verdict>)> {
    struct Point {
        dx: Real,
        wall: Real,
        /// Kinetic energy left at 10 us and at the last of 10/20/30 us the run reached.
        early: Option<Real>,
        late: Option<Real>,
        verdict: String,
    }
    let mut pts: Vec<Point> = runs
        .iter()
        .map(|(_, out, s)| {
            let dx = s
                .get("parts")
                .and_then(|p| p.as_array())
                .and_then(|p| {
                    p.iter()
                        .filter(|q| q.get("role").and_then(|r| r.as_str()) != Some("projectile"))
                        .filter_map(|q| q.get("spacing_m")?.as_f64())
                        .reduce(Real::min)
                })
                .unwrap_or(Real::NAN)
                * 1e3;
            let ke = kinetic_fractions(out);
            Point {
                dx,
                wall: s
                    .get("wall_time_s")
                    .and_then(|w| w.as_f64())
                    .unwrap_or(Real::NAN),
                early: ke[0],
                late: ke.iter().rev().flatten().next().copied(),
                verdict: s
                    .get("verdict")
                    .and_then(|v| v.as_str())
                    .unwrap_or("none")
                    .to_string(),
            }
        })
        .collect();
    pts.sort_by(|a, b| a.dx.total_cmp(&b.dx));
    let finest = &pts[0];
    let err = |a: Option<Real>, b: Option<Real>| match (a, b) {
        (Some(a), Some(b)) => Some(100.0 * (a - b).abs()),
        _ => None,
    };
    let mut series = Vec::new();
    let mut markers = Vec::new();
    let mut y_max: Real = 1.0;
    type Pick = fn(&Point) -> Option<Real>;
    let picks: [(&str, Pick); 2] = [("at 10 us", |p| p.early), ("at the end", |p| p.late)];
    for (k, (label, pick)) in picks.into_iter().enumerate() {
        let points: Vec<(Real, Real)> = pts
            .iter()
            .filter_map(|p| Some((p.wall, err(pick(p), pick(finest))?)))
            .collect();
        y_max = points.iter().map(|p| p.1).fold(y_max, Real::max);
        series.push(Series {
            label: format!("kinetic energy left {label}"),
            points: points.clone(),
            color: palette(k),
            dash: Dash::Solid,
        });
        markers.push(ricochet_plot::Markers {
            label: String::new(),
            points,
            color: palette(k),
            filled: true,
        });
    }
    let x_max = pts.iter().map(|p| p.wall).fold(1.0, Real::max);
    let chart = LineChart {
        title: "2-D 0-deg check: wall time against error, per spacing".into(),
        x_label: "wall time (s)".into(),
        y_label: "|KE - KE_finest| (% of the initial)".into(),
        x_range: (0.0, 1.1 * x_max),
        y_range: (0.0, 1.1 * y_max),
        series,
        markers,
        shade_above: None,
    };
    write_line_chart(&chart, &dir.join("sph/spacing.png"))?;
    write_line_chart(&chart, &dir.join("sph/spacing.svg"))?;
    let listing: Vec<String> = pts
        .iter()
        .map(|p| format!("{} mm {:.0} s {}", p.dx, p.wall, p.verdict))
        .collect();
    let caption = format!(
        "Run time against error of this lattice's 2-D 0-deg check: wall time of the run at each particle spacing against the difference of its kinetic energy left from the finest run's ({}); the bench of the paper lattice over five spacings is docs/perf/lattice-check-bench.md.",
        listing.join(", ")
    );
    let rows = pts[1..]
        .iter()
        .map(|p| Verdict {
            stage: "sph".into(),
            criterion: format!(
                "the 2-D 0-deg verdict at {} mm against the finest spacing, {} mm",
                p.dx, finest.dx
            ),
            value: err(p.late, finest.late),
            limit: None,
            unit: "% of the initial kinetic energy (difference left at the end)".into(),
            status: Status::Info,
            note: format!(
                "{} at {} mm, {} at {} mm: {}",
                p.verdict,
                p.dx,
                finest.verdict,
                finest.dx,
                if p.verdict == finest.verdict {
                    "the same verdict"
                } else {
                    "the verdict changes with the spacing: the lattice is near its ballistic limit at this shot"
                }
            ),
        })
        .collect();
    Ok(("sph/spacing.svg".into(), caption, rows))
}

/// One run's figures (paths relative to DIR) and their captions.
fn run_figures(
    study: &DesignCheckStudy,
    c: &SphCase,
    out: &Path,
    summary: &serde_json::Value,
    figures: &mut Vec<String>,
    captions: &mut std::collections::BTreeMap<String, String>,
) -> Result<()> {
    let rel = |f: &str| format!("sph/{}/{f}", c.name());
    let label = c.label();
    crate::sph_figures::snapshots(out, c.dim, &format!("SPH {label}"))?;
    let times = "at a tenth, a fifth, half and all of the run's time";
    figures.push(rel("snapshots-body.png"));
    captions.insert(
        rel("snapshots-body.png"),
        format!(
            "SPH {label}: the particles {times}; projectile material red, failed shield material green, intact shield grey (the paper's Figures 17, 18, 20, 21){}. SVG beside it.",
            if c.dim == Dimension::Three { "; the particles within 0.6 of the shield's spacing of y = 0" } else { "" }
        ),
    );
    figures.push(rel("snapshots-speed.png"));
    captions.insert(
        rel("snapshots-speed.png"),
        format!("SPH {label}: the particles {times}, coloured by speed, with velocity arrows for moving particles (the paper's Figures 19-21). SVG beside it."),
    );
    if crate::sph_figures::write_velocity_chart(out, &format!("SPH {label}"))?.is_some() {
        figures.push(rel("velocity.svg"));
        captions.insert(
            rel("velocity.svg"),
            format!("SPH {label}: speed against time of each of the heaviest debris clouds' representative particle (the first to join the cloud; the paper's Figures 23 and 25; mirror-image clouds of a symmetric shot share a curve)."),
        );
    }
    if c.dim == Dimension::Plane {
        let mut d = crate::trace::trace_diagram(&crate::trace::TraceStudy {
            lattice_name: study.lattice_name.clone(),
            lattice: study.lattice.clone(),
            angle_deg: c.angle,
            azimuth_deg: 0.0,
            offset_mm: c.offset,
            offset_y_mm: 0.0,
            physics: study.physics.clone(),
            svg: None,
            png: None,
            limits: crate::trace::TraceLimits::default(),
        })?;
        d.title = format!("Traced paths and SPH damage sites: {}", c.label());
        crate::sph_figures::overlay_paths(&mut d, summary);
        for ext in ["png", "svg"] {
            crate::figures::write_diagram(&d, &out.join(format!("paths.{ext}")))?;
        }
        let angles: Vec<String> = summary
            .get("measured_angles_deg")
            .and_then(|a| a.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|m| {
                        let s = |k: &str| m.get(k).and_then(|v| v.as_str()).unwrap_or("?");
                        let angle = m.get("angle_deg")?.as_f64()?;
                        Some(format!(
                            "{} -> {}: SPH {angle:.0} deg{}",
                            s("from"),
                            s("to"),
                            m.get("traced_deg")
                                .and_then(|t| t.as_f64())
                                .map_or(String::new(), |t| format!(", trace {t:.0} deg"))
                        ))
                    })
                    .collect()
            })
            .unwrap_or_default();
        figures.push(rel("paths.svg"));
        captions.insert(
            rel("paths.svg"),
            format!(
                "{label}: the ray trace's paths (transmitted red, ricochet green; the paper's Figure 6) with the SPH run's damage-site path in blue (the paper's Figure 13 compares measured paths the same way). Angles to each plate's normal: {}.",
                if angles.is_empty() { "none measured".to_string() } else { angles.join("; ") }
            ),
        );
    }
    Ok(())
}

/// The candidate beside the original: the lattice's inclined plate groups optimised by the
/// ray trace (`lattice_optimise`, bounds from the design request), then judged by the trace
/// stage's sweep and the 2-D SPH checks at the plan's angles, kept in `DIR/candidate/`. Its
/// rows are information: the check's verdict is the original's.
fn candidate_stage(
    study: &DesignCheckStudy,
    dir: &Path,
    progress: &mut dyn FnMut(Event),
) -> Result<StageRecord> {
    let not_run = |note: String| StageRecord {
        stage: "candidate".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts: vec![Verdict {
            stage: "candidate".into(),
            criterion: "the lattice optimised by the ray trace, beside the original".into(),
            value: None,
            limit: None,
            unit: String::new(),
            status: Status::NotRun,
            note,
        }],
        figures: Vec::new(),
        captions: Default::default(),
        report: serde_json::Value::Null,
    };
    let Some(opt) = study.request.as_ref().and_then(|r| r.optimise.as_ref()) else {
        return Ok(not_run(
            "no optimiser bounds (the design request's `optimise.bounds_deg`)".into(),
        ));
    };
    let groups = ricochet_lattice::edit::groups(&study.lattice);
    let bounds: std::collections::BTreeMap<String, [Real; 2]> = opt
        .bounds_deg
        .iter()
        .filter(|(n, _)| groups.iter().any(|g| &g.name == *n))
        .map(|(n, b)| (n.clone(), *b))
        .collect();
    if bounds.is_empty() {
        return Ok(not_run(format!(
            "the request's bounds ({}) name no inclined plate group of the lattice",
            opt.bounds_deg
                .keys()
                .cloned()
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    let out = dir.join("candidate");
    let mut s = crate::lattice_optimise::LatticeOptimiseStudy::new(
        &study.lattice_name,
        &study.lattice,
        &study.physics,
        bounds,
    );
    s.monotone = opt.monotone;
    let o = crate::lattice_optimise::optimise(&s)?;
    let path = out.join("lattice.json");
    crate::write_json(&path, &o.lattice)?;
    crate::write_json(&out.join("optimiser.json"), &o)?;
    let changes: Vec<String> = o
        .groups
        .iter()
        .map(|g| format!("{} {:.1} -> {:.1} deg", g.group, g.before_deg, g.after_deg))
        .collect();
    progress(Event::Step {
        name: "candidate",
        what: format!(
            "optimised by the trace: {} ({} candidates, {} refused)",
            changes.join(", "),
            o.evaluations,
            o.refused
        ),
        done: 1,
        total: None,
        elapsed_s: o.wall_time_s,
        eta_s: None,
    });
    let cand = DesignCheckStudy {
        lattice_name: path.to_string_lossy().into_owned(),
        lattice: o.lattice.clone(),
        sph: SphPlan {
            angles_deg: study.sph.candidate_angles_deg.clone(),
            worst_angle: false,
            axisymmetric: false,
            particle_spacing_mm: study.sph.particle_spacing_mm,
            end_time_us: study.sph.end_time_us,
            three_d_spacing_mm: None,
            offsets_mm: Vec::new(),
            spacing_factors: Vec::new(),
            candidate_angles_deg: Vec::new(),
        },
        blc: None,
        ..study.clone()
    };
    let limit = study.criteria.max_normal_energy_fraction;
    let mut verdicts = vec![Verdict {
        stage: "candidate".into(),
        criterion: "the lattice optimised by the ray trace (cost: worst plus mean rear-wall normal energy over incidence 0-75 deg by 5 and offsets about 1 mm apart across the cell, its edges included, ricochets followed)".into(),
        value: Some(o.after.value()),
        limit: None,
        unit: "fraction of incident kinetic energy".into(),
        status: Status::Info,
        note: format!(
            "{}; cost {:.4} -> {:.4} (worst {:.4} -> {:.4}, mean {:.4} -> {:.4}); {} candidates in {:.1} s, {} refused by the lattice rules; written to candidate/lattice.json",
            changes.join(", "),
            o.before.value(),
            o.after.value(),
            o.before.worst,
            o.after.worst,
            o.before.mean,
            o.after.mean,
            o.evaluations,
            o.wall_time_s,
            o.refused
        ),
    }];
    // The candidate's trace, as the trace stage judges the original.
    let sweep = sweep_study(&cand);
    let (png, svg) = (out.join("sweep.png"), out.join("sweep.svg"));
    let t = run_sweep(&sweep, Some(&png), Some(&svg))?;
    let w = &t.report.worst;
    verdicts.push(Verdict {
        stage: "candidate".into(),
        criterion: "the candidate's worst rear-wall normal energy over incidence 0-75 deg and offsets within the centre cell (the trace stage's criterion)".into(),
        value: Some(w.normal_energy_fraction),
        limit: Some(limit),
        unit: "fraction of incident kinetic energy".into(),
        status: Status::Info,
        note: format!(
            "{} at {:.1} deg, offset {:.2} mm (the original: see the trace row)",
            if w.normal_energy_fraction <= limit { "would pass" } else { "would fail" },
            w.incidence_deg,
            w.offset_mm
        ),
    });
    let mut figures = vec!["candidate/sweep.svg".to_string()];
    let mut captions = std::collections::BTreeMap::new();
    captions.insert(
        "candidate/sweep.svg".to_string(),
        format!("The candidate ({}): rear-wall normal energy over incidence and offset from the ray trace, as for the original above.", changes.join(", ")),
    );
    // Its SPH checks, relabelled as this stage's.
    let mut relay = |e: Event| match e {
        Event::Step {
            what,
            done,
            total,
            elapsed_s,
            eta_s,
            ..
        } => progress(Event::Step {
            name: "candidate",
            what: format!("candidate {what}"),
            done,
            total,
            elapsed_s,
            eta_s,
        }),
        Event::Estimate { eta_s, .. } => progress(Event::Estimate {
            name: "candidate",
            eta_s,
        }),
        other => progress(other),
    };
    let sph = sph_stage(&cand, &out, &[], &mut relay)?;
    for mut v in sph.verdicts {
        v.stage = "candidate".into();
        v.criterion = format!("the candidate's {}", v.criterion);
        v.note = format!(
            "{}: {}",
            match v.status {
                Status::Pass => "would pass",
                Status::Fail => "would fail",
                _ => "not run",
            },
            v.note
        );
        v.status = Status::Info;
        verdicts.push(v);
    }
    for f in sph.figures {
        let key = format!("candidate/{f}");
        if let Some(c) = sph.captions.get(&f) {
            captions.insert(key.clone(), format!("The candidate: {c}"));
        } else if f == "sph/energy.svg" {
            captions.insert(
                key.clone(),
                "The candidate: kinetic energy of projectile and shield against time, per SPH check.".into(),
            );
        }
        figures.push(key);
    }
    Ok(StageRecord {
        stage: "candidate".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts,
        figures,
        captions,
        report: serde_json::json!({ "optimiser": o, "sph": sph.report }),
    })
}

/// The equivalent Whipple shield: the lattice's bumper and rear wall at its depth, NNO at
/// 0 deg over 3-8 km/s, against the study's projectile.
fn ballistic_stage(
    study: &DesignCheckStudy,
    dir: &Path,
    done: &[StageRecord],
    progress: &mut dyn FnMut(Event),
) -> Result<StageRecord> {
    let l = &study.lattice;
    let bumper = l
        .plates
        .iter()
        .find(|p| p.role == ricochet_lattice::Role::Bumper)
        .ok_or_else(|| message("the lattice has no bumper"))?;
    let wall = l
        .plates
        .iter()
        .find(|p| p.role == ricochet_lattice::Role::RearWall)
        .ok_or_else(|| message("the lattice has no rear wall"))?;
    let lib = MaterialLibrary::embedded()?;
    let wall_mat = lib.get(&wall.material)?;
    let spacing = (wall.from_mm[1] - wall.thickness_mm / 2.0)
        - (bumper.from_mm[1] + bumper.thickness_mm / 2.0);
    let at = |v: Vec<Real>, png: Option<PathBuf>, svg: Option<PathBuf>| WhippleStudy {
        bumper_thickness_mm: bumper.thickness_mm,
        wall_thickness_mm: wall.thickness_mm,
        spacing_mm: spacing,
        wall_yield_mpa: wall_mat.yield_strength / 1e6,
        angles_deg: vec![0.0],
        velocities_km_s: v,
        projectile_density_g_cm3: lib
            .get(&study.physics.projectile_material)
            .map_or(2.7, |m| m.density / 1e3),
        bumper_density_g_cm3: lib.get(&bumper.material).map_or(2.7, |m| m.density / 1e3),
        wall_density_g_cm3: wall_mat.density / 1e3,
        equation: "nno".into(),
        kh_rule: "printed".into(),
        csv: None,
        png,
        svg,
        max_curves: crate::figures::MAX_CURVES,
    };
    let curve = run_whipple(&at(
        (0..=50).map(|k| 3.0 + 0.1 * k as Real).collect(),
        Some(dir.join("ballistic/whipple.png")),
        Some(dir.join("ballistic/whipple.svg")),
    ))?;
    let point = run_whipple(&at(vec![study.physics.velocity_km_s], None, None))?;
    let dc = match &point.report {
        WhippleReport::Point(p) => p.critical_diameter_mm,
        WhippleReport::Curve { .. } => Real::NAN,
    };
    let mut verdicts = Vec::new();
    let mut figures = vec!["ballistic/whipple.svg".to_string()];
    let mut report = serde_json::Map::new();
    report.insert("whipple".into(), serde_json::to_value(&curve.report)?);
    if let Some(plan) = &study.blc {
        let (v, f, r) = blc_rows(study, plan, dir, done, progress)?;
        verdicts.extend(v);
        figures.push(f);
        report.insert("blc".into(), r);
    }
    let report = serde_json::Value::Object(report);
    verdicts.insert(
        0,
        Verdict {
            stage: "ballistic".into(),
            criterion: format!(
                "NNO critical diameter of the equivalent Whipple (bumper {} mm, wall {} mm, spacing {:.2} mm) at {} km/s, 0 deg",
                bumper.thickness_mm, wall.thickness_mm, spacing, study.physics.velocity_km_s
            ),
            value: Some(dc),
            limit: None,
            unit: "mm".into(),
            status: Status::Info,
            note: format!(
                "the projectile is {} mm: the bumper and rear wall alone {} it; the lattice's own curve: `ricochet blc --lattice zheng2025` (docs/ballistic-limit-sph.md)",
                study.physics.diameter_mm,
                if study.physics.diameter_mm < dc { "would stop" } else { "would not stop" }
            ),
        },
    );
    Ok(StageRecord {
        stage: "ballistic".into(),
        inputs_hash: String::new(),
        results_version: 0,
        wall_time_s: 0.0,
        verdicts,
        figures,
        captions: Default::default(),
        report,
    })
}

/// The SPH ballistic-limit sweep of the lattice and its rows: the critical diameter at the
/// study's velocity against its projectile, and the mean change against the comparison
/// Whipples by NNO.
fn blc_rows(
    study: &DesignCheckStudy,
    plan: &BlcPlan,
    dir: &Path,
    done: &[StageRecord],
    progress: &mut dyn FnMut(Event),
) -> Result<(Vec<Verdict>, String, serde_json::Value)> {
    use crate::blc::{BlcShield, BlcStudy};
    let out = dir.join("ballistic/blc");
    let lattice = if study.lattice_name == crate::inputs::BUILTIN_LATTICE {
        study.lattice_name.clone()
    } else {
        let path = out.join("lattice.json");
        crate::write_json(&path, &study.lattice)?;
        path.to_string_lossy().into_owned()
    };
    let mut s = BlcStudy::new(
        BlcShield::Lattice {
            lattice,
            offset_mm: 0.0,
            cells: LatticeCells::One,
        },
        Dimension::Plane,
    );
    s.velocities_km_s = plan.velocities_km_s.clone();
    s.tolerance_mm = plan.tolerance_mm;
    s.threads_per_run = plan.threads_per_run;
    s.particle_spacing_mm = study.sph.particle_spacing_mm;
    s.projectile_material = study.physics.projectile_material.clone();
    // The estimate: the sweep's measured path lengths (9 runs for the seed, 4 for each other
    // point: docs/ballistic-limit-sph.md) at the SPH stage's 2-D 0-deg run time, shared by
    // the workers (1.55x on 2).
    let run_s = done
        .iter()
        .find(|r| r.stage == "sph")
        .and_then(|r| r.report.as_array())
        .and_then(|a| {
            a.iter()
                .find(|c| c.get("case").and_then(|c| c.as_str()) == Some("2d-0deg"))
        })
        .and_then(|c| c.get("summary")?.get("wall_time_s")?.as_f64())
        .unwrap_or(35.0);
    let speedup = if plan.jobs > 1 { 1.55 } else { 1.0 };
    let expected = 9 + 4 * s.velocities_km_s.len().saturating_sub(1) * s.angles_deg.len().max(1);
    progress(Event::Estimate {
        name: "ballistic",
        eta_s: expected as Real * run_s / speedup,
    });
    let t0 = Instant::now();
    let mut on_run = |rec: &crate::blc::log::RunRecord, n: usize| {
        let elapsed = t0.elapsed().as_secs_f64();
        progress(Event::Step {
            name: "ballistic",
            what: format!(
                "SPH limit run {} km/s, {:.3} mm: {}",
                rec.velocity_km_s, rec.diameter_mm, rec.verdict
            ),
            done: n,
            total: None,
            elapsed_s: elapsed,
            eta_s: Some((expected.saturating_sub(n)) as Real * elapsed / n.max(1) as Real),
        });
    };
    let (r, stats) = crate::blc::run_local(&s, &out, false, plan.jobs, None, Some(&mut on_run))?
        .ok_or_else(|| message("the ballistic-limit sweep was interrupted"))?;
    let v = study.physics.velocity_km_s;
    let pts: Vec<(Real, Real)> = r
        .points
        .iter()
        .filter_map(|p| Some((p.velocity_km_s * 1e3, p.critical_diameter_mm? * 1e-3)))
        .collect();
    // Linear between the swept points; outside them the nearest point, named.
    let curve = ricochet_ballistic::BallisticLimitCurve::new("", 0.0, pts.clone());
    let (at, from) = match curve.diameter(v * 1e3) {
        Some(d) => (
            Some(d * 1e3),
            format!("at {v} km/s, between the swept points"),
        ),
        None => match pts
            .iter()
            .min_by(|a, b| (a.0 - v * 1e3).abs().total_cmp(&(b.0 - v * 1e3).abs()))
        {
            Some(p) => (
                Some(p.1 * 1e3),
                format!("at {} km/s, the swept point nearest {v} km/s", p.0 / 1e3),
            ),
            None => (None, format!("at {v} km/s")),
        },
    };
    let mut rows = vec![Verdict {
        stage: "ballistic".into(),
        criterion: format!("SPH critical diameter of the lattice (2-D, 0 deg) {from}"),
        value: at,
        limit: None,
        unit: "mm".into(),
        status: Status::Info,
        note: match at {
            Some(d) => format!(
                "the {} mm projectile is {} it; {} runs on the search paths in {:.0} s; the verdict is not monotone in the diameter at the 0.1 mm scale, so the limit is known to about 3 % (docs/ballistic-limit-sph.md)",
                study.physics.diameter_mm,
                if study.physics.diameter_mm < d { "below" } else { "above" },
                stats.runs_on_paths,
                stats.wall_time_s
            ),
            None => "no swept point bracketed".into(),
        },
    }];
    if let Some(c) = &r.comparison {
        for w in &c.whipples {
            rows.push(Verdict {
                stage: "ballistic".into(),
                criterion: format!(
                    "mean change of the SPH critical diameter over 3-8 km/s against NNO's 6061 Whipple of the {} ({:.3}/{:.2}/{:.3} mm)",
                    w.name, w.bumper_thickness_mm, w.spacing_mm, w.wall_thickness_mm
                ),
                value: w.mean_change_nno_percent,
                limit: None,
                unit: "%".into(),
                status: Status::Info,
                note: c.note.clone(),
            });
        }
    }
    Ok((
        rows,
        "ballistic/blc/curve.svg".into(),
        serde_json::to_value(&r)?,
    ))
}

/// Runs (or reuses) every stage, writes `report.json` and `report.html`; `progress` hears of
/// each stage's start, estimate, pieces and end.
pub fn run(
    study: &DesignCheckStudy,
    dir: &Path,
    progress: &mut dyn FnMut(Event),
) -> Result<DesignCheckReport> {
    let start = Instant::now();
    let inputs = crate::fnv_hash(&serde_json::to_string(study)?);
    // Each stage sees the stages before it (the SPH stage takes the trace's worst angle).
    type StageFn<'a> =
        Box<dyn Fn(&[StageRecord], &mut dyn FnMut(Event)) -> Result<StageRecord> + 'a>;
    let stages: Vec<(&str, StageFn)> = vec![
        ("analytic", Box::new(|_, _| analytic(study, dir))),
        ("trace", Box::new(|_, _| trace_stage(study, dir))),
        ("sph", Box::new(|done, p| sph_stage(study, dir, done, p))),
        ("candidate", Box::new(|_, p| candidate_stage(study, dir, p))),
        (
            "ballistic",
            Box::new(|done, p| ballistic_stage(study, dir, done, p)),
        ),
    ];
    let n = stages.len();
    let mut done = Vec::new();
    for (k, (name, stage)) in stages.into_iter().enumerate() {
        let file = dir.join("stages").join(format!("{name}.json"));
        let same_inputs: Option<StageRecord> = std::fs::read_to_string(&file)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .filter(|r: &StageRecord| r.inputs_hash == inputs);
        let kept = match same_inputs {
            Some(r) if r.results_version == ricochet_scene::RESULTS_VERSION => Some(r),
            Some(r) => {
                progress(Event::Stale {
                    stage: k + 1,
                    of: n,
                    name,
                    version: r.results_version,
                });
                None
            }
            None => None,
        };
        let t0 = Instant::now();
        if kept.is_none() {
            progress(Event::Start {
                stage: k + 1,
                of: n,
                name,
            });
        }
        let (record, reused) = match kept {
            Some(r) => (r, true),
            None => {
                let mut r = stage(&done, progress)?;
                r.inputs_hash = inputs.clone();
                r.results_version = ricochet_scene::RESULTS_VERSION;
                r.wall_time_s = t0.elapsed().as_secs_f64();
                crate::write_json(&file, &r)?;
                (r, false)
            }
        };
        progress(Event::Done {
            stage: k + 1,
            of: n,
            name,
            wall_time_s: record.wall_time_s,
            reused,
        });
        done.push(record);
    }
    let verdicts: Vec<Verdict> = done.iter().flat_map(|s| s.verdicts.clone()).collect();
    let verdict = if verdicts.iter().any(|v| v.status == Status::Fail) {
        Status::Fail
    } else {
        Status::Pass
    };
    let report = DesignCheckReport {
        format: REPORT_FORMAT,
        lattice: study.lattice.name.clone(),
        verdict,
        verdicts,
        stages: done,
        inputs: study.clone(),
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    crate::write_json(&dir.join("report.json"), &report)?;
    ricochet_io::write_atomic(&dir.join("report.html"), html(&report).as_bytes())?;
    Ok(report)
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Pass => "pass",
        Status::Fail => "fail",
        Status::Info => "info",
        Status::NotRun => "not run",
    }
}

/// `report.html`: the verdict table, then the figures (beside it in DIR) with captions, then
/// the inputs. It opens from disk and loads nothing from the network.
pub fn html(r: &DesignCheckReport) -> String {
    let mut s = String::from("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n");
    s += &format!("<title>Design check: {}</title>\n", escape(&r.lattice));
    s += "<style>body{font-family:sans-serif;max-width:70em;margin:1em auto;padding:0 1em}\
          table{border-collapse:collapse}td,th{border:1px solid #999;padding:.3em .6em;text-align:left}\
          .pass{background:#d9f2d9}.fail{background:#f7d4d4}.info{background:#eef}.not{background:#eee}\
          figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ccc}\
          pre{white-space:pre-wrap;overflow-wrap:anywhere}</style></head><body>\n";
    s += &format!(
        "<h1>Design check: {}</h1>\n<p>Verdict: <b class=\"{}\">{}</b> ({:.1} s)</p>\n",
        escape(&r.lattice),
        status_name(r.verdict).split(' ').next().unwrap_or(""),
        status_name(r.verdict),
        r.wall_time_s
    );
    s += "<table><tr><th>stage</th><th>criterion</th><th>value</th><th>limit</th><th>unit</th><th>status</th><th>note</th></tr>\n";
    for v in &r.verdicts {
        let num = |x: Option<Real>| x.map_or_else(|| "-".into(), |x| format!("{x:.4}"));
        s += &format!(
            "<tr class=\"{}\"><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            status_name(v.status).split(' ').next().unwrap_or(""),
            escape(&v.stage),
            escape(&v.criterion),
            num(v.value),
            num(v.limit),
            escape(&v.unit),
            status_name(v.status),
            escape(&v.note)
        );
    }
    s += "</table>\n<h2>Figures</h2>\n";
    let captions = [
        ("analytic/trajectory-angles.svg", "Debris-cloud angles against incidence for several t/d (the paper's Figure 4)."),
        ("analytic/envelope.svg", "Rear-wall normal kinetic energy along the design chain against incidence, original and optimised."),
        ("trace/sweep.svg", "Rear-wall normal energy over incidence and impact offset from the ray trace; the worst case is marked."),
        ("trace/offsets.svg", "The ray trace's rear-wall normal energy against the impact offset at the SPH checks' angles, with the criterion dashed (the trace's side of the paper's Figure 28; the paper's SPH shots at 12.5 and 22 mm are the `--full` plan's offset runs)."),
        ("sph/energy.svg", "SPH: kinetic energy of projectile and shield against time, per check (the paper's Figures 22, 24, 26)."),
        ("ballistic/whipple.svg", "NNO ballistic limit of the equivalent Whipple shield with the database shots of that configuration."),
        ("ballistic/blc/curve.svg", "The lattice's ballistic limit by SPH (2-D): bracket bars, midpoints and the Christiansen-type fit, with NNO's Whipples of the same total thickness and of the same areal density (the paper's Figure 29)."),
    ];
    for st in &r.stages {
        if !st.figures.is_empty() {
            s += &format!("<h3>{}</h3>\n", escape(&st.stage));
        }
        for f in &st.figures {
            let cap = st
                .captions
                .get(f)
                .map(|c| c.as_str())
                .or_else(|| captions.iter().find(|c| c.0 == f).map(|c| c.1))
                .unwrap_or("");
            s += &format!(
                "<figure><img src=\"{}\" alt=\"{}\"><figcaption>{}</figcaption></figure>\n",
                escape(f),
                escape(f),
                escape(cap)
            );
        }
    }
    s += "<h2>Inputs</h2>\n<pre>";
    s += &escape(&serde_json::to_string_pretty(&r.inputs).unwrap_or_default());
    s += "</pre>\n";
    // For the browser test: after loading, the body says how many figures loaded, how many
    // failed, and how many script errors there were.
    s += "<script>let errors=0;window.addEventListener('error',()=>{errors++;});\
          window.addEventListener('load',()=>{const im=[...document.images];\
          const b=document.body.dataset;b.figures=im.length;\
          b.figuresLoaded=im.filter(i=>i.complete&&i.naturalWidth>0).length;\
          b.scriptErrors=errors;});</script>\n";
    s += "</body></html>\n";
    s
}
