//! `verify`: the SPH verification suite, one record per checked number.

use ricochet_sph::verification::{self, Record};
use serde::Serialize;

use crate::error::{message, Result};

/// One verification record (the `verify --json` line schema); a case that stopped has only
/// `name`, `passed` and `error`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum VerifyLine {
    Record {
        name: String,
        quantity: String,
        measured: f64,
        reference: f64,
        tolerance: f64,
        tolerance_relative: bool,
        passed: bool,
        particles: usize,
        wall_time_s: f64,
    },
    Stopped {
        name: String,
        passed: bool,
        error: String,
    },
}

impl VerifyLine {
    pub fn passed(&self) -> bool {
        match self {
            VerifyLine::Record { passed, .. } | VerifyLine::Stopped { passed, .. } => *passed,
        }
    }

    /// The table row.
    pub fn text(&self) -> String {
        match self {
            VerifyLine::Record {
                name,
                quantity,
                measured,
                reference,
                tolerance,
                tolerance_relative,
                passed,
                particles,
                wall_time_s,
            } => format!(
                "{:<26} {:<34} {:>14.6e} {:>14.6e} {:>9.2e}{} {:>6} {:>9} {:>9.2}",
                name,
                quantity,
                measured,
                reference,
                tolerance,
                if *tolerance_relative { "r" } else { " " },
                if *passed { "yes" } else { "NO" },
                particles,
                wall_time_s
            ),
            VerifyLine::Stopped { name, error, .. } => format!("{name:<26} stopped: {error}"),
        }
    }
}

/// The table header.
pub fn header() -> String {
    format!(
        "{:<26} {:<34} {:>14} {:>14} {:>10} {:>6} {:>9} {:>9}",
        "name", "quantity", "measured", "reference", "tolerance", "passed", "particles", "wall_s"
    )
}

fn line(r: Record) -> VerifyLine {
    VerifyLine::Record {
        name: r.name,
        quantity: r.quantity,
        measured: r.measured,
        reference: r.reference,
        tolerance: r.tolerance,
        tolerance_relative: r.relative,
        passed: r.passed,
        particles: r.particles,
        wall_time_s: r.wall_time_s,
    }
}

/// Runs the suite (`quick`: the light cases), only the named cases when `only` is not empty,
/// handing each line to `each` as its case finishes. Returns the number of failed lines.
pub fn run(quick: bool, only: &[String], each: &mut dyn FnMut(&VerifyLine)) -> Result<usize> {
    let all = verification::cases(quick);
    let names: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
    for c in only {
        if !names.contains(&c.as_str()) {
            return Err(message(format!(
                "--case {c:?} is not a case{}; the cases are {}",
                if quick { " of the quick suite" } else { "" },
                names.join(", ")
            )));
        }
    }
    let mut failed = 0;
    for (name, case) in all {
        if !only.is_empty() && !only.iter().any(|c| c == name) {
            continue;
        }
        let lines = match case() {
            Ok(records) => records.into_iter().map(line).collect(),
            Err(e) => vec![VerifyLine::Stopped {
                name: name.to_string(),
                passed: false,
                error: e.to_string(),
            }],
        };
        for l in &lines {
            failed += !l.passed() as usize;
            each(l);
        }
    }
    Ok(failed)
}
