//! Project automation (`cargo xtask <task>`). `ci` is what CI runs: formatting, clippy with
//! warnings as errors, and the tests in release mode (numerical tests are too slow unoptimised).

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context, Result};

fn project_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace root")
        .to_path_buf()
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    c.current_dir(project_root());
    c
}

fn run(mut c: Command) -> Result<()> {
    eprintln!("$ {c:?}");
    let status = c.status().with_context(|| format!("running {c:?}"))?;
    if !status.success() {
        bail!("{c:?} failed with {status}");
    }
    Ok(())
}

/// The optimised CLI with `args`.
fn cli(args: &[&str]) -> Command {
    let mut c = cargo();
    c.args(["run", "--release", "--quiet", "-p", "ricochet-cli", "--"]);
    c.args(args);
    c
}

fn ci() -> Result<()> {
    let mut fmt = cargo();
    fmt.args(["fmt", "--all", "--", "--check"]);
    run(fmt)?;
    let mut clippy = cargo();
    clippy.args([
        "clippy",
        "--workspace",
        "--all-targets",
        "--release",
        "--",
        "-D",
        "warnings",
    ]);
    run(clippy)?;
    let mut test = cargo();
    test.args(["test", "--workspace", "--release", "--no-fail-fast"]);
    run(test)?;
    // The numerical-stability battery's quick subset (the full one: `cargo xtask stress`).
    run(cli(&["stress", "--quick"]))?;
    // Plots must never pull in system font libraries (fontconfig via plotters' `ttf` feature).
    let out = cargo()
        .args(["tree", "--workspace", "-e", "normal", "-i", "font-kit"])
        .output()?;
    if out.status.success() && !String::from_utf8_lossy(&out.stdout).trim().is_empty() {
        bail!("font-kit is in the dependency tree: some crate enables plotters' default features");
    }
    Ok(())
}

fn main() -> Result<()> {
    let task = std::env::args().nth(1);
    match task.as_deref() {
        Some("ci") => ci(),
        Some("design") => {
            let mut c = cargo();
            c.args([
                "run",
                "--release",
                "--quiet",
                "-p",
                "ricochet-cli",
                "--",
                "design",
            ]);
            c.args(std::env::args().skip(2));
            run(c)
        }
        Some("design-check") => {
            let rest: Vec<String> = std::env::args().skip(2).collect();
            let mut c = cli(&["design-check"]);
            c.args(rest);
            run(c)
        }
        Some("stress") => {
            let rest: Vec<String> = std::env::args().skip(2).collect();
            let mut c = cli(&["stress"]);
            c.args(rest);
            run(c)
        }
        Some("verify") => {
            // The suite is numerical: it runs in the optimised build of the CLI.
            let mut c = cargo();
            c.args([
                "run",
                "--release",
                "--quiet",
                "-p",
                "ricochet-cli",
                "--",
                "verify",
            ]);
            c.args(std::env::args().skip(2));
            run(c)
        }
        _ => {
            eprintln!("usage: cargo xtask <task>\n\ntasks:\n  ci       fmt check, clippy -D warnings, release tests, dependency hygiene\n  design   the analytic design on the embedded default (until design-check exists)\n  verify   the SPH verification suite [--quick] [--json]\n  design-check  the whole pipeline on a lattice [LATTICE.json] [--out DIR]\n  stress   the numerical-stability battery [--quick] [--json] [--seed N]");
            bail!("unknown task {task:?}")
        }
    }
}
