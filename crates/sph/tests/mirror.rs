//! Symmetry planes (`Options::mirror`): a half (2-D) or quarter (3-D) model of a symmetric impact
//! follows the full model particle by particle, and a mirror the scene cannot have is refused.

use ricochet_materials::MaterialLibrary;
use ricochet_sph::{
    ArtificialStress, BodyId, MaterialId, MaterialModel, Options, ParticleInit, Particles,
    Simulation, SphMaterial,
};

const DX: f64 = 0.5e-3;
const SPEED: f64 = 3000.0;
/// A fixed step below the Courant limit (about 25 ns), so both runs go in lock step.
const DT: f64 = 1e-8;
const STEPS: usize = 150;

/// Cell centres (i + 1/2) dx in [-half, half): symmetric about 0, none on it.
fn centres(half: f64) -> Vec<f64> {
    let n = (half / DX).round() as i64;
    (-n..n).map(|i| (i as f64 + 0.5) * DX).collect()
}

/// An Al 2017-T4 ball (radius 5 dx) at 3 km/s onto an Al 6061-T6 plate 3 dx thick, along the
/// last axis, elastic-plastic with damage: in 2-D a disc on a 16 mm plate, in 3-D a sphere on
/// a 16 mm square. With `mirror`, only the particles with x_k > 0 on the mirrored axes; the
/// points of the full model come back with the index each kept point has in it.
fn impact<const D: usize>(mirror: [bool; 3]) -> (Simulation<D>, Vec<usize>) {
    let lib = MaterialLibrary::embedded().unwrap();
    let model = MaterialModel {
        strength: true,
        damage: true,
        p_min: -1e9,
        density_bounds: (0.02, 4.0),
    };
    let mats: Vec<SphMaterial> = ["al2017-t4", "al6061-t6"]
        .iter()
        .map(|k| SphMaterial::from_record(*k, lib.get(k).unwrap(), model))
        .collect();
    let radius = 5.0 * DX;
    let mut pts: Vec<([f64; D], usize)> = Vec::new();
    let lateral = centres(8e-3);
    let ball = centres(radius);
    let mut push_grid =
        |axis: &[f64], last: &[f64], body: usize, inside: &dyn Fn(&[f64; D]) -> bool| {
            let per = axis.len();
            let count = per.pow(D as u32 - 1) * last.len();
            for flat in 0..count {
                let mut x = [0.0; D];
                let mut rem = flat;
                for c in x.iter_mut().take(D - 1) {
                    *c = axis[rem % per];
                    rem /= per;
                }
                x[D - 1] = last[rem];
                if inside(&x) {
                    pts.push((x, body));
                }
            }
        };
    let plate_z: Vec<f64> = (0..3).map(|k| (k as f64 + 0.5) * DX).collect();
    push_grid(&lateral, &plate_z, 1, &|_| true);
    let cz = -radius - DX;
    let ball_z: Vec<f64> = ball.iter().map(|z| cz + z).collect();
    push_grid(&ball, &ball_z, 0, &|x: &[f64; D]| {
        let mut r2 = (x[D - 1] - cz).powi(2);
        for c in x.iter().take(D - 1) {
            r2 += c * c;
        }
        r2 <= radius * radius
    });
    let mut p = Particles::<D>::default();
    let mut kept = Vec::new();
    for (k, (x, body)) in pts.iter().enumerate() {
        if (0..D).any(|a| mirror[a] && x[a] < 0.0) {
            continue;
        }
        kept.push(k);
        let rho = [
            lib.get("al2017-t4").unwrap().density,
            lib.get("al6061-t6").unwrap().density,
        ][*body];
        let mut v = [0.0; D];
        if *body == 0 {
            v[D - 1] = SPEED;
        }
        p.add(ParticleInit {
            x: *x,
            v,
            mass: rho * DX.powi(D as i32),
            rho,
            e: 0.0,
            h: 1.3 * DX,
            body: BodyId(*body as u16),
            material: MaterialId(*body as u16),
        });
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(DX)),
        dt_max: DT,
        mirror,
        ..Options::default()
    };
    (Simulation::new(p, mats, o).unwrap(), kept)
}

/// Runs the full and the mirrored model in lock step and returns the largest position and
/// velocity differences of the kept particles (over dx and over the impact speed), and the
/// relative difference of the kinetic energy (the mirrored one times `copies`).
fn compare<const D: usize>(mirror: [bool; 3], copies: f64) -> (f64, f64, f64) {
    let (mut full, _) = impact::<D>([false; 3]);
    let (mut part, kept) = impact::<D>(mirror);
    for _ in 0..STEPS {
        full.step().unwrap();
        part.step().unwrap();
    }
    assert_eq!(full.steps, part.steps);
    let (mut dx, mut dv) = (0.0f64, 0.0f64);
    for (i, &k) in kept.iter().enumerate() {
        // Both runs keep the particles in their initial order (no reordering).
        for a in 0..D {
            dx = dx.max((full.particles.x[k][a] - part.particles.x[i][a]).abs() / DX);
            dv = dv.max((full.particles.v[k][a] - part.particles.v[i][a]).abs() / SPEED);
        }
    }
    let (kf, kp) = (full.totals().kinetic, copies * part.totals().kinetic);
    (dx, dv, (kf - kp).abs() / kf)
}

/// Tolerance: the runs differ by the order of their sums only (measured 1-3e-15 after 150 steps,
/// shock and damage included); 1e-9 of the spacing and of the impact speed leaves room for
/// round-off grown on another machine and is far below anything a diagnostic resolves. (A
/// half model cut without the images is off by 5 dx and 0.8 of the speed.)
const TOL: f64 = 1e-9;

/// The mirrored model against the full one, within `TOL`.
fn follows<const D: usize>(mirror: [bool; 3], copies: f64) {
    let (dx, dv, dk) = compare::<D>(mirror, copies);
    eprintln!("{D}-D: dx {dx:e} dv {dv:e} dKE {dk:e}");
    assert!(
        dx < TOL && dv < TOL && dk < TOL,
        "dx {dx:e} dv {dv:e} dKE {dk:e}"
    );
}

#[test]
fn a_half_model_follows_the_full_one_in_2d() {
    follows::<2>([true, false, false], 2.0);
}

#[test]
fn a_quarter_model_follows_the_full_one_in_3d() {
    follows::<3>([true, true, false], 4.0);
}

#[test]
fn a_mirror_the_scene_cannot_have_is_refused() {
    let (sim, _) = impact::<2>([false; 3]);
    let refused = |mirror: [bool; 3], axisymmetric: bool| {
        let o = Options {
            mirror,
            axisymmetric,
            ..Options::default()
        };
        let (p, m) = (sim.particles.clone(), sim.materials.clone());
        Simulation::new(p, m, o).unwrap_err().to_string()
    };
    // Particles on both sides of the plane.
    let e = refused([true, false, false], false);
    assert!(e.contains(".x[0]") && e.contains("[0, inf)"), "{e}");
    // A plane beyond the dimension.
    let e = refused([false, false, true], false);
    assert!(e.contains("options.mirror[2]"), "{e}");
    // The r-z axis is already a mirror.
    let e = refused([true, false, false], true);
    assert!(e.contains("options.mirror[0]"), "{e}");
}
