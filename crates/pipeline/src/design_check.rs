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
}

impl Default for SphPlan {
    fn default() -> Self {
        Self {
            angles_deg: vec![0.0, 30.0, 60.0],
            worst_angle: true,
            axisymmetric: true,
            particle_spacing_mm: None,
            end_time_us: None,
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
    pub wall_time_s: Real,
    pub verdicts: Vec<Verdict>,
    pub figures: Vec<String>,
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

fn analytic(study: &DesignCheckStudy, dir: &Path) -> Result<StageRecord> {
    let Some(request) = &study.request else {
        return Ok(StageRecord {
            stage: "analytic".into(),
            inputs_hash: String::new(),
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
            note: "the optimiser's straight-flight objective; not yet judged by trace and SPH"
                .into(),
        });
    }
    Ok(StageRecord {
        stage: "analytic".into(),
        inputs_hash: String::new(),
        wall_time_s: 0.0,
        verdicts,
        figures: vec![
            "analytic/trajectory-angles.svg".into(),
            "analytic/envelope.svg".into(),
        ],
        report: serde_json::to_value(&o.report)?,
    })
}

fn trace_stage(study: &DesignCheckStudy, dir: &Path) -> Result<StageRecord> {
    let half = study.lattice.cell_width_mm / 2.0;
    let step = (half / 60.0).max(0.25);
    let n = (half / step).floor() as i64;
    let sweep = SweepStudy {
        lattice_name: study.lattice_name.clone(),
        lattice: study.lattice.clone(),
        angles_deg: (0..=75).map(|a| a as Real).collect(),
        offsets_mm: (-n..=n).map(|k| k as Real * step).collect(),
        offsets_y_mm: vec![0.0],
        azimuth_deg: 0.0,
        physics: study.physics.clone(),
        limits: TraceLimits::default(),
    };
    let (png, svg) = (dir.join("trace/sweep.png"), dir.join("trace/sweep.svg"));
    let o = run_sweep(&sweep, Some(&png), Some(&svg))?;
    let w = &o.report.worst;
    let limit = study.criteria.max_normal_energy_fraction;
    Ok(StageRecord {
        stage: "trace".into(),
        inputs_hash: String::new(),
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
        figures: vec!["trace/sweep.svg".into()],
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

/// The SPH checks of the plan, each kept in `DIR/sph/<case>/` (a finished run is reused).
fn sph_stage(study: &DesignCheckStudy, dir: &Path, done: &[StageRecord]) -> Result<StageRecord> {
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
    let mut runs: Vec<(Dimension, Real)> = plan
        .angles_deg
        .iter()
        .map(|&a| (Dimension::Plane, a))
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
            if !runs.iter().any(|r| r.1 == a) {
                runs.push((Dimension::Plane, a));
            }
        }
    }
    if plan.axisymmetric && study.lattice_name == crate::inputs::BUILTIN_LATTICE {
        runs.push((Dimension::Axi, 0.0));
    }
    if runs.is_empty() {
        return Ok(StageRecord {
            stage: "sph".into(),
            inputs_hash: String::new(),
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
            report: serde_json::Value::Null,
        });
    }
    let mut verdicts = Vec::new();
    let mut reports = Vec::new();
    let mut series = Vec::new();
    for (k, &(dim, angle)) in runs.iter().enumerate() {
        let shot = LatticeShot {
            lattice: lattice.clone(),
            angle_deg: angle,
            velocity_km_s: study.physics.velocity_km_s,
            diameter_mm: study.physics.diameter_mm,
            offset_mm: 0.0,
            projectile_material: study.physics.projectile_material.clone(),
            dimension: dim,
            particle_spacing_mm: plan.particle_spacing_mm,
            end_time_us: plan.end_time_us,
            cells: LatticeCells::One,
            allow_thin: false,
        };
        let scene = shot.scene()?;
        let case = format!("{}-{angle}deg", dim.name());
        let out = sph_dir.join(&case);
        let (report, _) = run_kept(&out, &scene, None)?;
        let text = |k: &str| report.get(k).and_then(|v| v.as_str()).unwrap_or("none");
        let wall = report.get("rear_wall");
        let num = |k: &str| wall.and_then(|w| w.get(k)).and_then(|v| v.as_f64());
        let verdict = text("verdict");
        let ke = kinetic_fractions(&out);
        let ke_last = ke.iter().rev().flatten().next().copied();
        let plane = dim == Dimension::Plane;
        verdicts.push(Verdict {
            stage: "sph".into(),
            criterion: format!(
                "SPH {} rear wall at {angle} deg, {} km/s, {} mm: no perforation, no detached \
                 spall (mass through the rear face)",
                if plane { "2-D" } else { "r-z" },
                study.physics.velocity_km_s,
                study.physics.diameter_mm
            ),
            value: num("mass_through_g"),
            limit: None,
            unit: if plane { "g/m" } else { "g" }.into(),
            status: match (text("stop_reason"), verdict) {
                ("completed", "pass" | "critical") => Status::Pass,
                ("completed", "fail") => Status::Fail,
                _ => Status::NotRun,
            },
            note: format!(
                "{verdict} (bulge {:.2} mm, damage {:.2}, spall {:.4}); kinetic energy left {}; \
                 near the ballistic limit the verdict can change with the spacing \
                 (docs/perf/lattice-check-bench.md){}",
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
            label: format!("{} {angle} deg", if plane { "2-D" } else { "r-z" }),
            points: kinetic_history(&out)
                .into_iter()
                .map(|(t, f)| (t, 100.0 * f))
                .collect(),
            color: palette(k),
            dash: if plane { Dash::Solid } else { Dash::Dashed },
        });
        reports.push(serde_json::json!({ "case": case, "summary": report }));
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
    Ok(StageRecord {
        stage: "sph".into(),
        inputs_hash: String::new(),
        wall_time_s: 0.0,
        verdicts,
        figures: vec!["sph/energy.svg".into()],
        report: serde_json::Value::Array(reports),
    })
}

/// The equivalent Whipple shield: the lattice's bumper and rear wall at its depth, NNO at
/// 0 deg over 3-8 km/s, against the study's projectile.
fn ballistic_stage(study: &DesignCheckStudy, dir: &Path) -> Result<StageRecord> {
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
        let (v, f, r) = blc_rows(study, plan, dir)?;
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
        wall_time_s: 0.0,
        verdicts,
        figures,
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
    let (r, stats) = crate::blc::run_local(&s, &out, false, plan.jobs, None, None)?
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

/// Runs (or reuses) every stage, writes `report.json` and `report.html`; `progress` gets
/// (stage number, stage count, name, seconds, reused).
pub fn run(
    study: &DesignCheckStudy,
    dir: &Path,
    progress: &mut dyn FnMut(usize, usize, &str, Real, bool),
) -> Result<DesignCheckReport> {
    let start = Instant::now();
    let inputs = crate::fnv_hash(&serde_json::to_string(study)?);
    // Each stage sees the stages before it (the SPH stage takes the trace's worst angle).
    type Stage<'a> = (
        &'a str,
        Box<dyn Fn(&[StageRecord]) -> Result<StageRecord> + 'a>,
    );
    let stages: Vec<Stage> = vec![
        ("analytic", Box::new(|_| analytic(study, dir))),
        ("trace", Box::new(|_| trace_stage(study, dir))),
        ("sph", Box::new(|done| sph_stage(study, dir, done))),
        ("ballistic", Box::new(|_| ballistic_stage(study, dir))),
    ];
    let n = stages.len();
    let mut done = Vec::new();
    for (k, (name, stage)) in stages.into_iter().enumerate() {
        let file = dir.join("stages").join(format!("{name}.json"));
        let kept: Option<StageRecord> = std::fs::read_to_string(&file)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .filter(|r: &StageRecord| r.inputs_hash == inputs);
        let t0 = Instant::now();
        let (record, reused) = match kept {
            Some(r) => (r, true),
            None => {
                let mut r = stage(&done)?;
                r.inputs_hash = inputs.clone();
                r.wall_time_s = t0.elapsed().as_secs_f64();
                crate::write_json(&file, &r)?;
                (r, false)
            }
        };
        progress(k + 1, n, name, record.wall_time_s, reused);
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
          figure{margin:1.5em 0}img{max-width:100%;border:1px solid #ccc}</style></head><body>\n";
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
        ("sph/energy.svg", "SPH: kinetic energy of projectile and shield against time, per check (the paper's Figures 22, 24, 26)."),
        ("ballistic/whipple.svg", "NNO ballistic limit of the equivalent Whipple shield with the database shots of that configuration."),
        ("ballistic/blc/curve.svg", "The lattice's ballistic limit by SPH (2-D): bracket bars, midpoints and the Christiansen-type fit, with NNO's Whipples of the same total thickness and of the same areal density (the paper's Figure 29)."),
    ];
    for st in &r.stages {
        for f in &st.figures {
            let cap = captions.iter().find(|c| c.0 == f).map_or("", |c| c.1);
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
