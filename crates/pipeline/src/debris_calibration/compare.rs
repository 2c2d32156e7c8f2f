//! `ricochet sph calibrate --compare`: the ray tracer's rear-wall energy against SPH's on the
//! paper lattice, with the plug model and with the calibrated one. Each (angle, offset) is one
//! SPH lattice check (kept and resumable) and two traces of the same shot; SPH's number is the
//! energy the rear wall's material took up (`rear_wall.absorbed_energy_j`: its kinetic plus
//! internal energy gained) over the projectile's kinetic energy, the trace's the energy its rays
//! bring to the wall (`energy_budget.rear_wall_fraction`) and its part along the wall's normal
//! (`rear_wall.normal_energy_fraction`, the trace's verdict measure).

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use ricochet_units::Real;
use serde::Serialize;

use crate::error::{message, Result};
use crate::scene::{Dimension, LatticeCells};
use crate::sph_check::LatticeShot;
use crate::sph_runs::run_kept;
use crate::trace::{run_trace, DebrisModelName, Physics, TraceLimits, TraceStudy};

/// The paper lattice's shots the comparison runs by default: 0-60 deg in tens at the impact
/// point and at the paper's two offsets (Fig. 28), 21 SPH runs.
pub const ANGLES_DEG: [Real; 7] = [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 60.0];
pub const OFFSETS_MM: [Real; 3] = [0.0, 12.5, 22.0];

/// What the comparison runs.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonStudy {
    /// Every angle at every offset, unless `shots` names the pairs.
    pub angles_deg: Vec<Real>,
    pub offsets_mm: Vec<Real>,
    /// (angle deg, offset mm) pairs instead of the grid (the 3-D set is a few shots).
    pub shots: Option<Vec<(Real, Real)>>,
    /// The paper's 0-deg shot: 5.02 mm at 6.23 km/s.
    pub velocity_km_s: Real,
    pub diameter_mm: Real,
    /// 2-D plane strain by default (the 3-D set is a working day on 2 cores).
    pub dimension: Dimension,
    /// `None`: the lattice check's default.
    pub particle_spacing_mm: Option<Real>,
    /// `None`: the lattice check's 30 us.
    pub end_time_us: Option<Real>,
}

impl Default for ComparisonStudy {
    fn default() -> Self {
        Self {
            angles_deg: ANGLES_DEG.to_vec(),
            offsets_mm: OFFSETS_MM.to_vec(),
            shots: None,
            velocity_km_s: 6.23,
            diameter_mm: 5.02,
            dimension: Dimension::Plane,
            particle_spacing_mm: None,
            end_time_us: None,
        }
    }
}

/// One shot: SPH's and each model's rear-wall energy (fractions of the projectile's).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonRow {
    pub angle_deg: Real,
    pub offset_mm: Real,
    pub sph_verdict: String,
    pub sph_rear_wall_fraction: Real,
    pub plug_rear_wall_fraction: Real,
    pub plug_rear_wall_normal_fraction: Real,
    pub calibrated_rear_wall_fraction: Real,
    pub calibrated_rear_wall_normal_fraction: Real,
    pub sph_wall_time_s: Real,
    pub run: String,
}

/// How one model's numbers follow SPH's over the rows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Agreement {
    pub model: &'static str,
    /// Pearson's correlation with SPH over the rows, of the trace's rear-wall energy and of
    /// its normal part (NaN when either has no spread).
    pub correlation: Real,
    pub normal_correlation: Real,
    /// Mean |trace - SPH| (fraction of the projectile's energy).
    pub mean_absolute_error: Real,
    pub normal_mean_absolute_error: Real,
}

/// The comparison's report (`trace-against-sph.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ComparisonReport {
    pub dimension: &'static str,
    pub rows: Vec<ComparisonRow>,
    pub agreement: Vec<Agreement>,
    pub figure: PathBuf,
}

/// Pearson's correlation of two equal-length lists.
pub fn correlation(a: &[Real], b: &[Real]) -> Real {
    let n = a.len().min(b.len()) as Real;
    if n < 2.0 {
        return Real::NAN;
    }
    let (ma, mb) = (a.iter().sum::<Real>() / n, b.iter().sum::<Real>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma) * (x - ma);
        sbb += (y - mb) * (y - mb);
    }
    if saa == 0.0 || sbb == 0.0 {
        return Real::NAN;
    }
    sab / (saa * sbb).sqrt()
}

fn mean_abs(a: &[Real], b: &[Real]) -> Real {
    a.iter().zip(b).map(|(x, y)| (x - y).abs()).sum::<Real>() / a.len().max(1) as Real
}

impl ComparisonStudy {
    /// The (angle, offset) pairs run.
    pub fn pairs(&self) -> Vec<(Real, Real)> {
        match &self.shots {
            Some(s) => s.clone(),
            None => self
                .offsets_mm
                .iter()
                .flat_map(|&o| self.angles_deg.iter().map(move |&a| (a, o)))
                .collect(),
        }
    }

    pub fn check(&self) -> Result<()> {
        let flag = if self.shots.is_some() {
            ("--compare-shots", "--compare-shots")
        } else {
            ("--compare-angles", "--compare-offsets")
        };
        let pairs = self.pairs();
        if pairs.is_empty() {
            return Err(message(format!("{}: give at least one shot", flag.0)));
        }
        for (a, o) in pairs {
            if !(0.0..=80.0).contains(&a) {
                return Err(message(format!(
                    "{}: {a} deg is outside 0 to 80 deg",
                    flag.0
                )));
            }
            if !(0.0..=37.0).contains(&o) {
                return Err(message(format!(
                    "{}: {o} mm is outside 0 to 37 mm (half the paper lattice's cell)",
                    flag.1
                )));
            }
        }
        Ok(())
    }

    fn trace(&self, angle: Real, offset: Real, model: DebrisModelName) -> Result<(Real, Real)> {
        let study = TraceStudy {
            lattice_name: "zheng2025".into(),
            lattice: crate::inputs::lattice_file("zheng2025")?,
            angle_deg: angle,
            azimuth_deg: 0.0,
            offset_mm: offset,
            offset_y_mm: 0.0,
            physics: Physics {
                velocity_km_s: self.velocity_km_s,
                diameter_mm: self.diameter_mm,
                debris_model: model,
                ..Physics::default()
            },
            svg: None,
            png: None,
            limits: TraceLimits::default(),
        };
        let r = run_trace(&study)?.report;
        Ok((
            r.energy_budget.rear_wall_fraction,
            r.rear_wall.normal_energy_fraction,
        ))
    }
}

/// Runs the SPH checks into `out/runs/` (kept), traces each shot with both models and writes
/// `out/trace-against-sph.json` and its figure.
pub fn compare(
    study: &ComparisonStudy,
    out: &Path,
    stop: Option<&AtomicBool>,
    progress: &mut dyn FnMut(&str, usize, usize),
) -> Result<ComparisonReport> {
    study.check()?;
    let mut rows = Vec::new();
    let pairs = study.pairs();
    let n = pairs.len();
    for (angle, offset) in pairs {
        let name = format!("a{angle}-o{offset}-{}", study.dimension.name());
        progress(&name, rows.len(), n);
        let shot = LatticeShot {
            lattice: "zheng2025".into(),
            angle_deg: angle,
            velocity_km_s: study.velocity_km_s,
            diameter_mm: study.diameter_mm,
            offset_mm: offset,
            projectile_material: "al6061-paper".into(),
            dimension: study.dimension,
            particle_spacing_mm: study.particle_spacing_mm,
            end_time_us: study.end_time_us,
            cells: LatticeCells::One,
            allow_thin: study.dimension == Dimension::Three,
        };
        let (r, _) = run_kept(&out.join("runs").join(&name), &shot.scene()?, stop)?;
        match r["stop_reason"].as_str() {
            Some("interrupted") => return Err(message(format!("interrupted in {name}"))),
            Some("failed") => {
                return Err(message(format!(
                    "{name} failed: {}",
                    r["error"].as_str().unwrap_or("no reason recorded")
                )))
            }
            _ => {}
        }
        let k0 = r["initial_kinetic_energy_j"].as_f64().unwrap_or(0.0);
        let wall = &r["rear_wall"];
        let absorbed = wall["absorbed_energy_j"].as_f64().unwrap_or(0.0);
        let plug = study.trace(angle, offset, DebrisModelName::Plug)?;
        let cal = study.trace(angle, offset, DebrisModelName::Calibrated)?;
        rows.push(ComparisonRow {
            angle_deg: angle,
            offset_mm: offset,
            sph_verdict: r["verdict"].as_str().unwrap_or("none").into(),
            sph_rear_wall_fraction: absorbed / k0.max(Real::MIN_POSITIVE),
            plug_rear_wall_fraction: plug.0,
            plug_rear_wall_normal_fraction: plug.1,
            calibrated_rear_wall_fraction: cal.0,
            calibrated_rear_wall_normal_fraction: cal.1,
            sph_wall_time_s: r["wall_time_s"].as_f64().unwrap_or(Real::NAN),
            run: name,
        });
    }
    let col = |f: fn(&ComparisonRow) -> Real| rows.iter().map(f).collect::<Vec<_>>();
    let sph = col(|r| r.sph_rear_wall_fraction);
    let agree = |model, t: Vec<Real>, tn: Vec<Real>| Agreement {
        model,
        correlation: correlation(&t, &sph),
        normal_correlation: correlation(&tn, &sph),
        mean_absolute_error: mean_abs(&t, &sph),
        normal_mean_absolute_error: mean_abs(&tn, &sph),
    };
    let agreement = vec![
        agree(
            "plug",
            col(|r| r.plug_rear_wall_fraction),
            col(|r| r.plug_rear_wall_normal_fraction),
        ),
        agree(
            "calibrated",
            col(|r| r.calibrated_rear_wall_fraction),
            col(|r| r.calibrated_rear_wall_normal_fraction),
        ),
    ];
    let figure = out.join("trace-against-sph.svg");
    let points = |f: fn(&ComparisonRow) -> (Real, Real)| rows.iter().map(f).collect::<Vec<_>>();
    let chart = crate::figures::trace_against_sph_chart(
        &points(|r| (r.sph_rear_wall_fraction, r.plug_rear_wall_fraction)),
        &points(|r| (r.sph_rear_wall_fraction, r.calibrated_rear_wall_fraction)),
        &format!(
            "rear-wall energy, paper lattice, {} SPH runs ({})",
            rows.len(),
            study.dimension.name()
        ),
    );
    crate::figures::write_line_chart(&chart, &figure)?;
    crate::figures::write_line_chart(&chart, &figure.with_extension("png"))?;
    let report = ComparisonReport {
        dimension: study.dimension.name(),
        rows,
        agreement,
        figure,
    };
    crate::write_json(&out.join("trace-against-sph.json"), &report)?;
    Ok(report)
}

impl ComparisonReport {
    pub fn text(&self) -> String {
        let mut s = format!(
            "trace against SPH on the paper lattice ({} runs, {}): rear-wall energy / projectile's\n(SPH: taken up by the wall; trace: brought to it, and its normal part n)\n\
             {:>5} {:>6} {:>8} | {:>7} | {:>7} {:>7} | {:>7} {:>7}\n",
            self.rows.len(),
            self.dimension,
            "deg",
            "off mm",
            "verdict",
            "SPH",
            "plug",
            "calib",
            "plug n",
            "calib n"
        );
        for r in &self.rows {
            s += &format!(
                "{:>5} {:>6} {:>8} | {:>7.4} | {:>7.4} {:>7.4} | {:>7.4} {:>7.4}\n",
                r.angle_deg,
                r.offset_mm,
                r.sph_verdict,
                r.sph_rear_wall_fraction,
                r.plug_rear_wall_fraction,
                r.calibrated_rear_wall_fraction,
                r.plug_rear_wall_normal_fraction,
                r.calibrated_rear_wall_normal_fraction
            );
        }
        for a in &self.agreement {
            s += &format!(
                "{:>10}: correlation {:.3} (normal {:.3}), mean |trace - SPH| {:.4} (normal {:.4})\n",
                a.model,
                a.correlation,
                a.normal_correlation,
                a.mean_absolute_error,
                a.normal_mean_absolute_error
            );
        }
        s += &format!("figure {}\n", self.figure.display());
        s
    }
}
