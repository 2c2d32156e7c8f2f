//! `ricochet`: the command-line face of the toolkit. It parses arguments in the engineer's units,
//! resolves materials, calls the libraries and writes reports; it holds no physics of its own.

mod ble_cmd;
mod design_cmd;
mod sph_cmd;
mod trace_cmd;
mod verify_cmd;

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_schonberg::{coefficient_set, trajectory_angles, Impact};
use ricochet_units::{deg, km_s, mm, to_deg, to_km_s, Real};
use serde_json::json;

#[derive(Parser)]
#[command(
    name = "ricochet",
    version,
    about = "Design and verification of trajectory-planning lattice shields"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Transmitted and ricochet debris-cloud angles of one oblique impact (Schonberg eq. 1 and 2).
    Angles(AnglesArgs),
    /// Inverse plate-angle design, thickness inference, incidence envelope and optimiser.
    Design(design_cmd::DesignArgs),
    /// Plot transmitted and ricochet angle against incidence for several t/d (the paper's Fig. 4).
    AnglePlot(AnglePlotArgs),
    /// List the materials with their sound speeds, or show one with the source of every value.
    Materials(MaterialsArgs),
    /// Trace the debris ray tree of one impact through a lattice (the paper's Fig. 6).
    Trace(trace_cmd::TraceArgs),
    /// Map the rear-wall normal energy over incidence angle and impact offset.
    Sweep(trace_cmd::SweepArgs),
    /// Ballistic-limit equations against test data (`ble score`).
    Ble(ble_cmd::BleArgs),
    /// Critical diameter or ballistic-limit curve of a Whipple shield, with the BLC plot.
    Whipple(ble_cmd::WhippleArgs),
    /// Run the SPH verification suite and print one record per checked number.
    Verify(verify_cmd::VerifyArgs),
    /// A 1-D SPH flyer-plate impact with frames, history, checkpoints and a JSON summary.
    SphImpact(sph_cmd::SphImpactArgs),
}

#[derive(clap::Args)]
struct MaterialArgs {
    /// Target (plate) material key or database name; gives the sound speed C.
    #[arg(long, default_value = "alsi10mg-slm")]
    material: String,
    /// Sound speed C of the target in km/s; overrides the material's.
    #[arg(long, value_name = "KM_S")]
    sound_speed: Option<Real>,
    /// Which sound speed of the material is C: bulk, longitudinal, shear, bar or hugoniot-c0.
    #[arg(long, default_value = "bulk")]
    sound_speed_definition: String,
    /// Trajectory coefficient set (`printed`, `a0.471`).
    #[arg(long, default_value = "printed")]
    coefficients: String,
}

#[derive(clap::Args)]
struct AnglesArgs {
    /// Incidence angle from the plate normal, in degrees [0, 90).
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    angle: Real,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", allow_negative_numbers = true)]
    velocity: Real,
    /// Plate thickness t_s in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    thickness: Real,
    /// Projectile diameter d in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    diameter: Real,
    #[command(flatten)]
    material: MaterialArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct AnglePlotArgs {
    /// Output file, .png or .svg.
    #[arg(long, value_name = "FILE")]
    out: PathBuf,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", default_value_t = 6.5)]
    velocity: Real,
    /// Thickness-to-diameter ratios t_s/d, comma-separated (dimensionless).
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.2,0.3,0.5")]
    t_over_d: Vec<Real>,
    #[command(flatten)]
    material: MaterialArgs,
}

#[derive(clap::Args)]
struct MaterialsArgs {
    /// Show this material in full (key or database name).
    name: Option<String>,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// The sound speed (m/s) and the name of its definition, from the material or the override.
pub(crate) fn resolve_sound_speed(
    lib: &MaterialLibrary,
    m: &MaterialArgs,
) -> Result<(Real, String)> {
    resolve_sound_speed_parts(lib, &m.material, m.sound_speed, &m.sound_speed_definition)
}

pub(crate) fn resolve_sound_speed_parts(
    lib: &MaterialLibrary,
    material: &str,
    explicit_km_s: Option<Real>,
    definition: &str,
) -> Result<(Real, String)> {
    if let Some(c) = explicit_km_s {
        if !(c.is_finite() && c > 0.0) {
            bail!("--sound-speed = {c} km/s is outside the allowed range (0, inf) km/s");
        }
        return Ok((km_s(c), "explicit".into()));
    }
    let def = SoundSpeed::parse(definition).with_context(|| {
        format!(
            "--sound-speed-definition = `{definition}` is not one of {}",
            SoundSpeed::ALL.map(|d| d.name()).join(", ")
        )
    })?;
    let m = lib.get(material)?;
    Ok((m.sound_speed(def), def.name().into()))
}

fn check_coefficients(name: &str) -> Result<&'static ricochet_schonberg::CoefficientSet> {
    Ok(coefficient_set(name)?)
}

fn angles(a: &AnglesArgs) -> Result<()> {
    let lib = MaterialLibrary::embedded()?;
    let (c, def) = resolve_sound_speed(&lib, &a.material)?;
    let set = check_coefficients(&a.material.coefficients)?;
    if !(a.angle.is_finite() && (0.0..90.0).contains(&a.angle)) {
        bail!(
            "--angle = {} deg is outside the allowed range [0, 90) deg",
            a.angle
        );
    }
    for (flag, v, unit) in [
        ("--velocity", a.velocity, "km/s"),
        ("--thickness", a.thickness, "mm"),
        ("--diameter", a.diameter, "mm"),
    ] {
        if !(v.is_finite() && v > 0.0) {
            bail!("{flag} = {v} {unit} is outside the allowed range (0, inf) {unit}");
        }
    }
    let impact = Impact::new(
        deg(a.angle),
        km_s(a.velocity),
        c,
        mm(a.thickness),
        mm(a.diameter),
    )?;
    let r = trajectory_angles(&impact, set);
    let warnings = r.warning_messages();
    if a.json {
        let v = json!({
            "incidence_deg": a.angle,
            "transmitted_deg": to_deg(r.transmitted),
            "ricochet_deg": to_deg(r.ricochet),
            "regime": r.regime.name(),
            "warnings": warnings,
            "warning_codes": r.warnings.iter().map(|w| w.code()).collect::<Vec<_>>(),
            "v_over_c": impact.v_over_c(),
            "t_over_d": impact.t_over_d(),
            "velocity_km_s": a.velocity,
            "sound_speed_km_s": to_km_s(c),
            "sound_speed_definition": def,
            "material": a.material.material,
            "coefficients": set.name,
        });
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("incidence        {:8.3} deg", a.angle);
        println!(
            "transmitted      {:8.3} deg from the plate normal",
            to_deg(r.transmitted)
        );
        println!(
            "ricochet         {:8.3} deg from the plate surface",
            to_deg(r.ricochet)
        );
        println!("regime           {}", r.regime.name());
        println!(
            "V/C              {:8.4}   (C = {:.3} km/s, {def} sound speed of {})",
            impact.v_over_c(),
            to_km_s(c),
            a.material.material
        );
        println!("t/d              {:8.4}", impact.t_over_d());
        println!("coefficients     {}", set.name);
        for w in warnings {
            println!("warning: {w}");
        }
    }
    Ok(())
}

fn angle_plot(a: &AnglePlotArgs) -> Result<()> {
    let lib = MaterialLibrary::embedded()?;
    let (c, def) = resolve_sound_speed(&lib, &a.material)?;
    let set = check_coefficients(&a.material.coefficients)?;
    if !(a.velocity.is_finite() && a.velocity > 0.0) {
        bail!(
            "--velocity = {} km/s is outside the allowed range (0, inf) km/s",
            a.velocity
        );
    }
    if a.t_over_d.is_empty() || a.t_over_d.iter().any(|t| !(t.is_finite() && *t > 0.0)) {
        bail!("--t-over-d = {:?} must be positive numbers", a.t_over_d);
    }
    let chart = design_cmd::angle_chart(set, km_s(a.velocity), c, &def, &a.t_over_d)?;
    write_chart(&chart, &a.out)?;
    println!("wrote {}", a.out.display());
    Ok(())
}

pub(crate) fn write_chart(chart: &ricochet_plot::LineChart, out: &Path) -> Result<()> {
    if let Some(dir) = out.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    ricochet_plot::line_chart(chart, out, (900, 600))?;
    Ok(())
}

fn materials(a: &MaterialsArgs) -> Result<()> {
    let lib = MaterialLibrary::embedded()?;
    let row = |m: &ricochet_materials::Material| {
        json!({
            "key": m.key,
            "name": m.name,
            "density_g_cm3": m.density / 1e3,
            "bulk_sound_speed_km_s": m.sound_speed(SoundSpeed::Bulk) / 1e3,
            "longitudinal_sound_speed_km_s": m.sound_speed(SoundSpeed::Longitudinal) / 1e3,
            "shear_sound_speed_km_s": m.sound_speed(SoundSpeed::Shear) / 1e3,
            "bar_sound_speed_km_s": m.sound_speed(SoundSpeed::Bar) / 1e3,
            "hugoniot_c0_km_s": m.eos.c0 / 1e3,
        })
    };
    match &a.name {
        None if a.json => {
            let v: Vec<_> = lib.materials().map(row).collect();
            println!("{}", serde_json::to_string_pretty(&v)?);
        }
        None => {
            println!(
                "{:<14} {:>8} {:>8} {:>8} {:>8}  name",
                "key", "rho", "c_bulk", "c_long", "C0"
            );
            println!(
                "{:<14} {:>8} {:>8} {:>8} {:>8}",
                "", "g/cm3", "km/s", "km/s", "km/s"
            );
            for m in lib.materials() {
                println!(
                    "{:<14} {:>8.3} {:>8.3} {:>8.3} {:>8.3}  {}",
                    m.key,
                    m.density / 1e3,
                    m.sound_speed(SoundSpeed::Bulk) / 1e3,
                    m.sound_speed(SoundSpeed::Longitudinal) / 1e3,
                    m.eos.c0 / 1e3,
                    m.name
                );
            }
        }
        Some(name) => {
            let m = lib.get(name)?;
            let mut v = row(m);
            let prov: serde_json::Map<String, serde_json::Value> = m
                .provenance
                .iter()
                .map(|(k, p)| {
                    (
                        k.clone(),
                        json!({"source": p.source, "status": p.status.name(), "note": p.note,
                               "citation": lib.reference(&p.source)}),
                    )
                })
                .collect();
            v["provenance"] = serde_json::Value::Object(prov);
            if a.json {
                println!("{}", serde_json::to_string_pretty(&v)?);
            } else {
                println!("{} ({})", m.key, m.name);
                for (k, p) in &m.provenance {
                    println!(
                        "  {k:<36} {:<10} {:<22} {}",
                        p.status.name(),
                        p.source,
                        p.note.as_deref().unwrap_or("")
                    );
                }
            }
        }
    }
    Ok(())
}

fn main() {
    let cli = Cli::parse();
    let r = match &cli.command {
        Command::Angles(a) => angles(a),
        Command::Design(a) => design_cmd::run(a),
        Command::AnglePlot(a) => angle_plot(a),
        Command::Materials(a) => materials(a),
        Command::Trace(a) => trace_cmd::run_trace(a),
        Command::Sweep(a) => trace_cmd::run_sweep(a),
        Command::Ble(a) => ble_cmd::run_ble(a),
        Command::Whipple(a) => ble_cmd::run_whipple(a),
        Command::Verify(a) => verify_cmd::run(a),
        Command::SphImpact(a) => sph_cmd::run_impact(a),
    };
    if let Err(e) = r {
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
