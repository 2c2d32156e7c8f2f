//! Axisymmetric (r-z) cases: a flat-ended cylinder on a plate against the planar Hugoniot on
//! the axis, and the 3-D sphere on the sheet run in r-z for the comparison with 3-D.

use super::*;
use std::f64::consts::TAU;

/// Ring particles at r = (i + 1/2) dx, z = z0 + (k + 1/2) dx inside `keep(r, z)`.
fn rings(
    p: &mut Particles<2>,
    al: &ricochet_materials::Material,
    (r_max, z0, z1): (Real, Real, Real),
    dx: Real,
    keep: &dyn Fn(Real, Real) -> bool,
    v: [Real; 2],
    body: u16,
) {
    let (nr, nz) = ((r_max / dx).ceil() as i64, ((z1 - z0) / dx).ceil() as i64);
    for i in 0..nr {
        for k in 0..nz {
            let (r, z) = ((i as Real + 0.5) * dx, z0 + (k as Real + 0.5) * dx);
            if keep(r, z) {
                p.add(ParticleInit {
                    x: [r, z],
                    v,
                    mass: al.density * TAU * r * dx * dx,
                    rho: al.density,
                    e: 0.0,
                    h: 1.3 * dx,
                    body: BodyId(body),
                    material: MaterialId(0),
                });
            }
        }
    }
}

/// An Al 6061-T6 cylinder (radius 4 mm, 3 mm long) at 2 km/s onto a plate (radius 6 mm, 4 mm),
/// hydrodynamics only, r-z at 0.1 mm. Until the release from the cylinder's rim reaches the
/// axis (4 mm at the shocked sound speed, about 0.6 us) the axis is in uniaxial strain, so at
/// 0.3 us the pressure near the interface on the axis must be the planar Hugoniot's
/// rho0 U_s u_p (5 %: the smeared shock and the 2 % of the 1-D plateau). The axis treatment
/// must not disturb it: the particles within two smoothing lengths of the axis against those
/// just outside (3 %). Energy to 1e-3, axial momentum to round-off.
pub fn axi_cylinder_impact() -> Result<Vec<Record>, SphError> {
    let name = "axi_cylinder_impact_2km_s";
    let start = Instant::now();
    let al = material("al6061-t6")?;
    let mat = SphMaterial::from_record(
        "al6061-t6",
        &al,
        MaterialModel {
            density_bounds: (0.2, 3.0),
            ..MaterialModel::default()
        },
    );
    let (dx, v) = (0.1e-3, 2000.0);
    let mut p = Particles::<2>::default();
    rings(
        &mut p,
        &al,
        (4e-3, -3e-3, 0.0),
        dx,
        &|_, _| true,
        [0.0, v],
        0,
    );
    rings(
        &mut p,
        &al,
        (6e-3, 0.0, 4e-3),
        dx,
        &|_, _| true,
        [0.0, 0.0],
        1,
    );
    let o = Options {
        axisymmetric: true,
        ..Options::default()
    };
    let mut s = Simulation::new(p, vec![mat], o)?;
    let before = s.totals();
    s.run_until(0.3e-6)?;
    let wall = start.elapsed().as_secs_f64();
    let (_, _, p_ref, _) = symmetric_impact(al.density, al.eos.c0, al.eos.s, v);
    let pp = &s.particles;
    let band = |lo: Real, hi: Real| {
        median(
            (0..pp.len())
                .filter(|&i| (lo..hi).contains(&pp.x[i][0]) && (pp.x[i][1] - 0.3e-3).abs() < 0.5e-3)
                .map(|i| s.p[i])
                .collect(),
        )
    };
    let (axis, near) = (band(0.0, 2.6 * dx), band(2.6 * dx, 1.5e-3));
    let n = pp.len();
    let mut r = vec![
        record(
            name,
            "axis_pressure_gpa",
            near / 1e9,
            p_ref / 1e9,
            0.05,
            true,
            n,
            wall,
        ),
        record(
            name,
            "on_axis_over_off_axis_pressure",
            axis / near,
            1.0,
            0.03,
            false,
            n,
            wall,
        ),
    ];
    // Radial momentum is not a conserved quantity of rings: only the axial one is checked.
    let after = s.totals();
    r.push(record(
        name,
        "axial momentum drift / scale",
        (after.momentum[1] - before.momentum[1]).abs() / before.momentum[1],
        0.0,
        1e-12,
        false,
        n,
        wall,
    ));
    r.push(record(
        name,
        "energy drift (relative)",
        (after.energy() - before.energy()) / before.energy(),
        0.0,
        1e-3,
        false,
        n,
        wall,
    ));
    Ok(r)
}

/// The sphere on the sheet of [`super::sphere_on_plate`] in r-z: 5 mm Al 6061-T6 sphere at
/// 6.7 km/s onto a 1 mm sheet of radius 10 mm, strength, damage and artificial stress, 4 us.
pub fn sphere_on_plate_axi_setup(dx: Real) -> Result<Simulation<2>, SphError> {
    let (al, mat) = impact::sphere_material()?;
    let (d, t) = (5e-3, impact::SHEET);
    let mut p = Particles::<2>::default();
    rings(
        &mut p,
        &al,
        (10e-3, 0.0, t),
        dx,
        &|_, _| true,
        [0.0, 0.0],
        1,
    );
    // As in 3-D: the sphere one spacing above the sheet, its points on the grid centre + k dx
    // in z (and at the ring radii in r).
    let zc = -0.5 * d - dx;
    let nz = (0.5 * d / dx).ceil() as i64;
    let nr = (0.5 * d / dx).ceil() as i64;
    for i in 0..nr {
        for k in -nz..=nz {
            let (r, z) = ((i as Real + 0.5) * dx, zc + k as Real * dx);
            if r * r + (z - zc) * (z - zc) <= 0.25 * d * d {
                p.add(ParticleInit {
                    x: [r, z],
                    v: [0.0, impact::SPHERE_SPEED],
                    mass: al.density * TAU * r * dx * dx,
                    rho: al.density,
                    e: 0.0,
                    h: 1.3 * dx,
                    body: BodyId(0),
                    material: MaterialId(0),
                });
            }
        }
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(dx)),
        axisymmetric: true,
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o)
}

/// What the 3-D and r-z sphere-on-sheet runs are compared by: the debris cloud's leading edge
/// (99th percentile of the axial speed behind the sheet) over V, and the hole diameter in the
/// sheet (m): twice the smallest distance from the axis of a sheet particle still in the
/// sheet's slab (within one spacing of it) and not fully damaged.
pub fn sphere_measures<const D: usize>(s: &Simulation<D>, dx: Real) -> (Real, Real) {
    let pp = &s.particles;
    let t = impact::SHEET;
    let axial = D - 1;
    let radial = |x: &[Real; D]| (0..axial).map(|k| x[k] * x[k]).sum::<Real>().sqrt();
    let mut behind: Vec<Real> = (0..pp.len())
        .filter(|&i| pp.x[i][axial] > t)
        .map(|i| pp.v[i][axial])
        .collect();
    behind.sort_by(Real::total_cmp);
    let leading = if behind.is_empty() {
        Real::NAN
    } else {
        behind[((behind.len() - 1) as Real * 0.99) as usize] / impact::SPHERE_SPEED
    };
    let hole = (0..pp.len())
        .filter(|&i| {
            pp.body[i] == 1 && pp.damage[i] < 1.0 && (-dx..t + dx).contains(&pp.x[i][axial])
        })
        .map(|i| radial(&pp.x[i]))
        .fold(Real::INFINITY, Real::min);
    (leading, 2.0 * hole)
}
