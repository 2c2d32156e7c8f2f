//! `ricochet trace` and `ricochet sweep`: debris ray trees through a lattice, and maps of the
//! rear-wall normal energy over incidence angle and impact offset.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use ricochet_lattice::{Lattice, Role, ZHENG2025_JSON};
use ricochet_materials::{MaterialLibrary, SoundSpeed};
use ricochet_plot::{Diagram, HeatMap, Polygon, Stroke};
use ricochet_raytrace::{
    sweep, trace, EquationSpeed, PlugModel, Scene, SegmentKind, SweepSpec, Trace, TraceOptions,
};
use ricochet_schonberg::coefficient_set;
use ricochet_units::{deg, km_s, mm, to_deg, to_km_s, to_mm, Real};
use serde_json::{json, Value};

/// The name that selects the embedded paper lattice when no such file exists.
pub const BUILTIN: &str = "zheng2025";

#[derive(clap::Args)]
pub struct PhysicsArgs {
    /// Impact velocity in km/s.
    #[arg(
        long,
        value_name = "KM_S",
        default_value_t = 6.23,
        allow_negative_numbers = true
    )]
    velocity: Real,
    /// Projectile diameter in mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 5.0,
        allow_negative_numbers = true
    )]
    diameter: Real,
    /// Projectile material key (its density sets the plug loss); the paper's 6061 by default.
    #[arg(long, default_value = "al6061-paper")]
    projectile_material: String,
    /// Which sound speed of the plate material is C: bulk, longitudinal, shear, bar or hugoniot-c0.
    #[arg(long, default_value = "bulk")]
    sound_speed_definition: String,
    /// Trajectory coefficient set (`printed`, `a0.471`).
    #[arg(long, default_value = "printed")]
    coefficients: String,
    /// Rays below this kinetic-energy fraction of the projectile's are not followed (dimensionless).
    #[arg(long, value_name = "FRACTION", default_value_t = 1e-4)]
    min_energy: Real,
    /// Rays of a higher generation than this are not followed.
    #[arg(long, value_name = "N", default_value_t = 16)]
    max_depth: u32,
    /// Plug footprint diameter over projectile diameter (dimensionless; 0 switches the loss off).
    #[arg(long, value_name = "RATIO", default_value_t = 1.0)]
    footprint_ratio: Real,
    /// Feed each ray's own slowed speed to the trajectory equations (default: the projectile's, as the paper).
    #[arg(long)]
    local_speed: bool,
}

#[derive(clap::Args)]
pub struct TraceArgs {
    /// Lattice JSON (docs/lattice-format.md); `zheng2025` selects the embedded paper lattice.
    lattice: String,
    /// Incidence angle from the front-face normal in degrees, (-89, 89); positive toward +x.
    #[arg(long, value_name = "DEG", allow_negative_numbers = true)]
    angle: Real,
    /// Azimuth of the incidence plane about the depth axis in degrees (0 = the x-z section).
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    azimuth: Real,
    /// Impact point x offset from the cell axis on the front face, in mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    offset: Real,
    /// Impact point y offset (along the extrusion) in mm.
    #[arg(
        long,
        value_name = "MM",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    offset_y: Real,
    #[command(flatten)]
    physics: PhysicsArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write the section diagram (the paper's Fig. 6) as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
    /// Write the section diagram as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
}

#[derive(clap::Args)]
pub struct SweepArgs {
    /// Lattice JSON; `zheng2025` selects the embedded paper lattice.
    lattice: String,
    /// Incidence angles in degrees: FROM:TO:STEP or a comma list.
    #[arg(
        long,
        value_name = "DEG",
        default_value = "0:75:1",
        allow_hyphen_values = true
    )]
    angles: String,
    /// Impact x offsets in mm: FROM:TO:STEP or a comma list.
    #[arg(
        long,
        value_name = "MM",
        default_value = "-30:30:0.5",
        allow_hyphen_values = true
    )]
    offsets: String,
    /// Impact y offsets in mm (3D panels): FROM:TO:STEP or a comma list.
    #[arg(
        long,
        value_name = "MM",
        default_value = "0",
        allow_hyphen_values = true
    )]
    offsets_y: String,
    /// Azimuth of the incidence plane in degrees.
    #[arg(
        long,
        value_name = "DEG",
        default_value_t = 0.0,
        allow_negative_numbers = true
    )]
    azimuth: Real,
    #[command(flatten)]
    physics: PhysicsArgs,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write the map of rear-wall normal energy as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Write the map as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// A lattice file, or the embedded paper lattice for `zheng2025`.
pub fn load_lattice(lib: &MaterialLibrary, name: &str) -> Result<Lattice> {
    let p = Path::new(name);
    let text = if !p.exists() && name == BUILTIN {
        ZHENG2025_JSON.to_string()
    } else {
        std::fs::read_to_string(p).with_context(|| format!("reading lattice {name}"))?
    };
    Lattice::from_json(&text, lib).with_context(|| format!("lattice {name}"))
}

struct Setup {
    lattice: Lattice,
    scene: Scene,
    model: PlugModel,
    density: Real,
}

fn setup(lattice: &str, p: &PhysicsArgs) -> Result<Setup> {
    let lib = MaterialLibrary::embedded()?;
    let lattice = load_lattice(&lib, lattice)?;
    let def = SoundSpeed::parse(&p.sound_speed_definition).with_context(|| {
        format!(
            "--sound-speed-definition = `{}` is not one of {}",
            p.sound_speed_definition,
            SoundSpeed::ALL.map(|d| d.name()).join(", ")
        )
    })?;
    let scene = Scene::new(&lattice, &lib, def)?;
    let density = lib
        .get(&p.projectile_material)
        .with_context(|| "--projectile-material")?
        .density;
    if !(p.footprint_ratio.is_finite() && (0.0..=10.0).contains(&p.footprint_ratio)) {
        bail!(
            "--footprint-ratio = {} is outside the allowed range [0, 10]",
            p.footprint_ratio
        );
    }
    let model = PlugModel {
        footprint_ratio: p.footprint_ratio,
        ..PlugModel::default()
    };
    Ok(Setup {
        lattice,
        scene,
        model,
        density,
    })
}

fn options<'a>(s: &'a Setup, p: &PhysicsArgs) -> Result<TraceOptions<'a>> {
    let mut o = TraceOptions::new(
        km_s(p.velocity),
        mm(p.diameter),
        s.density,
        coefficient_set(&p.coefficients)?,
        &s.model,
    );
    o.min_energy = p.min_energy;
    o.max_depth = p.max_depth;
    if p.local_speed {
        o.equation_speed = EquationSpeed::Local;
    }
    Ok(o)
}

fn mm3(v: ricochet_units::Vec3) -> [Real; 3] {
    [to_mm(v.x), to_mm(v.y), to_mm(v.z)]
}

fn trace_json(s: &Setup, a: &TraceArgs, t: &Trace) -> Value {
    let sc = &s.scene;
    let name = |p: usize| sc.solid(p).name.clone();
    let segments: Vec<Value> = t
        .segments
        .iter()
        .map(|g| {
            json!({
                "id": g.id,
                "parent": g.parent,
                "kind": g.kind.name(),
                "depth": g.depth,
                "start_mm": mm3(g.start),
                "end_mm": mm3(g.end),
                "direction": [g.direction.x, g.direction.y, g.direction.z],
                "plate": g.plate.map(name),
                "impact_angle_deg": g.impact_angle.map(to_deg),
                "regime": g.regime.map(|r| r.name()),
                "end": g.end_kind.name(),
                "energy_fraction": g.energy,
                "mass_fraction": g.mass,
                "speed_km_s": to_km_s(g.speed * km_s(a.physics.velocity)),
                "warnings": g.warnings.iter().map(|w| w.code()).collect::<Vec<_>>(),
            })
        })
        .collect();
    let p = &t.pruned;
    json!({
        "lattice": s.lattice.name,
        "incidence_deg": a.angle,
        "azimuth_deg": a.azimuth,
        "offset_mm": a.offset,
        "offset_y_mm": a.offset_y,
        "velocity_km_s": a.physics.velocity,
        "diameter_mm": a.physics.diameter,
        "projectile_material": a.physics.projectile_material,
        "coefficients": a.physics.coefficients,
        "sound_speed_definition": a.physics.sound_speed_definition,
        "model": {
            "name": "plug",
            "footprint_ratio": s.model.footprint_ratio,
            "ricochet_speed_ratio": s.model.split.ricochet_speed,
            "equation_speed": if a.physics.local_speed { "local" } else { "projectile" },
            "min_energy_fraction": a.physics.min_energy,
            "max_depth": a.physics.max_depth,
        },
        "segments": segments,
        "segment_count": t.segment_count,
        "main_path": {
            "plates": t.main_path.plates.iter().map(|&p| name(p)).collect::<Vec<_>>(),
            "impact_angles_deg": t.main_path.impact_angles.iter().map(|&a| to_deg(a)).collect::<Vec<_>>(),
            "segments": t.main_path.segments,
            "final_direction": [t.main_path.final_direction.x, t.main_path.final_direction.y, t.main_path.final_direction.z],
            "final_deflection_deg": to_deg(t.main_path.final_deflection),
        },
        "rear_wall": {
            "reached": t.rear_wall.reached,
            "normal_energy_fraction": t.rear_wall.normal_energy,
            "arrivals": t.rear_wall.arrivals,
        },
        "pruned": {
            "below_energy": { "count": p.below_energy, "energy_fraction": p.below_energy_energy },
            "beyond_depth": { "count": p.beyond_depth, "energy_fraction": p.beyond_depth_energy },
            "left_structure": { "count": p.left_structure, "energy_fraction": p.left_structure_energy },
            "segment_limit": { "count": p.segment_limit, "energy_fraction": p.segment_limit_energy },
        },
        "energy_budget": {
            "dissipated_fraction": t.budget.dissipated,
            "edge_on_fraction": t.budget.edge_on,
            "rear_wall_fraction": t.budget.rear_wall,
            "not_followed_fraction": t.budget.not_followed,
            "total": t.budget.total(),
        },
    })
}

/// The paper's Fig. 6: the section with its plates, transmitted rays red, ricochet green.
fn section_diagram(s: &Setup, t: &Trace, title: &str) -> Diagram {
    let l = &s.lattice;
    let sc = &s.scene;
    let half = to_mm(l.cell_width) / 2.0;
    // Show the centre cell, widened to where the rays went, within the panel.
    let ((px0, px1), _) = sc.panel.extent;
    let (mut x0, mut x1) = (-half, half);
    for g in &t.segments {
        for p in [g.start, g.end] {
            x0 = x0.min(to_mm(p.x));
            x1 = x1.max(to_mm(p.x));
        }
    }
    let (x0, x1) = (x0.max(to_mm(px0)), x1.min(to_mm(px1)));
    let z0 = to_mm(sc.panel.front_z - 0.25 * (sc.panel.back_z - sc.panel.front_z));
    let z1 = to_mm(sc.panel.back_z) + 2.0;
    let mut polygons = Vec::new();
    for c in l.cells_x() {
        let dx = c as Real * l.cell_width;
        for p in &l.plates {
            let pts: Vec<(f64, f64)> = p
                .section_corners(dx)
                .iter()
                .map(|q| (to_mm(q.x), to_mm(q.y)))
                .collect();
            if pts.iter().all(|q| q.0 < x0 - 1.0) || pts.iter().all(|q| q.0 > x1 + 1.0) {
                continue;
            }
            let fill = match p.role {
                Role::Bumper | Role::RearWall => (90, 90, 90),
                Role::Side => (70, 110, 170),
                Role::Inclined => (140, 140, 140),
            };
            polygons.push(Polygon { points: pts, fill });
        }
    }
    let strokes = t
        .segments
        .iter()
        .map(|g| Stroke {
            from: (to_mm(g.start.x), to_mm(g.start.z)),
            to: (to_mm(g.end.x), to_mm(g.end.z)),
            color: match g.kind {
                SegmentKind::Incident => (0, 0, 0),
                SegmentKind::Transmitted => (215, 25, 28),
                SegmentKind::Ricochet => (26, 150, 65),
            },
            width: 1 + (3.0 * g.energy.sqrt()).round() as u32,
            arrow: true,
        })
        .collect();
    Diagram {
        title: title.to_string(),
        x_label: "x across the cell (mm)".into(),
        y_label: "depth z (mm)".into(),
        x_range: (x0 - 2.0, x1 + 2.0),
        y_range: (z0, z1),
        polygons,
        strokes,
        legend: vec![
            ("incident".into(), (0, 0, 0)),
            ("transmitted".into(), (215, 25, 28)),
            ("ricochet".into(), (26, 150, 65)),
        ],
    }
}

fn ensure_parent(p: &Path) -> Result<()> {
    if let Some(dir) = p.parent() {
        if !dir.as_os_str().is_empty() {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        }
    }
    Ok(())
}

pub fn run_trace(a: &TraceArgs) -> Result<()> {
    let s = setup(&a.lattice, &a.physics)?;
    let o = options(&s, &a.physics)?;
    let t = trace(
        &s.scene,
        &o,
        deg(a.angle),
        deg(a.azimuth),
        (mm(a.offset), mm(a.offset_y)),
    )?;
    let title = format!(
        "{}: {} deg, offset {} mm, {} km/s, {} mm",
        s.lattice.name, a.angle, a.offset, a.physics.velocity, a.physics.diameter
    );
    for (path, what) in [(&a.svg, "svg"), (&a.png, "png")] {
        if let Some(p) = path {
            if p.extension().and_then(|e| e.to_str()) != Some(what) {
                bail!("--{what} = {} must end in .{what}", p.display());
            }
            ensure_parent(p)?;
            let d = section_diagram(&s, &t, &title);
            // Equal scales: the plot area (about 830 px wide) keeps the section's aspect.
            let aspect = (d.y_range.1 - d.y_range.0) / (d.x_range.1 - d.x_range.0);
            let height = (830.0 * aspect + 110.0).clamp(300.0, 2400.0) as u32;
            ricochet_plot::diagram(&d, p, (900, height))?;
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&trace_json(&s, a, &t))?);
        return Ok(());
    }
    println!("{title}");
    println!("main path (plate: impact angle):");
    for (&p, &ang) in t.main_path.plates.iter().zip(&t.main_path.impact_angles) {
        println!("  {:<16} {:6.2} deg", s.scene.solid(p).name, to_deg(ang));
    }
    println!(
        "final deflection {:.2} deg; rear wall {}; normal energy fraction {:.5} ({} arrivals)",
        to_deg(t.main_path.final_deflection),
        if t.rear_wall.reached {
            "reached"
        } else {
            "not reached"
        },
        t.rear_wall.normal_energy,
        t.rear_wall.arrivals
    );
    let p = &t.pruned;
    println!(
        "{} segments; not followed: {} below energy ({:.2e}), {} beyond depth ({:.2e}), {} left the structure ({:.2e}); dissipated {:.4}",
        t.segment_count,
        p.below_energy,
        p.below_energy_energy,
        p.beyond_depth,
        p.beyond_depth_energy,
        p.left_structure,
        p.left_structure_energy,
        t.budget.dissipated
    );
    for (path, _) in [(&a.svg, ()), (&a.png, ())] {
        if let Some(p) = path {
            println!("wrote {}", p.display());
        }
    }
    Ok(())
}

/// Parses FROM:TO:STEP (inclusive, to round-off) or a comma list.
pub fn parse_values(flag: &str, text: &str, unit: &str) -> Result<Vec<Real>> {
    let bad =
        || format!("--{flag} = `{text}` is not FROM:TO:STEP or a comma list of numbers in {unit}");
    let parts: Vec<&str> = text.split(':').collect();
    let v = if parts.len() == 3 {
        let n: Vec<Real> = parts
            .iter()
            .map(|p| p.trim().parse::<Real>())
            .collect::<Result<_, _>>()
            .with_context(bad)?;
        let (a, b, step) = (n[0], n[1], n[2]);
        if !(a.is_finite() && b.is_finite() && step.is_finite() && step > 0.0 && b >= a) {
            bail!("--{flag} = `{text}`: need FROM <= TO and STEP > 0 ({unit})");
        }
        let count = ((b - a) / step + 1e-9).floor() as usize + 1;
        if count > 100_000 {
            bail!("--{flag} = `{text}` gives {count} values; at most 100000");
        }
        (0..count).map(|i| a + step * i as Real).collect()
    } else if parts.len() == 1 {
        text.split(',')
            .map(|p| p.trim().parse::<Real>())
            .collect::<Result<Vec<_>, _>>()
            .with_context(bad)?
    } else {
        bail!(bad());
    };
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        bail!(bad());
    }
    Ok(v)
}

pub fn run_sweep(a: &SweepArgs) -> Result<()> {
    let s = setup(&a.lattice, &a.physics)?;
    let o = options(&s, &a.physics)?;
    let angles = parse_values("angles", &a.angles, "deg")?;
    let xs = parse_values("offsets", &a.offsets, "mm")?;
    let ys = parse_values("offsets-y", &a.offsets_y, "mm")?;
    let spec = SweepSpec {
        angles: angles.iter().map(|&v| deg(v)).collect(),
        offsets_x: xs.iter().map(|&v| mm(v)).collect(),
        offsets_y: ys.iter().map(|&v| mm(v)).collect(),
        azimuth: deg(a.azimuth),
    };
    let start = Instant::now();
    let map = sweep(&s.scene, &o, &spec)?;
    let wall = start.elapsed().as_secs_f64();
    let worst = *map.worst();
    // The (angle, x) map, the worst over y offsets.
    let grid: Vec<Vec<Real>> = (0..angles.len())
        .map(|ai| {
            (0..xs.len())
                .map(|xi| {
                    (0..ys.len())
                        .map(|yi| map.cell(ai, xi, yi).normal_energy)
                        .fold(0.0, Real::max)
                })
                .collect()
        })
        .collect();
    let per_angle = map.worst_per_angle();
    let title = format!(
        "{}: rear-wall normal energy, {} km/s, {} mm",
        s.lattice.name, a.physics.velocity, a.physics.diameter
    );
    for (path, what) in [(&a.png, "png"), (&a.svg, "svg")] {
        if let Some(p) = path {
            if p.extension().and_then(|e| e.to_str()) != Some(what) {
                bail!("--{what} = {} must end in .{what}", p.display());
            }
            ensure_parent(p)?;
            let h = HeatMap {
                title: title.clone(),
                x_label: "impact offset x (mm)".into(),
                y_label: "incidence angle (deg)".into(),
                value_label: "normal KE fraction".into(),
                xs: xs.clone(),
                ys: angles.clone(),
                values: grid.clone(),
                mark: Some((to_mm(worst.offset.0), to_deg(worst.incidence))),
            };
            ricochet_plot::heatmap(&h, p, (900, 700))?;
        }
    }
    let rays = map.segments();
    if a.json {
        let cells: Vec<Value> = map
            .cells
            .iter()
            .map(|c| {
                json!({
                    "incidence_deg": to_deg(c.incidence),
                    "offset_mm": to_mm(c.offset.0),
                    "offset_y_mm": to_mm(c.offset.1),
                    "normal_energy_fraction": c.normal_energy,
                    "reached": c.reached,
                    "final_deflection_deg": to_deg(c.final_deflection),
                    "segments": c.segments,
                })
            })
            .collect();
        let v = json!({
            "lattice": s.lattice.name,
            "velocity_km_s": a.physics.velocity,
            "diameter_mm": a.physics.diameter,
            "azimuth_deg": a.azimuth,
            "angles_deg": angles,
            "offsets_mm": xs,
            "offsets_y_mm": ys,
            "normal_energy_fraction": grid,
            "worst": {
                "incidence_deg": to_deg(worst.incidence),
                "offset_mm": to_mm(worst.offset.0),
                "offset_y_mm": to_mm(worst.offset.1),
                "normal_energy_fraction": worst.normal_energy,
            },
            "worst_per_angle": angles.iter().zip(&per_angle).map(|(a, e)| json!({"incidence_deg": a, "normal_energy_fraction": e})).collect::<Vec<_>>(),
            "cells": cells,
            "traces": map.cells.len(),
            "segments": rays,
            "wall_time_s": wall,
            "threads": rayon::current_num_threads(),
        });
        println!("{}", serde_json::to_string(&v)?);
        return Ok(());
    }
    println!("{title}");
    println!(
        "{} traces ({} angles x {} x offsets x {} y offsets), {} segments in {:.3} s on {} threads ({:.0} rays/s)",
        map.cells.len(),
        angles.len(),
        xs.len(),
        ys.len(),
        rays,
        wall,
        rayon::current_num_threads(),
        rays as f64 / wall.max(1e-9)
    );
    println!(
        "worst: {:.5} at {:.2} deg, offset {:.2} mm{}",
        worst.normal_energy,
        to_deg(worst.incidence),
        to_mm(worst.offset.0),
        if ys.len() > 1 {
            format!(", y {:.2} mm", to_mm(worst.offset.1))
        } else {
            String::new()
        }
    );
    println!("worst over offsets per incidence angle:");
    let stride = (angles.len() / 16).max(1);
    for (i, (a, e)) in angles.iter().zip(&per_angle).enumerate() {
        if i % stride == 0 || i + 1 == angles.len() {
            println!("  {a:7.2} deg  {e:.5}");
        }
    }
    for p in [&a.png, &a.svg].into_iter().flatten() {
        println!("wrote {}", p.display());
    }
    Ok(())
}
