//! `ricochet sph calibrate`: the ray tracer's debris model from SPH. A sphere on a single plate
//! over a grid of incidence, plate thickness over diameter and speed (the shots a lattice's
//! plates see: the projectile's speed at the bumper, the slowed debris behind it), each run kept
//! and resumable; each run's `bumper_split` (`ricochet_scene::debris::BumperSplit`) becomes a
//! point of the calibration table (`ricochet_raytrace::CalibrationTable`), written as
//! `debris-calibration.json` with the command that made it. The project's table is
//! `data/debris-calibration.json` (docs/ray-tracing.md, "The calibrated debris model").

pub mod compare;

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ricochet_raytrace::{CalibrationPoint, CalibrationTable, Provenance, CALIBRATION_FORMAT};
use ricochet_units::Real;
use serde::Serialize;

use crate::error::{message, Result};
use crate::scene::Dimension;
use crate::sph_runs::run_kept;

/// The default grid: incidence 0-75 deg in 15s (the paper's Fig. 3 and its regimes), the
/// lattice's plates (0.19 for the 0.958 mm bumper, 0.25 for the 1.256 mm plates on the paper's
/// 5.02 mm sphere) inside 0.15-0.4 and, up to 2, the thicker plates a spread debris cloud meets
/// (the trace takes a cloud as the sphere of its areal density: docs/ray-tracing.md), and the
/// speeds from the debris behind the bumper (about 3 km/s) to the projectile's (6.5).
pub const ANGLES_DEG: [Real; 6] = [0.0, 15.0, 30.0, 45.0, 60.0, 75.0];
pub const THICKNESS_RATIOS: [Real; 6] = [0.15, 0.25, 0.4, 0.7, 1.2, 2.0];
pub const VELOCITIES_KM_S: [Real; 3] = [3.0, 4.5, 6.5];

/// What `sph calibrate` runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationStudy {
    pub angles_deg: Vec<Real>,
    pub thickness_ratios: Vec<Real>,
    pub velocities_km_s: Vec<Real>,
    pub dimension: Dimension,
    pub plate_material: String,
    pub projectile_material: String,
    pub diameter_mm: Real,
    /// Particles through the plate (3: the thin-plate rule's least).
    pub particles_through_plate: Real,
}

impl Default for CalibrationStudy {
    fn default() -> Self {
        Self {
            angles_deg: ANGLES_DEG.to_vec(),
            thickness_ratios: THICKNESS_RATIOS.to_vec(),
            velocities_km_s: VELOCITIES_KM_S.to_vec(),
            dimension: Dimension::Three,
            plate_material: "alsi10mg-slm".into(),
            projectile_material: "al6061-t6".into(),
            diameter_mm: 5.0,
            particles_through_plate: 3.0,
        }
    }
}

fn refuse(flag: &str, v: Real, allowed: &str) -> crate::error::PipelineError {
    message(format!("--{flag} = {v} is outside {allowed}"))
}

impl CalibrationStudy {
    /// Every value in its range, each axis strictly increasing (the table's grid).
    pub fn check(&self) -> Result<()> {
        for (flag, axis, lo, hi, unit) in [
            ("angles", &self.angles_deg, 0.0, 85.0, "deg"),
            ("thickness-ratios", &self.thickness_ratios, 0.05, 2.0, ""),
            ("velocities", &self.velocities_km_s, 0.5, 15.0, "km/s"),
        ] {
            if axis.is_empty() {
                return Err(message(format!("--{flag}: give at least one value")));
            }
            if let Some(&v) = axis.iter().find(|v| !(lo..=hi).contains(*v)) {
                return Err(refuse(flag, v, &format!("{lo} to {hi} {unit}")));
            }
            if axis.windows(2).any(|w| w[1] <= w[0]) {
                return Err(message(format!(
                    "--{flag}: {axis:?} must be strictly increasing (the table's grid)"
                )));
            }
        }
        if !(0.5..=50.0).contains(&self.diameter_mm) {
            return Err(refuse("diameter", self.diameter_mm, "0.5 to 50 mm"));
        }
        if !(3.0..=12.0).contains(&self.particles_through_plate) {
            return Err(refuse(
                "particles-through-plate",
                self.particles_through_plate,
                "3 to 12",
            ));
        }
        match self.dimension {
            Dimension::Axi if self.angles_deg.iter().any(|a| *a != 0.0) => Err(message(
                "--dim axi: an r-z run is at 0 deg only; give --angles 0 or --dim 3d",
            )),
            _ => Ok(()),
        }
    }

    /// The grid's runs: (folder name, angle, t/d, speed).
    pub fn runs(&self) -> Vec<(String, Real, Real, Real)> {
        let mut out = Vec::new();
        for &a in &self.angles_deg {
            for &td in &self.thickness_ratios {
                for &v in &self.velocities_km_s {
                    out.push((
                        format!("a{a}-td{td}-v{v}-{}", self.dimension.name()),
                        a,
                        td,
                        v,
                    ));
                }
            }
        }
        out
    }

    /// The single-plate shot of one grid point.
    pub fn shot(&self, angle: Real, td: Real, v: Real) -> ricochet_scene::shots::PlateShot {
        let t = td * self.diameter_mm;
        ricochet_scene::shots::PlateShot {
            plate_thickness_mm: t,
            plate_material: self.plate_material.clone(),
            projectile_material: self.projectile_material.clone(),
            diameter_mm: self.diameter_mm,
            velocity_km_s: v,
            angle_deg: angle,
            dimension: self.dimension,
            // Through the plate as asked, and never coarser than the projectile's least
            // resolution (`PROJECTILE_PARTICLES`): a thick plate is not three coarse particles.
            particle_spacing_mm: Some(
                ((t / self.particles_through_plate).min(self.diameter_mm / 6.0) * 1e4).floor()
                    / 1e4,
            ),
            end_time_us: None,
            allow_thin: false,
        }
    }

    /// The command that runs this study into `out`.
    pub fn command(&self, out: &Path) -> String {
        let list = |v: &[Real]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        format!(
            "ricochet sph calibrate --angles {} --thickness-ratios {} --velocities {} --dim {} \
             --plate-material {} --projectile-material {} --diameter {} \
             --particles-through-plate {} --out {}",
            list(&self.angles_deg),
            list(&self.thickness_ratios),
            list(&self.velocities_km_s),
            self.dimension.name(),
            self.plate_material,
            self.projectile_material,
            self.diameter_mm,
            self.particles_through_plate,
            out.display()
        )
    }
}

/// One run's reading (the table's point and the run's cost).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationRun {
    pub point: CalibrationPoint,
    pub particles: u64,
    pub wall_time_s: Real,
    pub kept: bool,
}

/// The calibration's report: the table and the runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CalibrationReport {
    pub table: CalibrationTable,
    pub runs: Vec<CalibrationRun>,
    /// Where the table was written.
    pub table_file: PathBuf,
    /// The charts against incidence (SVG and PNG each).
    pub figures: Vec<PathBuf>,
}

/// The charts: the ricochet's share of the projectile's mass beside the paper's reading of its
/// Fig. 3 (the trace's old split), and the transmitted and ricochet energy beside the plug
/// model's at each thickness (at the study's speeds the plug model does not change).
fn write_figures(
    study: &CalibrationStudy,
    t: &CalibrationTable,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    use ricochet_schonberg::DebrisSplit;
    let series = |f: fn(&CalibrationPoint) -> Real| {
        let mut s = Vec::new();
        for &td in &t.thickness_over_diameter {
            for &v in &t.speed_km_s {
                let mut pts: Vec<(Real, Real)> = t
                    .points
                    .iter()
                    .filter(|p| p.thickness_over_diameter == td && p.speed_km_s == v)
                    .map(|p| (p.incidence_deg, f(p)))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                s.push((format!("SPH t/d {td}, {v} km/s"), pts));
            }
        }
        s
    };
    let angles: Vec<Real> = (0..=80).map(Real::from).collect();
    let paper = ricochet_schonberg::PiecewiseSplit::paper();
    let reading: Vec<(Real, Real)> = angles
        .iter()
        .map(|&a| (a, paper.split(ricochet_units::deg(a)).ricochet_mass))
        .collect();
    let plug = ricochet_raytrace::PlugModel::default();
    let lib = ricochet_materials::MaterialLibrary::embedded()?;
    let density = |name: &str| -> Result<Real> { Ok(lib.get(name)?.density) };
    let (plate_density, projectile_density) = (
        density(&study.plate_material)?,
        density(&study.projectile_material)?,
    );
    let plug_energy = |td: Real, transmitted: bool| -> Vec<(Real, Real)> {
        angles
            .iter()
            .filter(|&&a| a < 89.0)
            .map(|&a| {
                let regime = ricochet_schonberg::Regime::of(ricochet_units::deg(a));
                let c = ricochet_raytrace::ImpactContext {
                    incidence: ricochet_units::deg(a),
                    regime,
                    speed: 6.5e3,
                    plate_density,
                    plate_thickness: td * study.diameter_mm * 1e-3,
                    crossed_thickness: td * study.diameter_mm * 1e-3,
                    projectile_density,
                    projectile_diameter: study.diameter_mm * 1e-3,
                    ray_mass: 1.0,
                    cloud_diameter: study.diameter_mm * 1e-3,
                };
                let o = ricochet_raytrace::DebrisModel::outcome(&plug, &c);
                let child = if transmitted {
                    o.transmitted
                } else {
                    o.ricochet
                };
                (a, child.map_or(0.0, |c| c.energy_ratio()))
            })
            .collect()
    };
    let mid = t.thickness_over_diameter[t.thickness_over_diameter.len() / 2];
    let charts = [
        (
            "ricochet-mass",
            crate::figures::calibration_chart(
                "projectile mass in the ricochet cloud (single plate, SPH)",
                "ricochet / projectile mass",
                &series(|p| p.ricochet_projectile_mass_fraction),
                &[(
                    "paper's Fig. 3, as read (the plug model's split)".into(),
                    reading,
                )],
            ),
        ),
        (
            "transmitted-energy",
            crate::figures::calibration_chart(
                "kinetic energy behind the plate (single plate, SPH)",
                "transmitted / projectile kinetic energy",
                &series(|p| p.transmitted_energy_fraction),
                &[(format!("plug model, t/d {mid}"), plug_energy(mid, true))],
            ),
        ),
        (
            "ricochet-energy",
            crate::figures::calibration_chart(
                "kinetic energy in front of the plate (single plate, SPH)",
                "ricochet / projectile kinetic energy",
                &series(|p| p.ricochet_energy_fraction),
                &[(format!("plug model, t/d {mid}"), plug_energy(mid, false))],
            ),
        ),
    ];
    let mut files = Vec::new();
    for (name, chart) in charts {
        for ext in ["svg", "png"] {
            let f = out.join(format!("calibration-{name}.{ext}"));
            crate::figures::write_line_chart(&chart, &f)?;
            files.push(f);
        }
    }
    Ok(files)
}

/// A side of a run's `bumper_split`.
struct Side {
    mass: Real,
    energy: Real,
    angle_from_normal: Real,
    projectile: Real,
    spread: Real,
}

fn side(split: &serde_json::Value, name: &str, m0: Real, k0: Real) -> Side {
    let s = &split[name];
    let num = |k: &str| s[k].as_f64().unwrap_or(0.0);
    let pm = num("projectile_mass_g");
    let mass = pm + num("plate_mass_g");
    let angle = s["angle_from_normal_deg"].as_f64().unwrap_or(Real::NAN);
    Side {
        mass: mass / m0,
        energy: num("kinetic_energy_j") / k0,
        angle_from_normal: if mass > 0.0 { angle } else { 0.0 },
        projectile: pm / m0,
        spread: num("spread_half_angle_deg"),
    }
}

/// Runs the grid into `out/runs/` (finished runs kept) and writes `out/debris-calibration.json`.
pub fn run(
    study: &CalibrationStudy,
    out: &Path,
    stop: Option<&AtomicBool>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<CalibrationReport> {
    study.check()?;
    let runs = study.runs();
    let mut done = Vec::new();
    for (k, (name, a, td, v)) in runs.iter().enumerate() {
        progress(name, k, runs.len());
        let scene = study.shot(*a, *td, *v).scene()?;
        let dir = out.join("runs").join(name);
        let (summary, reuse) = run_kept(&dir, &scene, stop)?;
        let reason = summary["stop_reason"].as_str().unwrap_or("");
        if reason == "interrupted" {
            return Err(message(format!("interrupted in run {name}")));
        }
        if reason == "failed" {
            return Err(message(format!(
                "run {name} failed: {}",
                summary["error"].as_str().unwrap_or("no reason recorded")
            )));
        }
        let split = &summary["bumper_split"];
        let m0 = split["projectile_mass_g"].as_f64().unwrap_or(0.0);
        let k0 = split["projectile_kinetic_energy_j"].as_f64().unwrap_or(0.0);
        if !(m0 > 0.0 && k0 > 0.0) {
            return Err(message(format!(
                "run {name}: summary.json has no bumper_split (results version {})",
                summary["results_version"]
            )));
        }
        let t = side(split, "transmitted", m0, k0);
        let r = side(split, "ricochet", m0, k0);
        done.push(CalibrationRun {
            point: CalibrationPoint {
                incidence_deg: *a,
                thickness_over_diameter: *td,
                speed_km_s: *v,
                transmitted_mass_ratio: t.mass,
                transmitted_energy_fraction: t.energy,
                transmitted_angle_deg: t.angle_from_normal,
                transmitted_spread_deg: t.spread,
                ricochet_mass_ratio: r.mass,
                ricochet_energy_fraction: r.energy,
                // From the surface: the momentum points back out of the struck face.
                ricochet_angle_deg: if r.mass > 0.0 {
                    (r.angle_from_normal - 90.0).max(0.0)
                } else {
                    0.0
                },
                ricochet_projectile_mass_fraction: r.projectile.min(1.0),
                ricochet_spread_deg: r.spread,
                run: name.clone(),
            },
            particles: summary["particles"].as_u64().unwrap_or(0),
            wall_time_s: summary["wall_time_s"].as_f64().unwrap_or(Real::NAN),
            kept: reuse.kept(),
        });
    }
    let table = CalibrationTable {
        format: CALIBRATION_FORMAT.into(),
        about: "The ray tracer's debris model calibrated on single-plate SPH shots: per grid \
                point the mass (over the projectile's) and kinetic energy (over its initial) \
                behind the plate's rear face and in front of its struck face at the run's end \
                (docs/ray-tracing.md, \"The calibrated debris model\")."
            .into(),
        provenance: Provenance {
            command: study.command(out),
            results_version: ricochet_scene::RESULTS_VERSION,
            dimension: study.dimension.name().into(),
            plate_material: study.plate_material.clone(),
            projectile_material: study.projectile_material.clone(),
            diameter_mm: study.diameter_mm,
            particles_through_plate: study.particles_through_plate,
            read_at: "the end of the run: contact plus six projectile transits at the impact \
                      speed (ricochet_scene::shots::PlateShot)"
                .into(),
        },
        incidence_deg: study.angles_deg.clone(),
        thickness_over_diameter: study.thickness_ratios.clone(),
        speed_km_s: study.velocities_km_s.clone(),
        points: done.iter().map(|r| r.point.clone()).collect(),
    };
    // The table reads back as the model will read it.
    let text = serde_json::to_string_pretty(&table)?;
    CalibrationTable::parse(&text).map_err(|e| message(format!("the table it wrote: {e}")))?;
    let table_file = out.join("debris-calibration.json");
    ricochet_io::write_atomic(&table_file, format!("{text}\n").as_bytes())?;
    let figures = write_figures(study, &table, out)?;
    Ok(CalibrationReport {
        table,
        runs: done,
        table_file,
        figures,
    })
}

impl CalibrationReport {
    pub fn text(&self) -> String {
        let mut s = format!(
            "debris calibration: {} single-plate runs ({}), table {}\n\
             {:>6} {:>5} {:>5} | {:>7} {:>7} {:>6} | {:>7} {:>7} {:>6} {:>6} | {:>8} {:>6}\n",
            self.runs.len(),
            self.table.provenance.dimension,
            self.table_file.display(),
            "deg",
            "t/d",
            "km/s",
            "T mass",
            "T KE",
            "T deg",
            "R mass",
            "R KE",
            "R deg",
            "R proj",
            "particles",
            "s"
        );
        for r in &self.runs {
            let p = &r.point;
            s += &format!(
                "{:>6} {:>5} {:>5} | {:>7.3} {:>7.3} {:>6.1} | {:>7.3} {:>7.3} {:>6.1} {:>6.3} | {:>8} {:>6.1}{}\n",
                p.incidence_deg,
                p.thickness_over_diameter,
                p.speed_km_s,
                p.transmitted_mass_ratio,
                p.transmitted_energy_fraction,
                p.transmitted_angle_deg,
                p.ricochet_mass_ratio,
                p.ricochet_energy_fraction,
                p.ricochet_angle_deg,
                p.ricochet_projectile_mass_fraction,
                r.particles,
                r.wall_time_s,
                if r.kept { " (kept)" } else { "" }
            );
        }
        s
    }
}
