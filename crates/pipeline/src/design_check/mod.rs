//! `design-check`: one command from a candidate lattice to a verdict, stage by stage
//! (docs/design-check.md). Today's stages: the analytic design (trajectory angles along the
//! design paths, the envelope), the ray-trace sweep over angle and offset (the rear-wall
//! normal-energy map, the worst case), the SPH lattice check (2-D at the angles that matter and
//! the trace's worst angle; r-z at 0 deg for the embedded paper lattice) and the
//! ballistic-limit comparison with the equivalent Whipple shield.
//! Each finished stage is kept in `DIR/stages/` with the hash of its inputs, so a re-run after
//! an interruption starts where it stopped. This file runs the stages in order; each stage is a
//! file of its own (`analytic.rs`, `trace.rs`, `sph.rs` with its plan in `plan.rs`,
//! `candidate.rs`, `ballistic.rs`), and so are the study, the report with its text, the
//! figures and the HTML page.

mod analytic;
mod ballistic;
mod candidate;
mod comparison;
mod figures;
mod html;
mod plan;
mod report;
mod sph;
mod study;
mod trace;

use ballistic::ballistic_stage;
use candidate::candidate_stage;
use sph::sph_stage;
use std::path::Path;
use std::time::Instant;
use trace::trace_stage;

use crate::error::Result;

pub use comparison::{AngleVerdict, DesignComparison, DesignSide, SpacingBracket};
pub use html::html;
pub use report::*;
pub use study::*;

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
        ("analytic", Box::new(|_, _| analytic::analytic(study, dir))),
        ("trace", Box::new(|_, _| trace_stage(study, dir))),
        ("sph", Box::new(|done, p| sph_stage(study, dir, done, p))),
        (
            "candidate",
            Box::new(|done, p| candidate_stage(study, dir, done, p)),
        ),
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
    let mut verdicts: Vec<Verdict> = done.iter().flat_map(|s| s.verdicts.clone()).collect();
    let (verdict, decided_by) = decide(&mut verdicts, &study.lattice_name);
    let design_comparison = done
        .iter()
        .find(|r| r.stage == "candidate")
        .and_then(|r| r.report.get("comparison").cloned())
        .and_then(|v| serde_json::from_value(v).ok());
    let report = DesignCheckReport {
        format: REPORT_FORMAT,
        design_comparison,
        lattice: study.lattice.name.clone(),
        verdict,
        verdicts,
        decided_by,
        stages: done,
        inputs: study.clone(),
        wall_time_s: start.elapsed().as_secs_f64(),
    };
    crate::write_json(&dir.join("report.json"), &report)?;
    ricochet_io::write_atomic(&dir.join("report.html"), html(&report).as_bytes())?;
    Ok(report)
}

/// The check's verdict from its rows: `fail` on an SPH failure (or any criterion that fails);
/// a screen over its limit (`flagged`) is decided by the SPH runs that judge its case, and
/// leaves the verdict `flagged` while none has. Each flagged row's note says which runs
/// judged it, or the command that would. Returns the verdict and what decided it.
fn decide(verdicts: &mut [Verdict], lattice: &str) -> (Status, String) {
    let judged = |v: &Verdict| v.stage == "sph" && matches!(v.status, Status::Pass | Status::Fail);
    let sph: Vec<(Option<String>, Status)> = verdicts
        .iter()
        .filter(|v| judged(v))
        .map(|v| (v.judges.clone(), v.status))
        .collect();
    let mut unconfirmed = Vec::new();
    let mut screens = Vec::new();
    for v in verdicts.iter_mut().filter(|v| v.status == Status::Flagged) {
        let by: Vec<&(Option<String>, Status)> = sph
            .iter()
            .filter(|(j, _)| j.as_deref() == Some(v.stage.as_str()))
            .collect();
        let over = match (v.value, v.limit) {
            (Some(x), Some(l)) => format!("{x:.3} > {l}, {}", v.note),
            _ => v.note.clone(),
        };
        if by.is_empty() {
            v.note += &format!(
                "; a screen, not confirmed by SPH: no SPH run judged this case (`ricochet \
                 design-check {lattice}` without --no-sph runs it)"
            );
            unconfirmed.push(format!("{} ({over})", v.stage));
        } else {
            let fails = by.iter().filter(|b| b.1 == Status::Fail).count();
            v.note += &format!(
                "; a screen, judged by {} SPH run{} at this case: {}",
                by.len(),
                if by.len() == 1 { "" } else { "s" },
                if fails == 0 {
                    "pass".to_string()
                } else {
                    format!("{fails} fail")
                }
            );
            screens.push(format!(
                "the {} screen flagged ({over}) and judged by SPH there: {}",
                v.stage,
                if fails == 0 { "pass" } else { "fail" }
            ));
        }
    }
    let failed: Vec<&Verdict> = verdicts
        .iter()
        .filter(|v| v.status == Status::Fail)
        .collect();
    let verdict = if !failed.is_empty() {
        Status::Fail
    } else if !unconfirmed.is_empty() {
        Status::Flagged
    } else {
        Status::Pass
    };
    let mut why = if sph.is_empty() {
        "no SPH run (the screens alone)".to_string()
    } else {
        let fails = sph.iter().filter(|s| s.1 == Status::Fail).count();
        format!(
            "SPH: {} run{} judged, {}",
            sph.len(),
            if sph.len() == 1 { "" } else { "s" },
            if fails == 0 {
                "none failed".to_string()
            } else {
                format!("{fails} failed")
            }
        )
    };
    for f in failed {
        why += &format!("; {} fails: {}", f.stage, f.criterion);
    }
    for s in screens {
        why += &format!("; {s}");
    }
    if !unconfirmed.is_empty() {
        why += &format!(
            "; flagged, not confirmed by SPH: {}",
            unconfirmed.join(", ")
        );
    }
    (verdict, why)
}
