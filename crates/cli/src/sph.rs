//! `verify` and `sph-impact`: arguments, the progress bar, Ctrl-C, and printing.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{bail, Result};
use ricochet_pipeline::sph_impact::{run_impact, ImpactStudy, StopReason};
use ricochet_pipeline::verify;
use ricochet_units::Real;

#[derive(clap::Args)]
pub struct SphImpactArgs {
    /// Flyer (projectile) material key.
    #[arg(long, default_value = "al6061-paper")]
    flyer_material: String,
    /// Target plate material key.
    #[arg(long, default_value = "alsi10mg-slm")]
    target_material: String,
    /// Flyer thickness in mm.
    #[arg(long, value_name = "MM", default_value_t = 5.0)]
    flyer_thickness: Real,
    /// Target thickness in mm.
    #[arg(long, value_name = "MM", default_value_t = 10.0)]
    target_thickness: Real,
    /// Impact velocity in km/s.
    #[arg(
        long,
        value_name = "KM_S",
        default_value_t = 6.23,
        allow_negative_numbers = true
    )]
    velocity: Real,
    /// Particles per mm.
    #[arg(long, value_name = "PER_MM", default_value_t = 40.0)]
    resolution: Real,
    /// End time in us.
    #[arg(long, value_name = "US", default_value_t = 2.0)]
    end: Real,
    /// Time between VTU frames in us (0: no frames).
    #[arg(long, value_name = "US", default_value_t = 0.1)]
    frame_interval: Real,
    /// Johnson-Cook strength and damage from the material file (default: hydrodynamics only).
    #[arg(long)]
    strength: bool,
    /// Tension cut-off (spall pressure) in MPa, <= 0 (default: none).
    #[arg(long, value_name = "MPA", allow_negative_numbers = true)]
    spall_mpa: Option<Real>,
    /// Continue from this checkpoint (written by an earlier run with the same flags).
    #[arg(long, value_name = "FILE")]
    restart: Option<PathBuf>,
    /// Output folder (frames/, frames.pvd, history.csv, checkpoint.bin, summary.json).
    #[arg(long, value_name = "DIR", default_value = "out/sph-impact")]
    out_dir: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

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

pub fn verify(a: &VerifyArgs) -> Result<()> {
    if !a.json {
        println!("{}", verify::header());
    }
    let failed = verify::run(a.quick, &a.cases, &mut |line| {
        if a.json {
            println!("{}", serde_json::to_string(line).unwrap_or_default());
        } else {
            println!("{}", line.text());
        }
    })?;
    if failed > 0 {
        bail!("{failed} verification record(s) failed");
    }
    Ok(())
}

pub fn impact(a: &SphImpactArgs) -> Result<()> {
    let study = ImpactStudy {
        flyer_material: a.flyer_material.clone(),
        target_material: a.target_material.clone(),
        flyer_thickness_mm: a.flyer_thickness,
        target_thickness_mm: a.target_thickness,
        velocity_km_s: a.velocity,
        resolution_per_mm: a.resolution,
        end_us: a.end,
        frame_interval_us: a.frame_interval,
        strength: a.strength,
        spall_mpa: a.spall_mpa,
        restart: a.restart.clone(),
        out_dir: a.out_dir.clone(),
    };
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // A second Ctrl-C is not caught again: the handler only sets the flag.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::Relaxed));
    }
    let show = !a.quiet && std::io::stderr().is_terminal();
    let bar = indicatif::ProgressBar::new(1000);
    if show {
        bar.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:40} {pos:>4}/1000  t = {msg}  [{elapsed} elapsed, ETA {eta}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut progress = |t: Real, end: Real, _steps: u64| {
        bar.set_position((1000.0 * t / end) as u64);
        bar.set_message(format!("{:.3} us", t * 1e6));
    };
    let summary = run_impact(&study, Some(&stop), Some(&mut progress))?;
    bar.finish_and_clear();
    println!("{}", summary.to_json());
    match summary.stop {
        StopReason::Completed => Ok(()),
        StopReason::Interrupted => {
            eprintln!(
                "interrupted at {:.4} us; continue with --restart {}",
                summary.time * 1e6,
                a.out_dir.join("checkpoint.bin").display()
            );
            Ok(())
        }
        StopReason::Failed(m) => bail!("the run stopped: {m}"),
    }
}
