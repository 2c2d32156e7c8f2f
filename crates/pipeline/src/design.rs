//! `design`: thickness inference, inverse design, envelope and optimiser of a plate chain, its
//! report (`design-report.json`), the chain files and the figures.

use std::path::{Path, PathBuf};

use ricochet_design::Path as DebrisPath;
use ricochet_design::{
    envelope, infer_thicknesses, inverse_design, optimise, trace, Chain, ChainFile, DesignRequest,
    Model, OptimiseOptions, PathEnd, DEFAULT_REQUEST_JSON,
};
use ricochet_schonberg::{coefficient_set, PiecewiseSplit};
use ricochet_units::{deg, to_deg, to_km_s, to_mm, Real};
use serde::Serialize;

use crate::error::{message, Context, Result};
use crate::figures;

/// A design run: the request (docs/design-request-format.md) and what to write where.
#[derive(Debug, Clone)]
pub struct DesignStudy {
    pub request: DesignRequest,
    pub out_dir: PathBuf,
    /// Skip the optimiser even if the request asks for it.
    pub no_optimise: bool,
    pub no_plots: bool,
    /// A user's materials file merged over the embedded library (the request's material may
    /// be one of its keys).
    pub material_file: Option<crate::scene::MaterialFile>,
}

impl DesignStudy {
    /// Reads the request file, or the embedded paper chain's request when `path` is `None`.
    pub fn request(path: Option<&Path>) -> Result<DesignRequest> {
        let text = match path {
            Some(p) => crate::inputs::read_text(p, "design request")?,
            None => DEFAULT_REQUEST_JSON.to_string(),
        };
        Ok(DesignRequest::from_json(&text)?)
    }

    /// The design request of a lattice's plate chain: the file given, else the paper's for the
    /// embedded paper lattice, else none.
    pub fn request_for(lattice: &str, path: Option<&Path>) -> Result<Option<DesignRequest>> {
        match (path, lattice == crate::inputs::BUILTIN_LATTICE) {
            (Some(p), _) => Ok(Some(Self::request(Some(p))?)),
            (None, true) => Ok(Some(Self::request(None)?)),
            (None, false) => Ok(None),
        }
    }
}

/// The rear-wall normal energy of one path, as fractions of the incident kinetic energy.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RearWallReport {
    pub main_normal_energy_fraction: Real,
    pub ricochet_normal_energy_fraction: Real,
    pub normal_energy_fraction: Real,
}

/// One debris path through the chain.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PathReport {
    pub incidence_deg: Real,
    pub plates: Vec<String>,
    pub impact_angles_deg: Vec<Real>,
    pub regimes: Vec<&'static str>,
    pub directions_after_deg: Vec<Real>,
    pub energy_fractions_after: Vec<Real>,
    pub final_direction_deg: Real,
    pub final_deflection_deg: Real,
    pub completed: bool,
    pub rear_wall: RearWallReport,
}

/// The thicknesses inferred from the request's targets.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InferredThicknesses {
    pub inclined_thickness_mm: Real,
    pub fixed_plate_thickness_mm: Option<Real>,
    pub bumper_thickness_mm: Option<Real>,
}

/// An oblique target: the impact angle wanted on a plate at an incidence, and the one reached.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObliqueReport {
    pub incidence_deg: Real,
    pub plate: String,
    pub wanted_impact_angle_deg: Real,
    pub impact_angle_deg: Option<Real>,
    pub path: PathReport,
}

/// One incidence of the envelope: the worst of the two sides and both paths.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeRow {
    pub incidence_deg: Real,
    pub normal_energy_fraction: Real,
    pub plus: PathReport,
    pub minus: PathReport,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnvelopeWorst {
    pub incidence_deg: Real,
    pub normal_energy_fraction: Real,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimiserStep {
    pub evaluations: usize,
    pub worst_normal_energy_fraction: Real,
}

/// The optimiser's result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimisedReport {
    pub worst_normal_energy_fraction_before: Real,
    pub worst_normal_energy_fraction_after: Real,
    pub evaluations: usize,
    /// (plate, inclination in deg).
    pub inclinations_deg: Vec<(String, Real)>,
    pub history: Vec<OptimiserStep>,
}

/// `design-report.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    pub name: String,
    pub velocity_km_s: Real,
    pub projectile_diameter_mm: Real,
    pub sound_speed_km_s: Real,
    pub sound_speed_definition: String,
    pub coefficients: String,
    pub inferred_thicknesses: Option<InferredThicknesses>,
    pub chain: ChainFile,
    pub normal_incidence_path: PathReport,
    pub oblique_targets: Vec<ObliqueReport>,
    pub envelope: Vec<EnvelopeRow>,
    pub envelope_worst: EnvelopeWorst,
    pub optimised: Option<OptimisedReport>,
    pub files: Vec<String>,
}

/// The finished design: the report and what the text form needs beyond it.
#[derive(Debug, Clone)]
pub struct DesignOutcome {
    pub report: DesignReport,
    pub report_path: PathBuf,
    pub chain: Chain,
    pub optimised_chain: Option<Chain>,
    /// The envelope's first and last incidence (deg).
    pub envelope_span_deg: (Real, Real),
}

/// Degrees for reports, rounded to 1e-9 deg so that a converted -30 prints as -30.
fn deg_out(rad: Real) -> Real {
    ricochet_units::tidy(to_deg(rad))
}

fn path_report(chain: &Chain, p: &DebrisPath) -> PathReport {
    PathReport {
        incidence_deg: deg_out(p.incidence),
        plates: p
            .steps
            .iter()
            .map(|s| chain.plates[s.plate].name.clone())
            .collect(),
        impact_angles_deg: p.steps.iter().map(|s| to_deg(s.impact_angle)).collect(),
        regimes: p.steps.iter().map(|s| s.regime.name()).collect(),
        directions_after_deg: p.steps.iter().map(|s| to_deg(s.direction_out)).collect(),
        energy_fractions_after: p.steps.iter().map(|s| s.transmitted_energy).collect(),
        final_direction_deg: to_deg(p.final_direction),
        final_deflection_deg: to_deg(p.final_deflection),
        completed: p.end == PathEnd::Completed,
        rear_wall: RearWallReport {
            main_normal_energy_fraction: p.rear_wall.main,
            ricochet_normal_energy_fraction: p.rear_wall.ricochet,
            normal_energy_fraction: p.rear_wall.total(),
        },
    }
}

/// Runs the design and writes its files.
pub fn run(study: &DesignStudy) -> Result<DesignOutcome> {
    let req = &study.request;
    let lib =
        crate::scene::MaterialFile::library(study.material_file.as_ref()).context("--materials")?;
    let (c, def) = crate::inputs::sound_speed(
        &lib,
        &req.material,
        req.sound_speed_km_s,
        ("sound_speed_km_s", "sound_speed"),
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
            let v = InferredThicknesses {
                inclined_thickness_mm: to_mm(r.inclined_thickness),
                fixed_plate_thickness_mm: r.fixed_plate_thickness.map(to_mm),
                bumper_thickness_mm: r.bumper_thickness.map(to_mm),
            };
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
    let oblique_targets: Vec<ObliqueReport> = oblique
        .iter()
        .map(|o| -> Result<ObliqueReport> {
            let i = chain
                .index_of(&o.plate)
                .ok_or_else(|| message("oblique target plate"))?;
            let p = trace(&chain, model, o.incidence)?;
            Ok(ObliqueReport {
                incidence_deg: deg_out(o.incidence),
                plate: o.plate.clone(),
                wanted_impact_angle_deg: to_deg(o.impact_angle),
                impact_angle_deg: p.impact_angle_on(i).map(to_deg),
                path: path_report(&chain, &p),
            })
        })
        .collect::<Result<_>>()?;
    let env_angles = req.envelope.angles("envelope")?;
    let env = envelope(&chain, model, &env_angles)?;
    let (wi, wv) = env.worst();
    let env_rows: Vec<EnvelopeRow> = env
        .rows
        .iter()
        .map(|r| EnvelopeRow {
            incidence_deg: deg_out(r.incidence),
            normal_energy_fraction: r.worst(),
            plus: path_report(&chain, &r.plus),
            minus: path_report(&chain, &r.minus),
        })
        .collect();

    let optimised = match (&req.optimise, study.no_optimise) {
        (Some(o), false) => {
            let mut free = Vec::new();
            for (name, [lo, hi]) in &o.bounds_deg {
                let i = chain.index_of(name).ok_or_else(|| {
                    message(format!(
                        "optimise.bounds_deg: `{name}` is not a plate of the chain"
                    ))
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

    let out = &study.out_dir;
    let chain_path = out.join(format!("{}-chain.json", chain.name));
    crate::write_json(&chain_path, &chain.to_file())?;
    let mut files = vec![chain_path.display().to_string()];
    let opt_report = match &optimised {
        Some(o) => {
            let p = out.join(format!("{}-optimised-chain.json", chain.name));
            crate::write_json(&p, &o.chain.to_file())?;
            files.push(p.display().to_string());
            Some(OptimisedReport {
                worst_normal_energy_fraction_before: o.worst_before,
                worst_normal_energy_fraction_after: o.worst_after,
                evaluations: o.evaluations,
                inclinations_deg: o
                    .chain
                    .plates
                    .iter()
                    .map(|p| (p.name.clone(), to_deg(p.inclination)))
                    .collect(),
                history: o
                    .history
                    .iter()
                    .map(|&(e, v)| OptimiserStep {
                        evaluations: e,
                        worst_normal_energy_fraction: v,
                    })
                    .collect(),
            })
        }
        None => None,
    };
    if !study.no_plots {
        for ext in ["png", "svg"] {
            let p = out.join(format!("trajectory-angles.{ext}"));
            figures::write_line_chart(
                &figures::angle_chart(
                    set,
                    chain.projectile.velocity,
                    c,
                    &def,
                    &[0.1, 0.2, 0.3, 0.5],
                )?,
                &p,
            )?;
            files.push(p.display().to_string());
            let p = out.join(format!("envelope.{ext}"));
            figures::write_line_chart(
                &figures::envelope_chart(&chain, &env, optimised.as_ref(), model, &env_angles)?,
                &p,
            )?;
            files.push(p.display().to_string());
        }
    }
    let report = DesignReport {
        name: chain.name.clone(),
        velocity_km_s: to_km_s(chain.projectile.velocity),
        projectile_diameter_mm: to_mm(chain.projectile.diameter),
        sound_speed_km_s: to_km_s(c),
        sound_speed_definition: def,
        coefficients: set.name.clone(),
        inferred_thicknesses: inferred,
        chain: chain.to_file(),
        normal_incidence_path: path_report(&chain, &normal),
        oblique_targets,
        envelope: env_rows,
        envelope_worst: EnvelopeWorst {
            incidence_deg: deg_out(wi),
            normal_energy_fraction: wv,
        },
        optimised: opt_report,
        files,
    };
    let report_path = out.join("design-report.json");
    crate::write_json(&report_path, &report)?;
    Ok(DesignOutcome {
        report,
        report_path,
        chain,
        optimised_chain: optimised.map(|o| o.chain),
        envelope_span_deg: (
            to_deg(env_angles[0]),
            to_deg(*env_angles.last().unwrap_or(&0.0)),
        ),
    })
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

fn json_text(v: Option<Real>) -> String {
    serde_json::to_string(&v).unwrap_or_default()
}

impl DesignOutcome {
    /// The text form.
    pub fn text(&self) -> String {
        let r = &self.report;
        let chain = &self.chain;
        let mut s = format!(
            "design `{}`: {:.2} km/s, d = {:.2} mm, C = {:.3} km/s ({}), coefficients `{}`\n",
            r.name,
            r.velocity_km_s,
            r.projectile_diameter_mm,
            r.sound_speed_km_s,
            r.sound_speed_definition,
            r.coefficients
        );
        if let Some(v) = &r.inferred_thicknesses {
            s += &format!(
                "inferred thicknesses (mm): inclined {:.3}, side {}, bumper {}\n",
                v.inclined_thickness_mm,
                json_text(v.fixed_plate_thickness_mm),
                json_text(v.bumper_thickness_mm)
            );
        }
        s += &chain_table(chain);
        let n = &r.normal_incidence_path;
        s += &format!(
            "normal incidence: impact angles (deg) {}; final deflection {:.2} deg\n",
            n.plates
                .iter()
                .zip(&n.impact_angles_deg)
                .map(|(p, a)| format!("{p}={a:.1}"))
                .collect::<Vec<_>>()
                .join(", "),
            n.final_deflection_deg
        );
        for o in &r.oblique_targets {
            s += &format!(
                "incidence {:>6.1} deg: impact on {} {:.1} deg (wanted {:.1})\n",
                o.incidence_deg,
                o.plate,
                o.impact_angle_deg.unwrap_or(Real::NAN),
                o.wanted_impact_angle_deg
            );
        }
        s += &format!(
            "envelope {:.0}-{:.0} deg: worst rear-wall normal energy fraction {:.4} at {:.1} deg\n",
            self.envelope_span_deg.0,
            self.envelope_span_deg.1,
            r.envelope_worst.normal_energy_fraction,
            r.envelope_worst.incidence_deg
        );
        if let (Some(o), Some(ch)) = (&r.optimised, &self.optimised_chain) {
            s += &format!(
                "optimiser: worst case {:.4} -> {:.4} in {} evaluations\n",
                o.worst_normal_energy_fraction_before,
                o.worst_normal_energy_fraction_after,
                o.evaluations
            );
            s += &chain_table(ch);
        }
        s += &format!(
            "wrote {} and {}\n",
            r.files.join(", "),
            self.report_path.display()
        );
        s
    }
}
