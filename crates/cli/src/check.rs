//! `design-check`: arguments, stage progress and the exit status (0 pass, 1 fail or a screen
//! flagged that no SPH run judged, 2 bad input).

use std::path::PathBuf;

use anyhow::Result;
use ricochet_pipeline::design::DesignStudy;
use ricochet_pipeline::design_check::{
    run, BlcPlan, Criteria, DesignCheckStudy, Event, SphPlan, Status,
};
use ricochet_pipeline::inputs::{lattice_file, BUILTIN_LATTICE};
use ricochet_pipeline::trace::Physics;
use ricochet_units::Real;

#[derive(clap::Args)]
pub struct DesignCheckArgs {
    /// Lattice JSON; `zheng2025` (the default) selects the embedded paper lattice.
    #[arg(default_value = BUILTIN_LATTICE)]
    lattice: String,
    /// Design request of the lattice's plate chain (default: the paper's, for zheng2025).
    #[arg(long, value_name = "FILE")]
    request: Option<PathBuf>,
    /// Output folder: report.json, report.html, the figures and the finished stages.
    #[arg(long, value_name = "DIR", default_value = "out/design-check")]
    out: PathBuf,
    /// The most of the incident kinetic energy that may reach the rear wall normally
    /// (fraction, worst case over incidence and offset).
    #[arg(long, value_name = "FRACTION", default_value_t = Criteria::default().max_normal_energy_fraction)]
    max_normal_energy: Real,
    /// Projectile speed in km/s.
    #[arg(long, value_name = "KM_S", default_value_t = Physics::default().velocity_km_s)]
    velocity: Real,
    /// Projectile diameter in mm.
    #[arg(long, value_name = "MM", default_value_t = Physics::default().diameter_mm)]
    diameter: Real,
    /// Incidence angles of the 2-D SPH checks in deg, comma-separated (the trace's worst angle
    /// is added).
    #[arg(long, value_name = "DEG,...", value_delimiter = ',', default_values_t = SphPlan::default().angles_deg)]
    sph_angles: Vec<Real>,
    /// Particle spacing of the SPH checks in mm (default: three particles through the thinnest
    /// plate).
    #[arg(long, value_name = "MM")]
    particle_spacing: Option<Real>,
    /// The quick plan (the default): SPH in 2-D at the angles and r-z at 0 deg, 3-D at the ray
    /// trace's worst case (0.75 mm) when the trace flags it, NNO for the ballistic limit; under
    /// 3 minutes on 2 cores.
    #[arg(long, conflicts_with = "full")]
    quick: bool,
    /// The full plan: the quick one plus 3-D SPH at the angles (one cell, 0.75 mm spacing) and
    /// at the trace's worst case at 0.6 mm too,
    /// 2-D at the paper's offsets 12.5 and 22 mm, and the lattice's own SPH ballistic-limit
    /// curve (as --blc); about 35 minutes on 2 cores.
    #[arg(long)]
    full: bool,
    /// Skip the SPH stage (it is then reported as not run).
    #[arg(long)]
    no_sph: bool,
    /// A materials file of the schema of data/materials.json (docs/materials.md), merged over
    /// the embedded materials for every stage: the lattice's plates may name its materials.
    #[arg(long, value_name = "FILE")]
    materials: Option<std::path::PathBuf>,
    /// Also sweep the lattice's own ballistic-limit curve by SPH in the ballistic stage (2-D,
    /// 0 deg; about 9 minutes on 2 cores at 3:8:1; kept in DIR/ballistic/blc/, resumable).
    #[arg(long)]
    blc: bool,
    /// The sweep's velocities (km/s): FROM:TO:STEP or a list.
    #[arg(long = "blc-velocities", value_name = "KM_S", default_value = "3:8:1")]
    blc_velocities: String,
    /// The sweep's tolerance: half-width of each point's final bracket (mm).
    #[arg(long = "blc-tolerance-mm", value_name = "MM", default_value_t = 0.1)]
    blc_tolerance_mm: Real,
    /// A candidate lattice file to judge beside the original (e.g. `ricochet optimise`'s
    /// DIR/best-lattice.json) instead of the ray trace optimiser's.
    #[arg(long, value_name = "FILE")]
    candidate: Option<String>,
    /// Print report.json to standard output.
    #[arg(long)]
    json: bool,
}

pub fn design_check(a: &DesignCheckArgs) -> Result<()> {
    let request = DesignStudy::request_for(&a.lattice, a.request.as_deref())?;
    let study = DesignCheckStudy {
        lattice_name: a.lattice.clone(),
        lattice: lattice_file(&a.lattice)?,
        request,
        criteria: Criteria {
            max_normal_energy_fraction: a.max_normal_energy,
        },
        physics: Physics {
            velocity_km_s: a.velocity,
            diameter_mm: a.diameter,
            material_file: a
                .materials
                .as_deref()
                .map(ricochet_pipeline::inputs::material_file)
                .transpose()?,
            ..Physics::default()
        },
        sph: if a.no_sph {
            SphPlan {
                angles_deg: Vec::new(),
                worst_angle: false,
                axisymmetric: false,
                worst_case_3d_spacings_mm: Vec::new(),
                candidate_angles_deg: Vec::new(),
                comparison_spacing_factors: Vec::new(),
                ..SphPlan::default()
            }
        } else {
            SphPlan {
                angles_deg: a.sph_angles.clone(),
                particle_spacing_mm: a.particle_spacing,
                ..if a.full {
                    SphPlan::full()
                } else {
                    SphPlan::default()
                }
            }
        },
        blc: if a.blc || a.full {
            let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
            Some(BlcPlan {
                velocities_km_s: ricochet_pipeline::inputs::values(
                    "blc-velocities",
                    &a.blc_velocities,
                    "km/s",
                )?,
                tolerance_mm: a.blc_tolerance_mm,
                jobs: cores,
                threads_per_run: 1,
            })
        } else {
            None
        },
        candidate_lattice: a.candidate.as_deref().map(lattice_file).transpose()?,
    };
    let mut at = (0, 0);
    let r = run(&study, &a.out, &mut |e| {
        match e {
        Event::Start { stage, of, name } => {
            at = (stage, of);
            eprintln!("[{stage}/{of}] {name:<10} started");
        }
        Event::Estimate { name, eta_s } => {
            eprintln!(
                "[{}/{}] {name:<10} estimated {}",
                at.0,
                at.1,
                duration(eta_s)
            );
        }
        Event::Step {
            name,
            what,
            done,
            total,
            elapsed_s,
            eta_s,
        } => eprintln!(
            "[{}/{}] {name:<10} {done}{} {what} ({} so far{})",
            at.0,
            at.1,
            total.map_or(String::new(), |t| format!("/{t}")),
            duration(elapsed_s),
            eta_s.map_or(String::new(), |s| format!(", about {} left", duration(s)))
        ),
        Event::Stale {
            stage,
            of,
            name,
            version,
        } => eprintln!(
            "[{stage}/{of}] {name:<10} kept from results version {version}, this build's is {}: run again",
            ricochet_pipeline::scene::RESULTS_VERSION
        ),
        Event::Done {
            stage,
            of,
            name,
            wall_time_s,
            reused,
        } => eprintln!(
            "[{stage}/{of}] {name:<10} {}",
            if reused {
                "kept from an earlier run".to_string()
            } else {
                format!("done in {wall_time_s:.1} s")
            }
        ),
    }
    })?;
    if a.json {
        crate::emit_line(&crate::json(&r)?)?;
    } else {
        let mut s = r.text();
        s += &format!(
            "wrote {} and {}\n",
            a.out.join("report.json").display(),
            a.out.join("report.html").display()
        );
        crate::emit(&s)?;
    }
    if matches!(r.verdict, Status::Fail | Status::Flagged) {
        std::process::exit(1);
    }
    Ok(())
}

/// Seconds as "42 s" or "3 min 05 s".
fn duration(s: Real) -> String {
    let s = s.max(0.0).round() as u64;
    if s < 60 {
        format!("{s} s")
    } else {
        format!("{} min {:02} s", s / 60, s % 60)
    }
}
