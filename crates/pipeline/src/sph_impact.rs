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
    /// Size limits (raised by flags); a run above one is refused before it starts.
    pub limits: RunLimits,
    /// A user's materials file merged over the embedded library (`--materials`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub material_file: Option<crate::scene::MaterialFile>,
}

/// The largest run `sph-impact` starts without being told to (`--max-particles`,
/// `--max-steps`, `--max-frames`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RunLimits {
    pub max_particles: u64,
    pub max_steps: u64,
    pub max_frames: u64,
}

impl Default for RunLimits {
    /// 2 million particles (about 1 GB of state and buffers in 1-D), 10 million steps, 10 000
    /// frames.
    fn default() -> Self {
        Self {
            max_particles: 2_000_000,
            max_steps: 10_000_000,
            max_frames: 10_000,
        }
    }
}

/// What a run will cost, estimated before it starts.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RunEstimate {
    pub particles: Real,
    /// From the CFL limit on the fastest signal (sound speed, viscosity and the impact speed);
    /// the real count is within a factor of about two.
    pub steps: Real,
    pub frames: Real,
    pub memory_bytes: Real,
    /// At 4 million particle steps per second (the 1-D rate on one core of this machine).
    pub seconds: Real,
}

/// The inputs a restart must share with the run that wrote the checkpoint, with their flags.
/// `--end`, `--frame-interval`, `--out-dir` and the limits may change.
const FIXED_ON_RESTART: [(&str, &str); 9] = [
    ("material_file", "--materials"),
    ("flyer_material", "--flyer-material"),
    ("target_material", "--target-material"),
    ("flyer_thickness_mm", "--flyer-thickness"),
    ("target_thickness_mm", "--target-thickness"),
    ("velocity_km_s", "--velocity"),
    ("resolution_per_mm", "--resolution"),
    ("strength", "--strength"),
    ("spall_mpa", "--spall-mpa"),
];

impl ImpactStudy {
    /// The embedded materials with the study's materials file merged over them.
    fn library(&self) -> Result<MaterialLibrary> {
        crate::scene::MaterialFile::library(self.material_file.as_ref()).context("--materials")
    }

    /// The inputs a checkpoint records (JSON of the fields that may not change on a restart).
    fn recorded(&self) -> String {
        let v = serde_json::to_value(self).unwrap_or_default();
        let kept: serde_json::Map<String, serde_json::Value> = FIXED_ON_RESTART
            .iter()
            .filter_map(|(k, _)| v.get(*k).map(|x| (k.to_string(), x.clone())))
            .collect();
        serde_json::Value::Object(kept).to_string()
    }

    /// The particle counts of flyer and target; refuses a body thinner than one spacing.
    fn counts(&self) -> Result<(Real, Real)> {
        let a = self;
        let mut n = [0.0; 2];
        for (k, (flag, t)) in [
            ("--flyer-thickness", a.flyer_thickness_mm),
            ("--target-thickness", a.target_thickness_mm),
        ]
        .into_iter()
        .enumerate()
        {
            n[k] = (t * a.resolution_per_mm).round();
            if n[k] < 1.0 {
                return Err(message(format!(
                    "{flag} = {t} mm is thinner than one particle spacing at --resolution {} per \
                     mm ({} mm); give --resolution {} or more",
                    a.resolution_per_mm,
                    1.0 / a.resolution_per_mm,
                    (1.0 / t).ceil()
                )));
            }
        }
        Ok((n[0], n[1]))
    }

    /// The cost of the run, and a refusal when it is above a limit (naming what it needs).
    pub fn estimate(&self) -> Result<RunEstimate> {
        let a = self;
        let (nf, nt) = self.counts()?;
        let lib = self.library()?;
        let c = [&a.flyer_material, &a.target_material]
            .iter()
            .filter_map(|k| lib.get(k).ok())
            .map(|m| m.sound_speed(ricochet_materials::SoundSpeed::Longitudinal))
            .fold(0.0, Real::max);
        let h = 2.0 * mm(1.0 / a.resolution_per_mm);
        // CFL 0.25 on c + 1.2 (alpha c + beta mu) with mu of the order of the impact speed.
        let dt = 0.25 * h / (2.2 * c + 2.4 * km_s(a.velocity_km_s));
        let remaining = us(a.end_us);
        let e = RunEstimate {
            particles: nf + nt,
            steps: (remaining / dt).ceil(),
            frames: if a.frame_interval_us > 0.0 {
                (a.end_us / a.frame_interval_us).floor() + 1.0
            } else {
                0.0
            },
            memory_bytes: (nf + nt) * 600.0,
            seconds: (nf + nt) * (remaining / dt) / 4e6,
        };
        let l = &a.limits;
        for (what, need, limit, flag) in [
            ("particles", e.particles, l.max_particles, "--max-particles"),
            ("steps", e.steps, l.max_steps, "--max-steps"),
            ("frames", e.frames, l.max_frames, "--max-frames"),
        ] {
            if need.is_nan() || need > limit as Real {
                return Err(message(format!(
                    "this run needs about {need:.3e} {what} (limit {limit}; {:.3e} particles, \
                     {:.3e} steps, {:.3e} frames, {:.1e} bytes, about {:.1e} s): raise {flag} \
                     to run it",
                    e.particles, e.steps, e.frames, e.memory_bytes, e.seconds
                )));
            }
        }
        Ok(e)
    }

    /// The initial state (or the checkpoint's, with `restart`).
    pub fn simulation(&self) -> Result<Simulation<1>> {
        let a = self;
        use crate::inputs::{bounded, MAX_LENGTH_MM, MAX_VELOCITY_KM_S};
        bounded(
            "--flyer-thickness",
            a.flyer_thickness_mm,
            MAX_LENGTH_MM,
            "mm",
        )?;
        bounded(
            "--target-thickness",
            a.target_thickness_mm,
            MAX_LENGTH_MM,
            "mm",
        )?;
        bounded("--velocity", a.velocity_km_s, MAX_VELOCITY_KM_S, "km/s")?;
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
        self.estimate()?;
        let lib = self.library()?;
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
        let h_factor = 2.0;
        let fill = |body: u16, density: Real, v: Real| BodyFill {
            body: BodyId(body),
            material: MaterialId(body),
            density,
            velocity: [v],
            spacing: dx,
            h_factor,
            e: 0.0,
        };
        // The flyer starts just outside the target's kernel support: its front particle 2h
        // from the target's first, so the contact force grows from zero as the kernel's tail
        // enters (the cubic spline and its slope vanish at 2h) instead of acting at full
        // strength at t = 0. Started in contact, the first steps at 11-13 km/s lost 1.1-1.7e-3
        // of the energy (docs/stress.md); the target begins at x = 0 and first contact is at
        // GAP / V.
        let gap = (2.0 * h_factor - 1.0) * dx;
        p.fill(
            (0..nf).map(|i| [-(nf as Real) * dx + (i as Real + 0.5) * dx - gap]),
            &fill(0, flyer.density, km_s(a.velocity_km_s)),
        );
        p.fill(
            (0..nt).map(|i| [(i as Real + 0.5) * dx]),
            &fill(1, target.density, 0.0),
        );
        let mut sim = Simulation::new(p, mats, Options::default())?;
        if let Some(file) = &a.restart {
            let flag = format!("--restart {}", file.display());
            let recorded = read_checkpoint(&mut sim, file).context(&flag)?;
            let then: serde_json::Value = serde_json::from_str(&recorded)
                .map_err(|_| message(format!("{flag}: the checkpoint records no run inputs")))?;
            let now: serde_json::Value = serde_json::from_str(&self.recorded())?;
            for (field, name) in FIXED_ON_RESTART {
                if then.get(field) != now.get(field) {
                    return Err(message(format!(
                        "{flag}: the checkpoint's run had {name} {}, this one has {}; only \
                         --end, --frame-interval, --out-dir and the limits may change on a restart",
                        then.get(field).unwrap_or(&serde_json::Value::Null),
                        now.get(field).unwrap_or(&serde_json::Value::Null)
                    )));
                }
            }
            if sim.time >= us(a.end_us) * (1.0 - 1e-12) {
                return Err(message(format!(
                    "--end = {} us is not after the checkpoint's time {} us: nothing to run \
                     (give a later --end)",
                    a.end_us,
                    sim.time * 1e6
                )));
            }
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
    let inputs = a.recorded();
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
            inputs,
            frame_encoding: Default::default(),
        },
    )?)
}

pub use ricochet_sph::run::StopReason;
