//! `ricochet verify`: the SPH verification suite, one record per checked number.

use anyhow::{bail, Result};
use ricochet_sph::verification;
use serde_json::json;

#[derive(clap::Args)]
pub struct VerifyArgs {
    /// Leave out the heavy cases (3-D Sedov, the Taylor bar, the 2-D plate, the 3-D sphere on a
    /// sheet) and run the rubber rings coarser.
    #[arg(long)]
    quick: bool,
    /// Print one JSON record per line instead of a table.
    #[arg(long)]
    json: bool,
    /// Run only the named case (repeatable; e.g. --case taylor_bar). Unknown names are an
    /// error that lists the cases.
    #[arg(long = "case", value_name = "NAME")]
    cases: Vec<String>,
}

pub fn run(a: &VerifyArgs) -> Result<()> {
    let mut failed = 0;
    if !a.json {
        println!(
            "{:<26} {:<34} {:>14} {:>14} {:>10} {:>6} {:>9} {:>9}",
            "name",
            "quantity",
            "measured",
            "reference",
            "tolerance",
            "passed",
            "particles",
            "wall_s"
        );
    }
    let all = verification::cases(a.quick);
    let names: Vec<&str> = all.iter().map(|(n, _)| *n).collect();
    for c in &a.cases {
        if !names.contains(&c.as_str()) {
            bail!(
                "--case {c:?} is not a case{}; the cases are {}",
                if a.quick { " of the quick suite" } else { "" },
                names.join(", ")
            );
        }
    }
    for (name, case) in all {
        if !a.cases.is_empty() && !a.cases.iter().any(|c| c == name) {
            continue;
        }
        match case().map_err(|e| (name.to_string(), e)) {
            Ok(records) => {
                for r in records {
                    failed += !r.passed as usize;
                    if a.json {
                        println!(
                            "{}",
                            json!({
                                "name": r.name,
                                "quantity": r.quantity,
                                "measured": r.measured,
                                "reference": r.reference,
                                "tolerance": r.tolerance,
                                "tolerance_relative": r.relative,
                                "passed": r.passed,
                                "particles": r.particles,
                                "wall_time_s": r.wall_time_s,
                            })
                        );
                    } else {
                        println!(
                            "{:<26} {:<34} {:>14.6e} {:>14.6e} {:>9.2e}{} {:>6} {:>9} {:>9.2}",
                            r.name,
                            r.quantity,
                            r.measured,
                            r.reference,
                            r.tolerance,
                            if r.relative { "r" } else { " " },
                            if r.passed { "yes" } else { "NO" },
                            r.particles,
                            r.wall_time_s
                        );
                    }
                }
            }
            Err((name, e)) => {
                failed += 1;
                if a.json {
                    println!(
                        "{}",
                        json!({"name": name, "passed": false, "error": e.to_string()})
                    );
                } else {
                    println!("{name:<26} stopped: {e}");
                }
            }
        }
    }
    if failed > 0 {
        bail!("{failed} verification record(s) failed");
    }
    Ok(())
}
