//! `ricochet`: the command-line face of the toolkit. It parses arguments in the engineer's
//! units, calls one function of `ricochet-pipeline` per command and prints what it returns;
//! the work, the physics and the figures live in the libraries.

mod analytic;
mod ballistic;
mod blc;
mod calibrate;
mod check;
mod optimise;
mod rays;
mod sph;
mod sph_check;
mod validate;

use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "ricochet",
    version,
    about = "Design and verification of trajectory-planning lattice shields"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// Refuse input files (lattices, requests, databases) larger than this, in MiB.
    #[arg(long, global = true, value_name = "MIB", default_value_t = 64)]
    max_input_mb: u64,
}

#[derive(Subcommand)]
enum Command {
    /// Transmitted and ricochet debris-cloud angles of one oblique impact (Schonberg eq. 1 and 2).
    Angles(analytic::AnglesArgs),
    /// Inverse plate-angle design, thickness inference, incidence envelope and optimiser.
    Design(analytic::DesignArgs),
    /// Plot transmitted and ricochet angle against incidence for several t/d (the paper's Fig. 4).
    AnglePlot(analytic::AnglePlotArgs),
    /// List the materials with their sound speeds, or show one with the source of every value.
    Materials(analytic::MaterialsArgs),
    /// Trace the debris ray tree of one impact through a lattice (the paper's Fig. 6).
    Trace(rays::TraceArgs),
    /// Map the rear-wall normal energy over incidence angle and impact offset.
    Sweep(rays::SweepArgs),
    /// Ballistic-limit equations against test data (`ble score`).
    Ble(ballistic::BleArgs),
    /// Critical diameter or ballistic-limit curve of a Whipple shield, with the BLC plot.
    Whipple(ballistic::WhippleArgs),
    /// A shield's ballistic-limit curve from SPH verdicts: a bracket search on the projectile
    /// diameter at each velocity and angle, resumable (DIR/runs.jsonl), on several cores or
    /// MPI ranks; the fit and the Whipple comparison (curve.json, curve.png/svg).
    Blc(blc::BlcArgs),
    /// Run the SPH verification suite and print one record per checked number.
    Verify(sph::VerifyArgs),
    /// SPH checks: a scene file, a lattice shot or a Whipple shot, with the rear-wall verdict.
    #[command(subcommand)]
    Sph(sph_check::SphCommand),
    /// A 1-D SPH flyer-plate impact with frames, history, checkpoints and a JSON summary.
    SphImpact(sph::SphImpactArgs),
    /// The whole pipeline on a candidate lattice: analytic design, ray-trace sweep, SPH and
    /// ballistic-limit stages, report.json and report.html (also `cargo xtask design-check`).
    DesignCheck(check::DesignCheckArgs),
    /// The lattice's plate inclinations searched for the largest SPH critical diameter over the
    /// incidence envelope, the calibrated ray trace ordering the candidates and SPH judging
    /// them (kept and resumable in DIR; docs/design-loop.md).
    Optimise(optimise::OptimiseArgs),
    /// The seeded numerical-stability battery over the whole chain (also `cargo xtask stress`).
    Stress(sph::StressArgs),
}

/// Writes to standard output. A closed pipe (`ricochet ... | head`) ends the program quietly
/// with status 0, as ripgrep does; any other failure (a full disk) is an error (status 2).
pub(crate) fn emit(text: &str) -> anyhow::Result<()> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => anyhow::bail!("writing to standard output: {e}"),
    }
}

/// [`emit`] with a newline.
pub(crate) fn emit_line(text: &str) -> anyhow::Result<()> {
    emit(&format!("{text}\n"))
}

/// Pretty JSON of a report.
pub(crate) fn json(v: &impl serde::Serialize) -> anyhow::Result<String> {
    Ok(serde_json::to_string_pretty(v)?)
}

fn main() {
    let cli = Cli::parse();
    ricochet_pipeline::inputs::set_max_input_bytes(cli.max_input_mb.saturating_mul(1 << 20));
    let r = match &cli.command {
        Command::Angles(a) => analytic::angles(a),
        Command::Design(a) => analytic::design(a),
        Command::AnglePlot(a) => analytic::angle_plot(a),
        Command::Materials(a) => analytic::materials(a),
        Command::Trace(a) => rays::trace(a),
        Command::Sweep(a) => rays::sweep(a),
        Command::Ble(a) => ballistic::ble(a),
        Command::Whipple(a) => ballistic::whipple(a),
        Command::Blc(a) => blc::blc(a),
        Command::Verify(a) => sph::verify(a),
        Command::SphImpact(a) => sph::impact(a),
        Command::Sph(c) => sph_check::sph(c),
        Command::Stress(a) => sph::stress(a),
        Command::DesignCheck(a) => check::design_check(a),
        Command::Optimise(a) => optimise::optimise(a),
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
