//! `ricochet ble score` and `ricochet whipple`: ballistic-limit equations, database scoring,
//! curves and the ballistic-limit plot.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use ricochet_ballistic::{
    score, whipple_limit, BallisticLimit, Band, Confusion, Database, Equation, Impact, KhRule,
    MaterialTable, Outcome, Score, WhippleShield, MATERIAL_TABLE_CSV, WHIPPLE_DATABASE_CSV,
};
use ricochet_plot::{palette, Dash, LineChart, Markers, Series};
use ricochet_units::{deg, g_cm3, km_s, mm, mpa, to_mm, Real};
use serde_json::{json, Value};

use crate::trace_cmd::parse_values;

#[derive(clap::Args)]
pub struct BleArgs {
    #[command(subcommand)]
    command: BleCommand,
}

#[derive(clap::Subcommand)]
enum BleCommand {
    /// Score an equation against a Whipple test database (default: the embedded pyBLOSSUM one).
    Score(ScoreArgs),
}

#[derive(clap::Args)]
struct ScoreArgs {
    /// Database CSV in the pyBLOSSUM Whipple format; `whipple` selects the embedded one.
    #[arg(default_value = "whipple")]
    file: String,
    /// nno, cour-palais (bumper and wall as one plate) or christiansen-kerr.
    #[arg(long, default_value = "nno")]
    equation: String,
    /// Christiansen-Kerr k_h reading: printed (default) or reversed (pyBLOSSUM's).
    #[arg(long, default_value = "printed")]
    kh_rule: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
pub struct WhippleArgs {
    /// Bumper thickness in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    bumper_thickness: Real,
    /// Rear wall thickness in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    wall_thickness: Real,
    /// Standoff from the back of the bumper to the front of the rear wall, in mm.
    #[arg(long, value_name = "MM", allow_negative_numbers = true)]
    spacing: Real,
    /// Rear wall yield stress in MPa (276 MPa = 40 ksi for 6061-T6).
    #[arg(long, value_name = "MPA", allow_negative_numbers = true)]
    wall_yield_mpa: Real,
    /// Obliquity from the normal in degrees; a comma list draws one curve each.
    #[arg(
        long,
        value_name = "DEG",
        default_value = "0",
        allow_hyphen_values = true
    )]
    angle: String,
    /// Impact velocity in km/s (one critical diameter).
    #[arg(
        long,
        value_name = "KM_S",
        allow_negative_numbers = true,
        conflicts_with = "velocities"
    )]
    velocity: Option<Real>,
    /// Velocities in km/s as FROM:TO:STEP or a comma list (a curve).
    #[arg(long, value_name = "KM_S", allow_hyphen_values = true)]
    velocities: Option<String>,
    /// Projectile density in g/cm3 (aluminium debris: 2.8).
    #[arg(
        long,
        value_name = "G_CM3",
        default_value_t = 2.8,
        allow_negative_numbers = true
    )]
    projectile_density: Real,
    /// Bumper density in g/cm3.
    #[arg(
        long,
        value_name = "G_CM3",
        default_value_t = 2.7,
        allow_negative_numbers = true
    )]
    bumper_density: Real,
    /// Rear wall density in g/cm3 (Christiansen-Kerr uses it).
    #[arg(
        long,
        value_name = "G_CM3",
        default_value_t = 2.7,
        allow_negative_numbers = true
    )]
    wall_density: Real,
    /// nno or christiansen-kerr.
    #[arg(long, default_value = "nno")]
    equation: String,
    /// Christiansen-Kerr k_h reading: printed or reversed.
    #[arg(long, default_value = "printed")]
    kh_rule: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Write the curve as CSV (velocity_km_s, angle_deg, critical_diameter_mm, regime).
    #[arg(long, value_name = "FILE")]
    csv: Option<PathBuf>,
    /// Write the ballistic-limit plot as PNG.
    #[arg(long, value_name = "FILE")]
    png: Option<PathBuf>,
    /// Write the ballistic-limit plot as SVG.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

fn equation(name: &str, kh: &str) -> Result<Equation> {
    let rule = match kh {
        "printed" => KhRule::Printed,
        "reversed" => KhRule::Reversed,
        other => bail!("--kh-rule = `{other}` is not one of printed, reversed"),
    };
    match name {
        "christiansen-kerr" => Ok(Equation::ChristiansenKerr(rule)),
        _ => Equation::parse(name).with_context(|| {
            format!("--equation = `{name}` is not one of nno, cour-palais, christiansen-kerr")
        }),
    }
}

fn confusion_json(c: &Confusion) -> Value {
    json!({
        "shots": c.shots(),
        "accuracy": c.accuracy(),
        "failures_predicted": c.failures_predicted(),
        "true_positive": c.true_positive,
        "true_negative": c.true_negative,
        "false_positive": c.false_positive,
        "false_negative": c.false_negative,
    })
}

fn band_json(b: &Band) -> Value {
    let mut v = confusion_json(&b.confusion);
    v["kind"] = json!(b.kind);
    v["band"] = json!(b.label);
    v
}

fn load_database(file: &str) -> Result<Database> {
    let text = if file == "whipple" && !std::path::Path::new(file).exists() {
        WHIPPLE_DATABASE_CSV.to_string()
    } else {
        std::fs::read_to_string(file).with_context(|| format!("reading {file}"))?
    };
    Database::parse(&text).with_context(|| format!("database {file}"))
}

fn run_score(a: &ScoreArgs) -> Result<()> {
    let eq = equation(&a.equation, &a.kh_rule)?;
    let db = load_database(&a.file)?;
    let materials = MaterialTable::parse(MATERIAL_TABLE_CSV)?;
    let start = Instant::now();
    let s: Score = score(eq, &db, &materials);
    let wall = start.elapsed().as_secs_f64();
    let c = s.overall;
    if a.json {
        let mut v = confusion_json(&c);
        v["equation"] = json!(s.equation);
        v["database"] = json!(a.file);
        v["by_band"] = json!(s.by_band.iter().map(band_json).collect::<Vec<_>>());
        v["rejected_rows"] = json!(db
            .rejected
            .iter()
            .map(|r| json!({"line": r.line, "shot": r.id, "reason": r.reason}))
            .collect::<Vec<_>>());
        v["skipped_shots"] = json!(s
            .skipped
            .iter()
            .map(|(id, why)| json!({"shot": id, "reason": why}))
            .collect::<Vec<_>>());
        v["shots_with_warnings"] = json!(s.warned);
        v["wall_time_s"] = json!(wall);
        println!("{}", serde_json::to_string_pretty(&v)?);
        return Ok(());
    }
    println!("{} on {} ({} shots)", s.equation, a.file, c.shots());
    println!(
        "accuracy {:.3}  failures predicted {:.3}  TP {}  TN {}  FP {}  FN {}",
        c.accuracy(),
        c.failures_predicted(),
        c.true_positive,
        c.true_negative,
        c.false_positive,
        c.false_negative
    );
    for b in &s.by_band {
        let c = b.confusion;
        println!(
            "  {:<9} {:<9} {:4} shots  accuracy {:.3}  TP {:3} TN {:3} FP {:3} FN {:3}",
            b.kind,
            b.label,
            c.shots(),
            c.accuracy(),
            c.true_positive,
            c.true_negative,
            c.false_positive,
            c.false_negative
        );
    }
    println!(
        "{} rows rejected, {} shots not scored, {} shots outside the validated range; {:.1} ms",
        db.rejected.len(),
        s.skipped.len(),
        s.warned,
        wall * 1e3
    );
    for r in &db.rejected {
        println!("  rejected line {} ({}): {}", r.line, r.id, r.reason);
    }
    for (id, why) in &s.skipped {
        println!("  not scored {id}: {why}");
    }
    Ok(())
}

fn limit_json(v: Real, angle: Real, l: &BallisticLimit) -> Value {
    json!({
        "velocity_km_s": v,
        "angle_deg": angle,
        "critical_diameter_mm": to_mm(l.diameter),
        "regime": l.regime.map(|r| r.name()),
        "warnings": l.warnings.iter().map(|w| w.code()).collect::<Vec<_>>(),
    })
}

/// Database shots of this configuration (t_b, S, t_w within 5 %, yield within 10 %, obliquity
/// within 0.5 deg of `angle`), as (velocity km/s, diameter mm, perforated).
fn matching_shots(db: &Database, s: &WhippleShield, angle: Real) -> Vec<(Real, Real, bool)> {
    let near = |a: Real, b: Real, tol: Real| (a - b).abs() <= tol * b;
    db.shots
        .iter()
        .filter(|x| {
            near(x.bumper_thickness, s.bumper_thickness, 0.05)
                && near(x.spacing, s.spacing, 0.05)
                && near(x.wall_thickness, s.wall_thickness, 0.05)
                && near(x.wall_yield, s.wall_yield, 0.10)
                && (x.angle.to_degrees() - angle).abs() <= 0.5
        })
        .map(|x| {
            (
                x.velocity / 1e3,
                to_mm(x.diameter),
                x.outcome == Outcome::Perforated,
            )
        })
        .collect()
}

pub fn run_whipple(a: &WhippleArgs) -> Result<()> {
    let eq = equation(&a.equation, &a.kh_rule)?;
    if matches!(eq, Equation::CourPalais(_)) {
        bail!("--equation = `cour-palais` is a single-wall equation; use nno or christiansen-kerr");
    }
    let shield = WhippleShield {
        bumper_thickness: mm(a.bumper_thickness),
        bumper_density: g_cm3(a.bumper_density),
        spacing: mm(a.spacing),
        wall_thickness: mm(a.wall_thickness),
        wall_density: g_cm3(a.wall_density),
        wall_yield: mpa(a.wall_yield_mpa),
    };
    let angles = parse_values("angle", &a.angle, "deg")?;
    let velocities = match (&a.velocity, &a.velocities) {
        (Some(v), None) => vec![*v],
        (None, Some(text)) => parse_values("velocities", text, "km/s")?,
        _ => bail!("give --velocity KM_S (one point) or --velocities FROM:TO:STEP (a curve)"),
    };
    let limit = |v: Real, ang: Real| {
        whipple_limit(
            eq,
            &shield,
            &Impact {
                velocity: km_s(v),
                obliquity: deg(ang),
                projectile_density: g_cm3(a.projectile_density),
            },
        )
    };
    let mut rows = Vec::new();
    for &ang in &angles {
        for &v in &velocities {
            rows.push((v, ang, limit(v, ang)?));
        }
    }
    if let Some(p) = &a.csv {
        let mut text =
            String::from("velocity_km_s,angle_deg,critical_diameter_mm,regime,warnings\n");
        for (v, ang, l) in &rows {
            text.push_str(&format!(
                "{v},{ang},{},{},{}\n",
                to_mm(l.diameter),
                l.regime.map_or("", |r| r.name()),
                l.warnings
                    .iter()
                    .map(|w| w.code())
                    .collect::<Vec<_>>()
                    .join(";")
            ));
        }
        crate::design_cmd::write_atomic(p, &text)?;
    }
    let plots: Vec<&PathBuf> = [&a.png, &a.svg].into_iter().flatten().collect();
    if !plots.is_empty() {
        if velocities.len() < 2 {
            bail!("the plot needs a curve: give --velocities FROM:TO:STEP");
        }
        let db = Database::parse(WHIPPLE_DATABASE_CSV)?;
        let mut series = Vec::new();
        let mut markers = Vec::new();
        // Scale to the curves' middle (the ballistic branch climbs steeply at low speed) and to
        // every matching shot.
        let mut y_max: Real = 0.0;
        for (k, &ang) in angles.iter().enumerate() {
            let pts: Vec<(f64, f64)> = rows
                .iter()
                .filter(|r| r.1 == ang)
                .map(|r| (r.0, to_mm(r.2.diameter)))
                .collect();
            let mut sorted: Vec<Real> = pts.iter().map(|p| p.1).collect();
            sorted.sort_by(|a, b| a.total_cmp(b));
            y_max = y_max.max(2.0 * sorted[sorted.len() / 2]);
            series.push(Series {
                label: format!("{} {ang} deg", eq.name()),
                points: pts,
                color: palette(k),
                dash: Dash::Solid,
            });
            let shots = matching_shots(&db, &shield, ang);
            for (failed, label) in [(true, "perforated"), (false, "not perforated")] {
                let pts: Vec<(f64, f64)> = shots
                    .iter()
                    .filter(|s| s.2 == failed)
                    .map(|s| (s.0, s.1))
                    .collect();
                if !pts.is_empty() {
                    y_max = pts.iter().fold(y_max, |m, p| m.max(p.1));
                    markers.push(Markers {
                        label: format!("test {label}, {ang} deg"),
                        points: pts,
                        color: palette(k),
                        filled: failed,
                    });
                }
            }
        }
        // Points above the plot would be drawn clamped to its top edge: leave them out.
        let top = 1.15 * y_max.max(1e-6);
        for s in &mut series {
            s.points.retain(|p| p.1 <= top);
        }
        let chart = LineChart {
            title: format!(
                "Ballistic limit: t_b {} mm, S {} mm, t_w {} mm, {} MPa",
                a.bumper_thickness, a.spacing, a.wall_thickness, a.wall_yield_mpa
            ),
            x_label: "impact velocity (km/s)".into(),
            y_label: "critical projectile diameter (mm)".into(),
            x_range: (
                velocities[0].min(0.0),
                velocities[velocities.len() - 1] * 1.02,
            ),
            y_range: (0.0, top),
            series,
            markers,
            shade_above: Some((0, (200, 30, 30), format!("failure ({} deg)", angles[0]))),
        };
        for p in &plots {
            crate::write_chart(&chart, p)?;
        }
    }
    if a.json {
        let v = if rows.len() == 1 {
            limit_json(rows[0].0, rows[0].1, &rows[0].2)
        } else {
            json!({
                "equation": eq.name(),
                "curve": rows.iter().map(|(v, ang, l)| limit_json(*v, *ang, l)).collect::<Vec<_>>(),
            })
        };
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else if rows.len() == 1 {
        let l = &rows[0].2;
        println!(
            "critical diameter {:.4} mm ({} regime){}",
            to_mm(l.diameter),
            l.regime.map_or("-", |r| r.name()),
            if l.warnings.is_empty() {
                String::new()
            } else {
                format!(
                    "; warnings: {}",
                    l.warnings
                        .iter()
                        .map(|w| w.code())
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
        );
    } else {
        println!("velocity_km_s  angle_deg  critical_diameter_mm  regime");
        for (v, ang, l) in &rows {
            println!(
                "{v:13.3}  {ang:9.1}  {:20.4}  {}{}",
                to_mm(l.diameter),
                l.regime.map_or("-", |r| r.name()),
                if l.warnings.is_empty() {
                    ""
                } else {
                    "  (warned)"
                }
            );
        }
    }
    for p in [&a.csv, &a.png, &a.svg].into_iter().flatten() {
        eprintln!("wrote {}", p.display());
    }
    Ok(())
}

pub fn run_ble(a: &BleArgs) -> Result<()> {
    match &a.command {
        BleCommand::Score(s) => run_score(s),
    }
}
