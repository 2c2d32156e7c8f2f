//! `ricochet sph-impact`: a 1-D flyer-plate impact run with frames, history, checkpoints and a
//! JSON summary; a progress bar on a terminal; Ctrl-C stops after the current step with a
//! checkpoint and the summary. The scene is built here from flags; the physics is the library's.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use ricochet_materials::MaterialLibrary;
use ricochet_sph::output::read_checkpoint;
use ricochet_sph::run::{run, RunControl, StopReason};
use ricochet_sph::{Eos, Options, Particles, Simulation, SphMaterial, Strength, Yield};
use ricochet_units::{km_s, mm, mpa, us, Real};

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

fn positive(flag: &str, v: Real, unit: &str) -> Result<()> {
    if !(v.is_finite() && v > 0.0) {
        bail!("--{flag} = {v} {unit} is outside the allowed range (0, inf) {unit}");
    }
    Ok(())
}

pub fn run_impact(a: &SphImpactArgs) -> Result<()> {
    positive("flyer-thickness", a.flyer_thickness, "mm")?;
    positive("target-thickness", a.target_thickness, "mm")?;
    positive("velocity", a.velocity, "km/s")?;
    positive("end", a.end, "us")?;
    if !(a.resolution.is_finite() && (1.0..=2000.0).contains(&a.resolution)) {
        bail!(
            "--resolution = {} per mm is outside the allowed range [1, 2000] per mm",
            a.resolution
        );
    }
    if !(a.frame_interval.is_finite() && a.frame_interval >= 0.0) {
        bail!(
            "--frame-interval = {} us is outside the allowed range [0, inf) us",
            a.frame_interval
        );
    }
    let p_min = match a.spall_mpa {
        Some(v) if !(v.is_finite() && v <= 0.0) => {
            bail!("--spall-mpa = {v} MPa is outside the allowed range (-inf, 0] MPa")
        }
        Some(v) => mpa(v),
        None => Real::NEG_INFINITY,
    };
    let lib = MaterialLibrary::embedded()?;
    let mut mats = Vec::new();
    for (flag, key) in [
        ("flyer-material", &a.flyer_material),
        ("target-material", &a.target_material),
    ] {
        let m = lib.get(key).with_context(|| format!("--{flag}"))?;
        let strength = a.strength.then(|| Strength {
            shear_modulus: m.shear_modulus(),
            yield_model: Yield::JohnsonCook {
                law: m.strength,
                specific_heat: m.specific_heat,
            },
            damage: Some(m.damage),
        });
        mats.push(SphMaterial {
            name: if mats.is_empty() { "flyer" } else { "target" },
            eos: Eos::mie_gruneisen(m, p_min),
            density_bounds: (0.02 * m.density, 4.0 * m.density),
            strength,
        });
    }
    let dx = mm(1.0 / a.resolution);
    let mut p = Particles::<1>::default();
    let (nf, nt) = (
        (a.flyer_thickness * a.resolution).round().max(1.0) as usize,
        (a.target_thickness * a.resolution).round().max(1.0) as usize,
    );
    let rho_f = lib.get(&a.flyer_material)?.density;
    let rho_t = lib.get(&a.target_material)?.density;
    for i in 0..nf {
        let x = -(nf as Real) * dx + (i as Real + 0.5) * dx;
        p.push(
            [x],
            [km_s(a.velocity)],
            rho_f * dx,
            rho_f,
            0.0,
            2.0 * dx,
            0,
            0,
        );
    }
    for i in 0..nt {
        p.push(
            [(i as Real + 0.5) * dx],
            [0.0],
            rho_t * dx,
            rho_t,
            0.0,
            2.0 * dx,
            1,
            1,
        );
    }
    let mut sim = Simulation::new(p, mats, Options::default())?;
    if let Some(file) = &a.restart {
        read_checkpoint(&mut sim, file).with_context(|| format!("--restart {}", file.display()))?;
    }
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
    let summary = run(
        &mut sim,
        RunControl {
            t_end: us(a.end),
            out_dir: Some(&a.out_dir),
            frame_interval: (a.frame_interval > 0.0).then(|| us(a.frame_interval)),
            history_interval: 0.0,
            checkpoint_interval: Some(us(a.end) / 10.0),
            stop: Some(&stop),
            progress: Some(&mut progress),
        },
    )?;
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
