//! `ricochet design`: thickness inference, inverse design, envelope, optimiser, report and plots.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use ricochet_design::Path as DebrisPath;
use ricochet_design::*;
use ricochet_materials::MaterialLibrary;
use ricochet_plot::{palette, Dash, LineChart, Series};
use ricochet_schonberg::{
    coefficient_set, trajectory_angles, CoefficientSet, Impact, PiecewiseSplit,
};
use ricochet_units::{deg, to_deg, to_km_s, to_mm, Real};
use serde_json::{json, Value};

#[derive(clap::Args)]
pub struct DesignArgs {
    /// Design request JSON (docs/design-request-format.md); default: the embedded paper chain.
    request: Option<PathBuf>,
    /// Output directory for the plate chain, report and plots.
    #[arg(long, value_name = "DIR", default_value = "out/design")]
    out_dir: PathBuf,
    /// Skip the optimiser even if the request asks for it.
    #[arg(long)]
    no_optimise: bool,
    /// Skip the plots.
    #[arg(long)]
    no_plots: bool,
    /// Print the JSON report instead of text.
    #[arg(long)]
    json: bool,
}

/// Writes via a temporary file and a rename, so an interrupted run never leaves a torn file.
pub(crate) fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}

fn path_json(chain: &Chain, p: &DebrisPath) -> Value {
    json!({
        "incidence_deg": deg_out(p.incidence),
        "plates": p.steps.iter().map(|s| chain.plates[s.plate].name.clone()).collect::<Vec<_>>(),
        "impact_angles_deg": p.steps.iter().map(|s| to_deg(s.impact_angle)).collect::<Vec<_>>(),
        "regimes": p.steps.iter().map(|s| s.regime.name()).collect::<Vec<_>>(),
        "directions_after_deg": p.steps.iter().map(|s| to_deg(s.direction_out)).collect::<Vec<_>>(),
        "energy_fractions_after": p.steps.iter().map(|s| s.transmitted_energy).collect::<Vec<_>>(),
        "final_direction_deg": to_deg(p.final_direction),
        "final_deflection_deg": to_deg(p.final_deflection),
        "completed": p.end == PathEnd::Completed,
        "rear_wall": {
            "main_normal_energy_fraction": p.rear_wall.main,
            "ricochet_normal_energy_fraction": p.rear_wall.ricochet,
            "normal_energy_fraction": p.rear_wall.total(),
        },
    })
}

/// Degrees for reports, rounded to 1e-9 deg so that a converted -30 prints as -30.
fn deg_out(rad: Real) -> Real {
    (to_deg(rad) * 1e9).round() / 1e9
}

fn chain_table(chain: &Chain) -> String {
    let mut s = String::from("  plate      role      inclination_deg  thickness_mm  C_km_s\n");
    for p in &chain.plates {
        s += &format!(
            "  {:<10} {:<9} {:>15.3} {:>13.3} {:>7.3}\n",
            p.name,
            format!("{:?}", p.role).to_lowercase(),
            to_deg(p.inclination),
            to_mm(p.thickness),
            to_km_s(p.sound_speed)
        );
    }
    s
}

pub fn run(a: &DesignArgs) -> Result<()> {
    let text = match &a.request {
        Some(p) => {
            std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?
        }
        None => DEFAULT_REQUEST_JSON.to_string(),
    };
    let req = DesignRequest::from_json(&text)?;
    let lib = MaterialLibrary::embedded()?;
    let (c, def) = crate::resolve_sound_speed_parts(
        &lib,
        &req.material,
        req.sound_speed_km_s,
        &req.sound_speed,
    )?;
    let set = coefficient_set(&req.coefficients)?;
    let split = PiecewiseSplit::paper();
    let model = Model {
        coefficients: set,
        split: &split,
    };
    let mut spec = req.spec(c)?;
    spec.sound_speed_definition = def.clone();

    let oblique = req.oblique_targets()?;
    let (chain, inferred) = match &req.infer_thicknesses {
        Some(inf) => {
            let r = infer_thicknesses(&spec, model, inf.final_deflection_deg.map(deg), &oblique)?;
            let v = json!({
                "inclined_thickness_mm": to_mm(r.inclined_thickness),
                "fixed_plate_thickness_mm": r.fixed_plate_thickness.map(to_mm),
                "bumper_thickness_mm": r.bumper_thickness.map(to_mm),
            });
            (r.chain, Some(v))
        }
        None => {
            let mut ch = inverse_design(&spec, model)?;
            for (k, w) in spec.plates.iter().enumerate() {
                if let Some(f) = w.fixed_inclination {
                    ch.plates[k + 1].inclination = f;
                }
            }
            (ch, None)
        }
    };
    let normal = trace(&chain, model, 0.0)?;
    let oblique_json: Vec<Value> = oblique
        .iter()
        .map(|o| -> Result<Value> {
            let i = chain.index_of(&o.plate).context("oblique target plate")?;
            let p = trace(&chain, model, o.incidence)?;
            Ok(json!({
                "incidence_deg": deg_out(o.incidence), "plate": o.plate,
                "wanted_impact_angle_deg": to_deg(o.impact_angle),
                "impact_angle_deg": p.impact_angle_on(i).map(to_deg),
                "path": path_json(&chain, &p),
            }))
        })
        .collect::<Result<_>>()?;
    let env_angles = req.envelope.angles("envelope")?;
    let env = envelope(&chain, model, &env_angles)?;
    let (wi, wv) = env.worst();
    let env_json: Vec<Value> = env
        .rows
        .iter()
        .map(|r| {
            json!({
                "incidence_deg": deg_out(r.incidence),
                "normal_energy_fraction": r.worst(),
                "plus": path_json(&chain, &r.plus),
                "minus": path_json(&chain, &r.minus),
            })
        })
        .collect();

    let optimised = match (&req.optimise, a.no_optimise) {
        (Some(o), false) => {
            let mut free = Vec::new();
            for (name, [lo, hi]) in &o.bounds_deg {
                let i = chain.index_of(name).with_context(|| {
                    format!("optimise.bounds_deg: `{name}` is not a plate of the chain")
                })?;
                free.push((i, deg(*lo), deg(*hi)));
            }
            free.sort_by_key(|f| f.0);
            let opts = OptimiseOptions {
                free,
                incidences: o.range.angles("optimise.range")?,
                monotone: o.monotone,
                max_evaluations: o.max_evaluations,
                tolerance: 1e-5,
            };
            Some(optimise(&chain, model, &opts)?)
        }
        _ => None,
    };

    std::fs::create_dir_all(&a.out_dir)
        .with_context(|| format!("creating {}", a.out_dir.display()))?;
    let chain_path = a.out_dir.join(format!("{}-chain.json", chain.name));
    write_atomic(
        &chain_path,
        &serde_json::to_string_pretty(&chain.to_file())?,
    )?;
    let mut files = vec![chain_path.display().to_string()];
    let opt_json = match &optimised {
        Some(o) => {
            let p = a
                .out_dir
                .join(format!("{}-optimised-chain.json", chain.name));
            write_atomic(&p, &serde_json::to_string_pretty(&o.chain.to_file())?)?;
            files.push(p.display().to_string());
            Some(json!({
                "worst_normal_energy_fraction_before": o.worst_before,
                "worst_normal_energy_fraction_after": o.worst_after,
                "evaluations": o.evaluations,
                "inclinations_deg": o.chain.plates.iter().map(|p| (p.name.clone(), to_deg(p.inclination))).collect::<Vec<_>>(),
                "history": o.history.iter().map(|(e, v)| json!({"evaluations": e, "worst_normal_energy_fraction": v})).collect::<Vec<_>>(),
            }))
        }
        None => None,
    };
    if !a.no_plots {
        for ext in ["png", "svg"] {
            let p = a.out_dir.join(format!("trajectory-angles.{ext}"));
            crate::write_chart(
                &angle_chart(
                    set,
                    chain.projectile.velocity,
                    c,
                    &def,
                    &[0.1, 0.2, 0.3, 0.5],
                )?,
                &p,
            )?;
            files.push(p.display().to_string());
            let p = a.out_dir.join(format!("envelope.{ext}"));
            crate::write_chart(
                &envelope_chart(&chain, &env, optimised.as_ref(), model, &env_angles)?,
                &p,
            )?;
            files.push(p.display().to_string());
        }
    }
    let report = json!({
        "name": chain.name,
        "velocity_km_s": to_km_s(chain.projectile.velocity),
        "projectile_diameter_mm": to_mm(chain.projectile.diameter),
        "sound_speed_km_s": to_km_s(c),
        "sound_speed_definition": def,
        "coefficients": set.name,
        "inferred_thicknesses": inferred,
        "chain": chain.to_file(),
        "normal_incidence_path": path_json(&chain, &normal),
        "oblique_targets": oblique_json,
        "envelope": env_json,
        "envelope_worst": {"incidence_deg": deg_out(wi), "normal_energy_fraction": wv},
        "optimised": opt_json,
        "files": files,
    });
    let report_path = a.out_dir.join("design-report.json");
    write_atomic(&report_path, &serde_json::to_string_pretty(&report)?)?;
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
        return Ok(());
    }
    println!(
        "design `{}`: {:.2} km/s, d = {:.2} mm, C = {:.3} km/s ({def}), coefficients `{}`",
        chain.name,
        to_km_s(chain.projectile.velocity),
        to_mm(chain.projectile.diameter),
        to_km_s(c),
        set.name
    );
    if let Some(v) = &report["inferred_thicknesses"].as_object() {
        println!(
            "inferred thicknesses (mm): inclined {:.3}, side {}, bumper {}",
            v["inclined_thickness_mm"].as_f64().unwrap_or(f64::NAN),
            v["fixed_plate_thickness_mm"],
            v["bumper_thickness_mm"]
        );
    }
    print!("{}", chain_table(&chain));
    println!(
        "normal incidence: impact angles (deg) {}; final deflection {:.2} deg",
        normal
            .steps
            .iter()
            .map(|s| format!(
                "{}={:.1}",
                chain.plates[s.plate].name,
                to_deg(s.impact_angle)
            ))
            .collect::<Vec<_>>()
            .join(", "),
        to_deg(normal.final_deflection)
    );
    for o in &oblique_json {
        println!(
            "incidence {:>6.1} deg: impact on {} {:.1} deg (wanted {:.1})",
            o["incidence_deg"].as_f64().unwrap_or_default(),
            o["plate"].as_str().unwrap_or(""),
            o["impact_angle_deg"].as_f64().unwrap_or(f64::NAN),
            o["wanted_impact_angle_deg"].as_f64().unwrap_or_default()
        );
    }
    println!(
        "envelope {:.0}-{:.0} deg: worst rear-wall normal energy fraction {:.4} at {:.1} deg",
        to_deg(env_angles[0]),
        to_deg(*env_angles.last().unwrap_or(&0.0)),
        wv,
        to_deg(wi)
    );
    if let Some(o) = &optimised {
        println!(
            "optimiser: worst case {:.4} -> {:.4} in {} evaluations",
            o.worst_before, o.worst_after, o.evaluations
        );
        print!("{}", chain_table(&o.chain));
    }
    println!("wrote {} and {}", files.join(", "), report_path.display());
    Ok(())
}

/// The paper's Fig. 4: transmitted and ricochet angles against incidence for several t/d.
pub fn angle_chart(
    set: &CoefficientSet,
    velocity: Real,
    c: Real,
    def: &str,
    t_over_d: &[Real],
) -> Result<LineChart> {
    let mut series = Vec::new();
    for (k, &td) in t_over_d.iter().enumerate() {
        let mut tr = Vec::new();
        let mut ri = Vec::new();
        for i in 0..=890 {
            let th = i as Real * 0.1;
            let imp = Impact::new(deg(th), velocity, c, td * 1e-3, 1e-3)?;
            let a = trajectory_angles(&imp, set);
            if a.regime.has_transmission() {
                tr.push((th, to_deg(a.transmitted)));
            }
            if a.regime.has_ricochet() {
                ri.push((th, to_deg(a.ricochet)));
            }
        }
        series.push(Series {
            label: format!("transmitted, t/d = {td}"),
            points: tr,
            color: palette(k),
            dash: Dash::Solid,
        });
        series.push(Series {
            label: format!("ricochet, t/d = {td}"),
            points: ri,
            color: palette(k),
            dash: Dash::Dashed,
        });
    }
    series.push(Series {
        label: "gamma1 = theta (clamp)".into(),
        points: vec![(0.0, 0.0), (75.0, 75.0)],
        color: (0, 0, 0),
        dash: Dash::Dashed,
    });
    Ok(LineChart {
        title: format!(
            "Debris-cloud angles, V = {:.2} km/s, C = {:.2} km/s ({def}), `{}`",
            to_km_s(velocity),
            to_km_s(c),
            set.name
        ),
        x_label: "incidence angle (deg from plate normal)".into(),
        y_label: "transmitted (from normal) / ricochet (from surface) angle (deg)".into(),
        x_range: (0.0, 90.0),
        y_range: (0.0, 90.0),
        series,
        ..LineChart::default()
    })
}

fn envelope_chart(
    chain: &Chain,
    env: &Envelope,
    opt: Option<&Optimised>,
    model: Model<'_>,
    angles: &[Real],
) -> Result<LineChart> {
    let pts = |e: &Envelope| {
        e.rows
            .iter()
            .map(|r| (to_deg(r.incidence), r.worst()))
            .collect::<Vec<_>>()
    };
    let mut series = vec![
        Series {
            label: format!("{}: worst of both sides", chain.name),
            points: pts(env),
            color: palette(0),
            dash: Dash::Solid,
        },
        Series {
            label: "main path, +x side".into(),
            points: env
                .rows
                .iter()
                .map(|r| (to_deg(r.incidence), r.plus.rear_wall.main))
                .collect(),
            color: palette(2),
            dash: Dash::Dashed,
        },
        Series {
            label: "main path, -x side".into(),
            points: env
                .rows
                .iter()
                .map(|r| (to_deg(r.incidence), r.minus.rear_wall.main))
                .collect(),
            color: palette(4),
            dash: Dash::Dashed,
        },
    ];
    if let Some(o) = opt {
        let e2 = envelope(&o.chain, model, angles)?;
        series.push(Series {
            label: "optimised chain: worst of both sides".into(),
            points: pts(&e2),
            color: palette(1),
            dash: Dash::Solid,
        });
    }
    Ok(LineChart {
        title: "Kinetic energy normal to the rear wall (fraction of incident)".into(),
        x_label: "incidence angle (deg)".into(),
        y_label: "normal energy fraction".into(),
        x_range: (
            0.0,
            90.0_f64.min(to_deg(*angles.last().unwrap_or(&0.0)) + 1.0),
        ),
        y_range: (0.0, 1.05),
        series,
        ..LineChart::default()
    })
}
