//! What the design check reports: a criterion's status and verdict, a finished stage as kept
//! in `DIR/stages/`, `report.json`, and the progress events a caller hears.

use super::study::DesignCheckStudy;

use ricochet_units::Real;
use serde::{Deserialize, Serialize};

/// How a stage or criterion ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    Pass,
    Fail,
    /// Reported without a criterion.
    Info,
    NotRun,
    /// A screen (the analytic envelope, the ray trace) over its criterion: not a verdict by
    /// itself. SPH at the flagged case judges it; the check's verdict is `flagged` while no
    /// SPH run has.
    Flagged,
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
    /// The screen stage (`trace`, `analytic`) whose flagged case this SPH run judges.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub judges: Option<String>,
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
    /// The stage's own typed report (`DesignReport`, `SweepReport` without its cells, the
    /// [`SphCaseReport`]s, [`CandidateReport`], [`BallisticReport`]) as it is kept in
    /// `stages/`: read back through the typed views ([`StageRecord::sph_cases`]).
    pub report: serde_json::Value,
}

/// One check of the SPH stage's report: its case name and its run's `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SphCaseReport {
    pub case: String,
    pub summary: serde_json::Value,
}

/// The candidate stage's report: the optimiser's result and the candidate's SPH checks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CandidateReport {
    /// `None` when the candidate was given (`--candidate`).
    pub optimiser: Option<crate::lattice_optimise::LatticeOptimised>,
    /// `None` when the SPH stage did not run (`--no-sph`).
    pub sph: Option<Vec<SphCaseReport>>,
    /// The original and the candidate by SPH critical diameter; `None` without SPH.
    pub comparison: Option<super::comparison::DesignComparison>,
}

/// The ballistic stage's report: the equivalent Whipple's NNO curve and, with `--blc`, the
/// lattice's SPH ballistic-limit curve.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BallisticReport {
    #[serde(skip_serializing_if = "Option::is_none")]
    pub blc: Option<crate::blc::curve::BlcReport>,
    pub whipple: crate::ballistic::WhippleReport,
}

impl StageRecord {
    /// The SPH stage's checks (empty for another stage).
    pub fn sph_cases(&self) -> Vec<SphCaseReport> {
        serde_json::from_value(self.report.clone()).unwrap_or_default()
    }

    /// The SPH stage's checks, `None` when it did not run.
    pub fn sph_cases_if_run(&self) -> Option<Vec<SphCaseReport>> {
        (!self.report.is_null()).then(|| self.sph_cases())
    }
}

/// `DIR/report.json` (schema in docs/design-check.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignCheckReport {
    pub format: &'static str,
    pub lattice: String,
    pub verdict: Status,
    pub verdicts: Vec<Verdict>,
    /// Which evidence decided the verdict: the SPH runs judged, the screens they confirmed or
    /// not, and a screen left unconfirmed with the command that would confirm it.
    pub decided_by: String,
    pub stages: Vec<StageRecord>,
    pub inputs: DesignCheckStudy,
    /// The original and the candidate side by side: areal density, SPH critical diameter at
    /// the study's velocity and 0 deg, SPH verdicts at the checked angles (docs/design-check.md).
    pub design_comparison: Option<super::comparison::DesignComparison>,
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

impl DesignCheckReport {
    /// The verdict and each criterion, one line each.
    pub fn text(&self) -> String {
        let mut s = format!(
            "design check of `{}`: {:?}\n  decided by {}\n",
            self.lattice, self.verdict, self.decided_by
        );
        for v in &self.verdicts {
            s += &format!(
                "  {:<9} {:<7} {}{}\n",
                v.stage,
                format!("{:?}", v.status).to_lowercase(),
                v.criterion,
                match (v.value, v.limit) {
                    (Some(x), Some(l)) => format!(": {x:.4} (limit {l})"),
                    (Some(x), None) => format!(": {x:.4} {}", v.unit),
                    _ => format!(" ({})", v.note),
                }
            );
        }
        s
    }
}
