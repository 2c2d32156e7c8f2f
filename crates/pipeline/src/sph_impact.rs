//! `sph-impact`: a 1-D flyer-plate impact built from its flags, run with frames, history,
//! checkpoints and the summary. The progress display and the stop flag belong to the caller.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use ricochet_materials::MaterialLibrary;
use ricochet_sph::output::read_checkpoint;
pub use ricochet_sph::run::Summary;
use ricochet_sph::run::{run, RunControl};
use ricochet_sph::setup::{BodyFill, BodyId, MaterialId, MaterialModel};
use ricochet_sph::{Options, Particles, Simulation, SphMaterial};
use ricochet_units::{km_s, mm, mpa, us, Real};
use serde::{Deserialize, Serialize};

use crate::error::{message, Context, Result};
use crate::inputs::positive;

/// The flyer-plate impact, in the engineer's units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ImpactStudy {
    pub flyer_material: String,
    pub target_material: String,
    pub flyer_thickness_mm: Real,
    pub target_thickness_mm: Real,
    pub velocity_km_s: Real,
    /// Particles per mm.
    pub resolution_per_mm: Real,
    pub end_us: Real,
    /// 0: no frames.
    pub frame_interval_us: Real,
    pub strength: bool,
    /// Tension cut-off (MPa, <= 0); `None` for none.
    pub spall_mpa: Option<Real>,
    pub restart: Option<PathBuf>,
    pub out_dir: PathBuf,
}

impl ImpactStudy {
    /// The initial state (or the checkpoint's, with `restart`).
    pub fn simulation(&self) -> Result<Simulation<1>> {
        let a = self;
        positive("--flyer-thickness", a.flyer_thickness_mm, "mm")?;
        positive("--target-thickness", a.target_thickness_mm, "mm")?;
        positive("--velocity", a.velocity_km_s, "km/s")?;
        positive("--end", a.end_us, "us")?;
        if !(a.resolution_per_mm.is_finite() && (1.0..=2000.0).contains(&a.resolution_per_mm)) {
            return Err(message(format!(
                "--resolution = {} per mm is outside the allowed range [1, 2000] per mm",
                a.resolution_per_mm
            )));
        }
        if !(a.frame_interval_us.is_finite() && a.frame_interval_us >= 0.0) {
            return Err(message(format!(
                "--frame-interval = {} us is outside the allowed range [0, inf) us",
                a.frame_interval_us
            )));
        }
        let p_min = match a.spall_mpa {
            Some(v) if !(v.is_finite() && v <= 0.0) => {
                return Err(message(format!(
                    "--spall-mpa = {v} MPa is outside the allowed range (-inf, 0] MPa"
                )))
            }
            Some(v) => mpa(v),
            None => Real::NEG_INFINITY,
        };
        let lib = MaterialLibrary::embedded()?;
        let model = MaterialModel {
            strength: a.strength,
            damage: a.strength,
            p_min,
            ..MaterialModel::default()
        };
        let flyer = lib.get(&a.flyer_material).context("--flyer-material")?;
        let target = lib.get(&a.target_material).context("--target-material")?;
        let mats = vec![
            SphMaterial::from_record("flyer", flyer, model),
            SphMaterial::from_record("target", target, model),
        ];
        let dx = mm(1.0 / a.resolution_per_mm);
        let (nf, nt) = (
            (a.flyer_thickness_mm * a.resolution_per_mm)
                .round()
                .max(1.0) as usize,
            (a.target_thickness_mm * a.resolution_per_mm)
                .round()
                .max(1.0) as usize,
        );
        let mut p = Particles::<1>::default();
        let fill = |body: u16, density: Real, v: Real| BodyFill {
            body: BodyId(body),
            material: MaterialId(body),
            density,
            velocity: [v],
            spacing: dx,
            h_factor: 2.0,
            e: 0.0,
        };
        // The flyer ends at x = 0 where the target begins.
        p.fill(
            (0..nf).map(|i| [-(nf as Real) * dx + (i as Real + 0.5) * dx]),
            &fill(0, flyer.density, km_s(a.velocity_km_s)),
        );
        p.fill(
            (0..nt).map(|i| [(i as Real + 0.5) * dx]),
            &fill(1, target.density, 0.0),
        );
        let mut sim = Simulation::new(p, mats, Options::default())?;
        if let Some(file) = &a.restart {
            read_checkpoint(&mut sim, file).context(format!("--restart {}", file.display()))?;
        }
        Ok(sim)
    }
}

/// Runs the impact; `stop` ends it after the current step with a checkpoint and the summary,
/// `progress` is called after every step with (time, end time, steps).
pub fn run_impact<'a>(
    a: &'a ImpactStudy,
    stop: Option<&'a AtomicBool>,
    progress: Option<&'a mut dyn FnMut(Real, Real, u64)>,
) -> Result<Summary> {
    let mut sim = a.simulation()?;
    Ok(run(
        &mut sim,
        RunControl {
            t_end: us(a.end_us),
            out_dir: Some(&a.out_dir),
            frame_interval: (a.frame_interval_us > 0.0).then(|| us(a.frame_interval_us)),
            history_interval: 0.0,
            checkpoint_interval: Some(us(a.end_us) / 10.0),
            stop,
            progress,
        },
    )?)
}

pub use ricochet_sph::run::StopReason;
