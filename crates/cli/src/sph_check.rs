//! `sph run`, `sph lattice`, `sph whipple`, `sph validate`, `sph bench` (and `sph calibrate`): arguments, the progress bar, Ctrl-C, printing.

use std::path::PathBuf;

use anyhow::{bail, Result};
use ricochet_pipeline::scene::{Dimension, LatticeCells, MirrorName, Scene};
use ricochet_pipeline::sph_check::{
    run_scene, CheckReport, LatticeShot, SceneRun, WhippleShot, MAX_PARTICLES,
};
use ricochet_units::Real;

#[derive(clap::Subcommand)]
pub enum SphCommand {
    /// Run a scene file (docs/scene-format.md) with the debris diagnostics and the verdict.
    Run(RunArgs),
    /// Check a lattice with SPH: one impact, the rear-wall verdict, debris clouds, bumper hole.
    Lattice(LatticeArgs),
    /// Check a Whipple shield with SPH (axisymmetric by default).
    Whipple(WhippleArgs),
    /// The lattice check against its sources: the paper's shots, its offsets, a Whipple smoke
    /// set, or (`--which database`) the test database's development shots at scale beside NNO,
    /// Christiansen-Kerr and Cour-Palais (docs/lattice-check.md). Finished runs are kept.
    Validate(crate::validate::ValidateArgs),
    /// Run time against error of the lattice check: the 2-D paper lattice and an r-z Whipple
    /// shot at several spacings with and without the solver's savings (sleeping particles, the
    /// early stop) and with both integrators; bench.csv and a Pareto plot. Finished runs are
    /// kept.
    Bench(BenchArgs),
    /// The ray tracer's debris model from SPH: a sphere on a single plate over incidence,
    /// thickness over diameter and speed; each run's split behind and in front of the plate
    /// becomes a point of debris-calibration.json (docs/ray-tracing.md). Finished runs are kept.
    Calibrate(crate::calibrate::CalibrateArgs),
}

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Two spacings per family instead of five.
    #[arg(long)]
    quick: bool,
    /// Output folder of the runs (one folder each).
    #[arg(long = "out", value_name = "DIR", default_value = "out/bench-check")]
    out: PathBuf,
    /// Where bench.csv, pareto.png and pareto.svg go.
    #[arg(
        long = "report",
        value_name = "DIR",
        default_value = "docs/perf/lattice-check-bench"
    )]
    report: PathBuf,
    /// Print the rows as JSON.
    #[arg(long)]
    json: bool,
}

fn bench(a: &BenchArgs) -> Result<()> {
    let stop = crate::sph::stop_on_signal();
    let rows = ricochet_pipeline::check_bench::run(
        a.quick,
        &a.out,
        &a.report,
        Some(&stop),
        &mut |name, k, n| eprintln!("[{}/{n}] {name}", k + 1),
    )?;
    if a.json {
        return crate::emit_line(&crate::json(&rows)?);
    }
    crate::emit(&ricochet_pipeline::check_bench::text(&rows, &a.report))
}

#[derive(clap::Args)]
pub struct Common {
    /// Output folder (scene.json, history.csv, clouds.csv, frames/, summary.json).
    #[arg(long = "out", value_name = "DIR", default_value = "out/sph")]
    out: PathBuf,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Continue the interrupted run in DIR (same scene; a later --end-time may be given).
    #[arg(long)]
    restart: bool,
    /// Refuse scenes of more particles than this.
    #[arg(long, value_name = "N", default_value_t = MAX_PARTICLES)]
    max_particles: usize,
    /// Print summary.json instead of the text summary.
    #[arg(long)]
    json: bool,
    /// Symmetry planes (the scene's solver.mirror; lattice and Whipple scenes: auto): auto runs
    /// the half (quarter) of a scene symmetric about x = 0 (and y = 0 in 3-D); none the whole.
    #[arg(long, value_enum)]
    mirror: Option<MirrorArg>,
    /// Keep every plate: no trace-driven pruning (the scene's solver.prune = false; by default
    /// lattice plates the debris cannot reach by the end time are left out).
    #[arg(long)]
    no_prune: bool,
    /// Multi-rate block steps (the scene's solver.block_levels, 0 by default, 0-6): particles
    /// step at the smallest step times 2^b, b up to N, as their own limits allow.
    #[arg(long, value_name = "N")]
    block_levels: Option<u8>,
    /// The pair list's Verlet skin, a fraction of the support in (0, 1] (the scene's
    /// solver.neighbour_skin; by default chosen at every build from the motion).
    #[arg(long, value_name = "FRACTION")]
    skin: Option<f64>,
    /// A materials file of the schema of data/materials.json (Mie-Grueneisen EOS, Johnson-Cook
    /// strength and damage, every value with its source; docs/materials.md), merged over the
    /// embedded materials for this run: its keys name the bodies' materials.
    #[arg(long, value_name = "FILE")]
    materials: Option<PathBuf>,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum MirrorArg {
    Auto,
    None,
    X,
    Y,
    Xy,
}

impl From<MirrorArg> for MirrorName {
    fn from(m: MirrorArg) -> Self {
        match m {
            MirrorArg::Auto => MirrorName::Auto,
            MirrorArg::None => MirrorName::None,
            MirrorArg::X => MirrorName::X,
            MirrorArg::Y => MirrorName::Y,
            MirrorArg::Xy => MirrorName::Xy,
        }
    }
}

#[derive(clap::Args)]
pub struct RunArgs {
    /// The scene file (JSON).
    scene: PathBuf,
    /// End time in us (overrides the scene's end_time_us; for --restart).
    #[arg(long, value_name = "US")]
    end_time: Option<Real>,
    #[command(flatten)]
    common: Common,
}

#[derive(Clone, Copy, clap::ValueEnum)]
pub enum Dim {
    #[value(name = "2d")]
    Plane,
    Axi,
    #[value(name = "3d")]
    Three,
}

impl From<Dim> for Dimension {
    fn from(d: Dim) -> Self {
        match d {
            Dim::Plane => Dimension::Plane,
            Dim::Axi => Dimension::Axi,
            Dim::Three => Dimension::Three,
        }
    }
}

#[derive(clap::Args)]
pub struct LatticeArgs {
    /// Lattice file, `zheng2025` (the paper's, embedded) or `zheng2025-revolved`.
    lattice: String,
    /// Incidence angle from the shield normal in deg.
    #[arg(long, value_name = "DEG")]
    angle: Real,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", allow_negative_numbers = true)]
    velocity: Real,
    /// Projectile diameter in mm.
    #[arg(long, value_name = "MM")]
    diameter: Real,
    /// Impact offset on the front face along x in mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    offset: Real,
    /// Projectile material key.
    #[arg(long, default_value = "al6061-paper")]
    projectile_material: String,
    #[arg(long, value_enum, default_value = "2d")]
    dim: Dim,
    /// Particle spacing in mm (default: three particles through the thinnest plate, chosen
    /// from docs/perf/lattice-check-bench.md); in axi the projectile gets at most its diameter
    /// / 24.
    #[arg(long, value_name = "MM")]
    particle_spacing: Option<Real>,
    /// End time in us (default 30).
    #[arg(long, value_name = "US")]
    end_time: Option<Real>,
    /// Every plate of the panel instead of one cell.
    #[arg(long)]
    panel: bool,
    /// Accept plates fewer than 3 particles thick (coarse runs; the verdict is then rough).
    #[arg(long)]
    allow_thin: bool,
    #[command(flatten)]
    common: Common,
}

#[derive(clap::Args)]
pub struct WhippleArgs {
    /// Bumper thickness in mm.
    #[arg(long, value_name = "MM")]
    bumper_thickness: Real,
    /// Stand-off from the bumper's rear face to the wall's front face in mm.
    #[arg(long, value_name = "MM")]
    spacing: Real,
    /// Rear-wall thickness in mm.
    #[arg(long, value_name = "MM")]
    wall_thickness: Real,
    #[arg(long, default_value = "al6061-t6")]
    bumper_material: String,
    #[arg(long, default_value = "al6061-t6")]
    wall_material: String,
    #[arg(long, default_value = "al6061-t6")]
    projectile_material: String,
    /// Projectile diameter in mm.
    #[arg(long, value_name = "MM")]
    diameter: Real,
    /// Impact velocity in km/s.
    #[arg(long, value_name = "KM_S", allow_negative_numbers = true)]
    velocity: Real,
    /// Incidence angle in deg (0 in axi).
    #[arg(long, value_name = "DEG", default_value_t = 0.0)]
    angle: Real,
    #[arg(long, value_enum, default_value = "axi")]
    dim: Dim,
    /// The bumper's particle spacing in mm, and the wall's unless --wall-particle-spacing is
    /// given (default: three particles through the bumper, twelve through the wall, each plate at
    /// its own; docs/lattice-check.md); in axi the projectile gets at most its diameter / 24.
    #[arg(long, value_name = "MM")]
    particle_spacing: Option<Real>,
    /// The rear wall's own particle spacing in mm (default: see --particle-spacing).
    #[arg(long, value_name = "MM")]
    wall_particle_spacing: Option<Real>,
    /// End time in us (default: the debris' crossing of the stand-off plus the wall's response).
    #[arg(long, value_name = "US")]
    end_time: Option<Real>,
    /// Radius of bumper and wall in mm (default: the stand-off plus four projectile diameters).
    #[arg(long, value_name = "MM")]
    radius: Option<Real>,
    /// Accept plates fewer than 3 particles thick.
    #[arg(long)]
    allow_thin: bool,
    #[command(flatten)]
    common: Common,
}

pub fn sph(c: &SphCommand) -> Result<()> {
    let (mut scene, common) = match c {
        SphCommand::Validate(a) => return crate::validate::validate(a),
        SphCommand::Bench(a) => return bench(a),
        SphCommand::Calibrate(a) => return crate::calibrate::calibrate(a),
        SphCommand::Run(a) => {
            let text = ricochet_pipeline::inputs::read_text(&a.scene, "scene")?;
            let mut s = Scene::from_json(&text)
                .map_err(|e| anyhow::anyhow!("{}: {e}", a.scene.display()))?;
            if let Some(t) = a.end_time {
                s.end_time_us = t;
            }
            (s, &a.common)
        }
        SphCommand::Lattice(a) => (
            LatticeShot {
                lattice: a.lattice.clone(),
                angle_deg: a.angle,
                velocity_km_s: a.velocity,
                diameter_mm: a.diameter,
                offset_mm: a.offset,
                projectile_material: a.projectile_material.clone(),
                dimension: a.dim.into(),
                particle_spacing_mm: a.particle_spacing,
                end_time_us: a.end_time,
                cells: if a.panel {
                    LatticeCells::Panel
                } else {
                    LatticeCells::One
                },
                allow_thin: a.allow_thin,
            }
            .scene()?,
            &a.common,
        ),
        SphCommand::Whipple(a) => (
            WhippleShot {
                bumper_thickness_mm: a.bumper_thickness,
                spacing_mm: a.spacing,
                wall_thickness_mm: a.wall_thickness,
                bumper_material: a.bumper_material.clone(),
                wall_material: a.wall_material.clone(),
                projectile_material: a.projectile_material.clone(),
                diameter_mm: a.diameter,
                velocity_km_s: a.velocity,
                angle_deg: a.angle,
                dimension: a.dim.into(),
                particle_spacing_mm: a.particle_spacing,
                wall_particle_spacing_mm: a.wall_particle_spacing,
                end_time_us: a.end_time,
                radius_mm: a.radius,
                allow_thin: a.allow_thin,
            }
            .scene()?,
            &a.common,
        ),
    };
    if let Some(m) = common.mirror {
        scene.solver.mirror = m.into();
    }
    if common.no_prune {
        scene.solver.prune = false;
    }
    if let Some(l) = common.block_levels {
        scene.solver.block_levels = l;
    }
    if let Some(k) = common.skin {
        scene.solver.neighbour_skin = Some(k);
    }
    if let Some(f) = &common.materials {
        scene.material_file = Some(ricochet_pipeline::inputs::material_file(f)?);
    }
    let run = SceneRun {
        scene,
        out_dir: common.out.clone(),
        restart: common.restart,
        max_particles: common.max_particles,
    };
    let stop = crate::sph::stop_on_signal_in_any_phase();
    let bar = crate::sph::time_bar(common.quiet);
    let mut progress = |t: Real, end: Real, steps: u64| {
        crate::sph::stepping();
        bar.set_position((1000.0 * t / end) as u64);
        bar.set_message(format!("{:.3} us, step {steps}", t * 1e6));
    };
    let r: CheckReport = run_scene(&run, Some(&stop), Some(&mut progress))?;
    bar.finish_and_clear();
    if common.json {
        crate::emit_line(&crate::json(&r)?)?;
    } else {
        crate::emit(&r.text())?;
    }
    match r.stop_reason {
        "completed" | "settled" => Ok(()),
        "interrupted" => {
            eprintln!(
                "interrupted at {:.4} us; continue with --restart --out {}",
                r.time_us,
                common.out.display()
            );
            std::process::exit(130)
        }
        _ => bail!("the run stopped: {}", r.error.clone().unwrap_or_default()),
    }
}
