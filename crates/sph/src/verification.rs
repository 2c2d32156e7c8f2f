//! The verification suite as data: each case runs a problem and returns records (name,
//! quantity, measured, reference, tolerance, passed, particles, wall time). The tests assert
//! them; `cargo xtask verify` prints them.

use std::time::Instant;

use ricochet_materials::MaterialLibrary;
use ricochet_units::Real;

use crate::analytic::{noh_planar, symmetric_impact, Riemann};
use crate::{
    ArtificialStress, Eos, Options, Particles, Simulation, SphError, SphMaterial, Strength, Yield,
};

/// One checked number.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    pub name: &'static str,
    pub quantity: &'static str,
    pub measured: Real,
    pub reference: Real,
    /// Allowed |measured - reference|, relative when `relative`.
    pub tolerance: Real,
    pub relative: bool,
    pub passed: bool,
    pub particles: usize,
    pub wall_time_s: Real,
}

#[allow(clippy::too_many_arguments)]
fn record(
    name: &'static str,
    quantity: &'static str,
    measured: Real,
    reference: Real,
    tolerance: Real,
    relative: bool,
    particles: usize,
    wall: Real,
) -> Record {
    let err = if relative {
        (measured - reference).abs() / reference.abs()
    } else {
        (measured - reference).abs()
    };
    Record {
        name,
        quantity,
        measured,
        reference,
        tolerance,
        relative,
        passed: err <= tolerance && measured.is_finite(),
        particles,
        wall_time_s: wall,
    }
}

/// A material of the embedded file, or an error naming it.
fn material(key: &str) -> Result<ricochet_materials::Material, SphError> {
    let lib = MaterialLibrary::embedded()
        .map_err(|e| crate::input("materials", e, "the embedded file"))?;
    lib.get(key)
        .cloned()
        .map_err(|e| crate::input("material", e, "a key of data/materials.json"))
}

fn median(mut v: Vec<Real>) -> Real {
    v.sort_by(|a, b| a.total_cmp(b));
    v.get(v.len() / 2).copied().unwrap_or(Real::NAN)
}

/// Momentum and energy records of a run against its initial totals.
fn conservation<const D: usize>(
    name: &'static str,
    before: crate::Totals<D>,
    s: &Simulation<D>,
    momentum_scale: Real,
    energy_tol: Real,
    wall: Real,
) -> Vec<Record> {
    let after = s.totals();
    let dp: Real = (0..D)
        .map(|k| (after.momentum[k] - before.momentum[k]).powi(2))
        .sum::<Real>()
        .sqrt();
    let n = s.particles.len();
    vec![
        record(
            name,
            "momentum drift / scale",
            dp / momentum_scale,
            0.0,
            1e-12,
            false,
            n,
            wall,
        ),
        record(
            name,
            "energy drift (relative)",
            (after.energy() - before.energy()) / before.energy(),
            0.0,
            energy_tol,
            false,
            n,
            wall,
        ),
    ]
}

/// Sod's initial state: `n` equal-mass particles per unit length on [-0.5, 0.5] at (1, 1), an
/// eighth as many on [0.5, 1.5] at (0.125, 0.1); summation density, adaptive h = 2 (m/rho).
pub fn sod_setup(n: usize) -> Result<Simulation<1>, SphError> {
    let dx = 1.0 / n as Real;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        p.push(
            [-0.5 + (i as Real + 0.5) * dx],
            [0.0],
            dx,
            1.0,
            2.5,
            2.0 * dx,
            0,
            0,
        );
    }
    for j in 0..n / 8 {
        let dxr = 8.0 * dx;
        p.push(
            [0.5 + (j as Real + 0.5) * dxr],
            [0.0],
            dx,
            0.125,
            2.0,
            2.0 * dxr,
            1,
            0,
        );
    }
    let gas = SphMaterial::fluid("gas", Eos::IdealGas { gamma: 1.4 }, (1e-6, 1e6));
    let o = Options {
        adaptive_h: Some(2.0),
        ..Options::default()
    };
    let mut s = Simulation::new(p, vec![gas], o)?;
    s.density_by_summation();
    for i in 0..s.particles.len() {
        let p0 = if s.particles.x[i][0] < 0.5 { 1.0 } else { 0.1 };
        s.particles.e[i] = p0 / (0.4 * s.particles.rho[i]);
    }
    Ok(s)
}

/// Sod with `n` particles per unit length on the left, t = 0.2: p*, u*, shock position.
pub fn sod(n: usize) -> Result<(Vec<Record>, Real), SphError> {
    let start = Instant::now();
    let mut s = sod_setup(n)?;
    let before = s.totals();
    s.run_until(0.2)?;
    let wall = start.elapsed().as_secs_f64();
    let exact = Riemann::sod();
    let pp = &s.particles;
    let pick = |lo: Real, hi: Real, f: &dyn Fn(usize) -> Real| {
        median(
            (0..pp.len())
                .filter(|&i| pp.x[i][0] > lo && pp.x[i][0] < hi)
                .map(f)
                .collect(),
        )
    };
    let p_star = pick(0.52, 0.65, &|i| s.p[i]);
    let u_star = pick(0.52, 0.82, &|i| pp.v[i][0]);
    let (_, rr) = exact.star_densities();
    let mid = 0.5 * (rr + 0.125);
    let mut order: Vec<usize> = (0..pp.len()).collect();
    order.sort_by(|&a, &b| pp.x[a][0].total_cmp(&pp.x[b][0]));
    let mut shock = Real::NAN;
    for w in order.windows(2).rev() {
        let (a, b) = (w[0], w[1]);
        if pp.rho[a] >= mid && pp.rho[b] < mid {
            let f = (pp.rho[a] - mid) / (pp.rho[a] - pp.rho[b]);
            shock = pp.x[a][0] + f * (pp.x[b][0] - pp.x[a][0]);
            break;
        }
    }
    let (mut l1, mut len) = (0.0, 0.0);
    for &i in &order {
        let x = pp.x[i][0];
        if (0.0..=1.0).contains(&x) {
            let w = pp.mass[i] / pp.rho[i];
            l1 += w * (pp.rho[i] - exact.sample((x - 0.5) / 0.2).rho).abs();
            len += w;
        }
    }
    let n_all = pp.len();
    let scale: Real = pp.v.iter().zip(&pp.mass).map(|(v, m)| m * v[0].abs()).sum();
    let mut r = vec![
        record("sod", "p_star", p_star, 0.30313, 0.02, true, n_all, wall),
        record("sod", "u_star", u_star, 0.92745, 0.02, true, n_all, wall),
        record(
            "sod",
            "shock_position",
            shock,
            0.8504,
            0.01,
            false,
            n_all,
            wall,
        ),
    ];
    r.extend(conservation("sod", before, &s, scale, 1e-3, wall));
    Ok((r, l1 / len))
}

/// Sod at 400 and 800: the L1 density error falls at first order (ratio >= 1.5 for 2).
pub fn sod_convergence() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (_, coarse) = sod(400)?;
    let (_, fine) = sod(800)?;
    let wall = start.elapsed().as_secs_f64();
    Ok(vec![Record {
        name: "sod_convergence",
        quantity: "L1(rho) ratio 400 -> 800",
        measured: coarse / fine,
        reference: 2.0,
        tolerance: 0.5,
        relative: false,
        passed: coarse / fine >= 1.5,
        particles: 900,
        wall_time_s: wall,
    }])
}

/// Planar Noh, 400 particles, t = 0.6: post-shock density and shock position.
pub fn noh() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let n = 400;
    let dx = 2.0 / n as Real;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        let x = -1.0 + (i as Real + 0.5) * dx;
        p.push([x], [-x.signum()], dx, 1.0, 1e-6, 2.0 * dx, 0, 0);
    }
    let gas = SphMaterial::fluid("gas", Eos::IdealGas { gamma: 5.0 / 3.0 }, (1e-6, 1e6));
    let mut s = Simulation::new(p, vec![gas], Options::default())?;
    let before = s.totals();
    s.run_until(0.6)?;
    let wall = start.elapsed().as_secs_f64();
    let (rho_post, _, us) = noh_planar(5.0 / 3.0, 1.0, 1.0);
    let pp = &s.particles;
    let plateau = median(
        (0..n)
            .filter(|&i| (0.05..0.15).contains(&pp.x[i][0].abs()))
            .map(|i| pp.rho[i])
            .collect(),
    );
    let mid = 0.5 * (1.0 + rho_post);
    let shock = (0..n)
        .filter(|&i| pp.x[i][0] > 0.0 && pp.rho[i] > mid)
        .map(|i| pp.x[i][0])
        .fold(0.0, Real::max);
    let mut r = vec![
        record(
            "noh_planar",
            "post_shock_density",
            plateau,
            rho_post,
            0.05,
            true,
            n,
            wall,
        ),
        record(
            "noh_planar",
            "shock_position",
            shock,
            us * 0.6,
            0.01,
            false,
            n,
            wall,
        ),
    ];
    r.extend(conservation(
        "noh_planar",
        before,
        &s,
        before.mass,
        1e-3,
        wall,
    ));
    Ok(r)
}

/// Two 10 mm Al 6061-T6 plates closing at `v`, 400 particles each, h = `eta` dx.
fn al_plates(
    v: Real,
    strength: Option<Strength>,
    eta: Real,
) -> Result<(Simulation<1>, ricochet_materials::Material), SphError> {
    let al = material("al6061-t6")?;
    let mat = SphMaterial {
        name: "al6061-t6",
        eos: Eos::mie_gruneisen(&al, Real::NEG_INFINITY),
        density_bounds: (0.2 * al.density, 3.0 * al.density),
        strength,
    };
    let (n, len) = (400, 0.01);
    let dx = len / n as Real;
    let mut p = Particles::<1>::default();
    for i in 0..2 * n {
        let x = -len + (i as Real + 0.5) * dx;
        let (u, body) = if x < 0.0 { (0.5 * v, 0) } else { (-0.5 * v, 1) };
        p.push(
            [x],
            [u],
            al.density * dx,
            al.density,
            0.0,
            eta * dx,
            body,
            0,
        );
    }
    Ok((Simulation::new(p, vec![mat], Options::default())?, al))
}

/// The symmetric Al 6061-T6 impact at 6.2 km/s: pressure plateau and shock speed.
pub fn plate_impact() -> Result<Vec<Record>, SphError> {
    plate_impact_at("al_plate_impact_6.2km_s", 6200.0)
}

/// The symmetric Al 6061-T6 impact at closing speed `v` (m/s): the pressure plateau against the
/// Hugoniot's rho0 U_s u_p (3 %) and the shock speed against U_s = c0 + s u_p (2 %), measured
/// while the shock crosses the middle of the plates (its position at 3/8 and 3/4 of the
/// crossing time). The stress tests run it from 0.5 to 30 km/s.
pub fn plate_impact_at(name: &'static str, v: Real) -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (mut s, al) = al_plates(v, None, 1.3)?;
    let (up, us, p_ref, _) = symmetric_impact(al.density, al.eos.c0, al.eos.s, v);
    let front = |s: &Simulation<1>| {
        (0..s.particles.len())
            .filter(|&i| s.particles.x[i][0] > 0.0 && s.p[i] > 0.5 * p_ref)
            .map(|i| s.particles.x[i][0])
            .fold(0.0, Real::max)
    };
    // In the lab the shock runs out at U_s - u_p while the plate's back face comes in at u_p:
    // they meet after 10 mm / U_s.
    let t2 = 0.75 * 0.01 / us;
    let t1 = 0.5 * t2;
    let before = s.totals();
    s.run_until(t1)?;
    let x1 = front(&s);
    s.run_until(t2)?;
    let x2 = front(&s);
    let wall = start.elapsed().as_secs_f64();
    let us_measured = (x2 - x1) / (t2 - t1) + up;
    let pp = &s.particles;
    let plateau = median(
        (0..pp.len())
            .filter(|&i| pp.x[i][0].abs() < 2e-3)
            .map(|i| s.p[i])
            .collect(),
    );
    let n = pp.len();
    let mut r = vec![
        record(
            name,
            "pressure_gpa",
            plateau / 1e9,
            p_ref / 1e9,
            0.03,
            true,
            n,
            wall,
        ),
        record(
            name,
            "shock_speed_km_s",
            us_measured / 1e3,
            us / 1e3,
            0.02,
            true,
            n,
            wall,
        ),
    ];
    r.extend(conservation(
        name,
        before,
        &s,
        before.mass * 0.5 * v,
        1e-3,
        wall,
    ));
    Ok(r)
}

/// Elastic precursor speed in uniaxial strain (20 m/s, h = 2 dx): c_L = sqrt(c0^2 + 4G/(3 rho)).
pub fn elastic_wave() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let g = material("al6061-t6")?.shear_modulus();
    let st = Strength {
        shear_modulus: g,
        yield_model: Yield::Elastic,
        damage: None,
    };
    let v = 20.0;
    let (mut s, al) = al_plates(v, Some(st), 2.0)?;
    let c_l = (al.eos.c0.powi(2) + 4.0 * g / (3.0 * al.density)).sqrt();
    let front = |s: &Simulation<1>| {
        (0..s.particles.len())
            .filter(|&i| s.particles.x[i][0] > 0.0 && s.particles.v[i][0] > -0.25 * v)
            .map(|i| s.particles.x[i][0])
            .fold(0.0, Real::max)
    };
    let before = s.totals();
    s.run_until(0.4e-6)?;
    let x1 = front(&s);
    s.run_until(0.8e-6)?;
    let x2 = front(&s);
    let wall = start.elapsed().as_secs_f64();
    let speed = (x2 - x1) / 0.4e-6 + 0.5 * v;
    let n = s.particles.len();
    let mut r = vec![record(
        "elastic_wave",
        "longitudinal_speed_m_s",
        speed,
        c_l,
        0.02,
        true,
        n,
        wall,
    )];
    r.extend(conservation(
        "elastic_wave",
        before,
        &s,
        before.mass * v,
        1e-3,
        wall,
    ));
    Ok(r)
}

/// Plastic flow at 600 m/s, von Mises 0.3 GPa: the plateau deviator is 2Y/3.
pub fn plastic_yield() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let g = material("al6061-t6")?.shear_modulus();
    let y = 0.3e9;
    let st = Strength {
        shear_modulus: g,
        yield_model: Yield::VonMises(y),
        damage: None,
    };
    let (mut s, _) = al_plates(600.0, Some(st), 2.0)?;
    s.run_until(0.8e-6)?;
    let wall = start.elapsed().as_secs_f64();
    let pp = &s.particles;
    let outside = (0..pp.len())
        .filter(|&i| 1.5 * pp.s[i][0][0].abs() > y * (1.0 + 1e-9))
        .count();
    let m = median(
        (0..pp.len())
            .filter(|&i| pp.x[i][0].abs() < 1e-3)
            .map(|i| pp.s[i][0][0].abs())
            .collect(),
    );
    let n = pp.len();
    Ok(vec![
        record(
            "plastic_yield",
            "plateau_abs_sxx_gpa",
            m / 1e9,
            2.0 * y / 3e9,
            0.02,
            true,
            n,
            wall,
        ),
        record(
            "plastic_yield",
            "particles_outside_yield_surface",
            outside as Real,
            0.0,
            0.0,
            false,
            n,
            wall,
        ),
    ])
}

/// A linear elastic solid (the benchmarks' rubber, plate and copper) from Young's modulus `e`
/// (Pa), Poisson's ratio `nu` and density `rho` (kg/m3): a linear EOS at the bulk sound speed
/// c0 = sqrt(E / (3 (1 - 2 nu)) / rho), no tension cut-off, shear modulus E / (2 (1 + nu)) and
/// the given yield; densities outside `bounds` times rho stop the run. Returns it with c0.
fn linear_solid(
    name: &'static str,
    e: Real,
    nu: Real,
    rho: Real,
    bounds: (Real, Real),
    yield_model: Yield,
) -> (SphMaterial, Real) {
    let c0 = (e / (3.0 * (1.0 - 2.0 * nu)) / rho).sqrt();
    let mat = SphMaterial {
        name,
        eos: Eos::MieGruneisen {
            rho0: rho,
            c0,
            s: 0.0,
            gamma0: 0.0,
            p_min: Real::NEG_INFINITY,
        },
        density_bounds: (bounds.0 * rho, bounds.1 * rho),
        strength: Some(Strength {
            shear_modulus: e / (2.0 * (1.0 + nu)),
            yield_model,
            damage: None,
        }),
    };
    (mat, c0)
}

/// The Gray et al. (2001) oscillating plate in 2-D plane strain at 6 and 12 particles through
/// the thickness: the period at 12 against thin-plate theory (T = 0.254 s, 10 %, the issue's),
/// and the convergence: the period's error falls from 6 to 12 by more than 1.5 (first order
/// would halve it; sph-reference section 2 asks for two resolutions).
pub fn oscillating_plate() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (coarse, _) = plate_period(6)?;
    let (fine, n) = plate_period(12)?;
    let wall = start.elapsed().as_secs_f64();
    let ratio = (coarse - 0.254).abs() / (fine - 0.254).abs();
    Ok(vec![
        record(
            "oscillating_plate",
            "period_s",
            fine,
            0.254,
            0.10,
            true,
            n,
            wall,
        ),
        Record {
            name: "oscillating_plate",
            quantity: "period_s at 6 (reported)",
            measured: coarse,
            reference: 0.254,
            tolerance: Real::INFINITY,
            relative: false,
            passed: coarse.is_finite(),
            particles: n / 4,
            wall_time_s: wall,
        },
        Record {
            name: "oscillating_plate",
            quantity: "period error ratio 6 -> 12",
            measured: ratio,
            reference: 2.0,
            tolerance: 0.5,
            relative: false,
            passed: ratio > 1.5,
            particles: n,
            wall_time_s: wall,
        },
    ])
}

/// The plate's first period and particle count at `per` particles through the thickness.
fn plate_period(per: usize) -> Result<(Real, usize), SphError> {
    let (l, hgt, rho, e, nu): (Real, Real, Real, Real, Real) = (0.2, 0.02, 1000.0, 2.0e6, 0.3975);
    let (mat, c0) = linear_solid("plate", e, nu, rho, (0.8, 1.25), Yield::Elastic);
    let dx = hgt / per as Real;
    let kk = 1.875 / l;
    let a = ((kk * l).cos() + (kk * l).cosh()) / ((kk * l).sin() + (kk * l).sinh());
    let mode =
        |x: Real| ((kk * x).cos() - (kk * x).cosh()) - a * ((kk * x).sin() - (kk * x).sinh());
    let vf = 0.05 * c0;
    let mut p = Particles::<2>::default();
    let nx = ((1.25 * l) / dx).round() as usize;
    let mut tip = 0;
    for i in 0..nx {
        let x = -0.25 * l + (i as Real + 0.5) * dx;
        for j in 0..per {
            let y = -0.5 * hgt + (j as Real + 0.5) * dx;
            let vy = if x > 0.0 { vf * mode(x) / mode(l) } else { 0.0 };
            p.push([x, y], [0.0, vy], rho * dx * dx, rho, 0.0, 1.3 * dx, 0, 0);
            if x < 0.0 {
                *p.fixed.last_mut().unwrap_or(&mut false) = true;
            }
            if i == nx - 1 && j == per / 2 {
                tip = p.len() - 1;
            }
        }
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(dx)),
        ..Options::default()
    };
    let mut s = Simulation::new(p, vec![mat], o)?;
    let mut crossings = Vec::new();
    let mut last = s.particles.v[tip][1];
    while s.time < 0.4 && crossings.len() < 2 {
        s.step()?;
        let now = s.particles.v[tip][1];
        if (last > 0.0) != (now > 0.0) {
            crossings.push(s.time);
        }
        last = now;
    }
    let period = if crossings.len() == 2 {
        2.0 * (crossings[1] - crossings[0])
    } else {
        Real::NAN
    };
    Ok((period, s.particles.len()))
}

/// Two bodies of different materials: the paper's Table-2 6061 projectile onto SLM AlSi10Mg at
/// 6.23 km/s (1-D, 400 particles per 10 mm). The interface treatment is full SPH interaction
/// across bodies (one continuum, each particle with its own material's EOS): the interface
/// pressure and particle speed must match the asymmetric impedance match of the material file,
/// and no particle of one body may pass a particle of the other.
pub fn two_materials() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (proj, targ) = (material("al6061-paper")?, material("alsi10mg-slm")?);
    let v = 6230.0;
    let state = ricochet_materials::impedance_match(&proj.hugoniot(), &targ.hugoniot(), v);
    let mats = vec![
        SphMaterial::fluid(
            "al6061-paper",
            Eos::mie_gruneisen(&proj, Real::NEG_INFINITY),
            (0.2 * proj.density, 3.0 * proj.density),
        ),
        SphMaterial::fluid(
            "alsi10mg-slm",
            Eos::mie_gruneisen(&targ, Real::NEG_INFINITY),
            (0.2 * targ.density, 3.0 * targ.density),
        ),
    ];
    let (n, len) = (400, 0.01);
    let dx = len / n as Real;
    let mut p = Particles::<1>::default();
    for i in 0..2 * n {
        let x = -len + (i as Real + 0.5) * dx;
        let (u, m, rho) = if x < 0.0 {
            (v, 0u16, proj.density)
        } else {
            (0.0, 1u16, targ.density)
        };
        p.push([x], [u], rho * dx, rho, 0.0, 1.3 * dx, m, m);
    }
    let mut s = Simulation::new(p, mats, Options::default())?;
    let before = s.totals();
    let mut crossed = 0usize;
    while s.time < 0.8e-6 * (1.0 - 1e-12) {
        s.step_toward(0.8e-6)?;
        let pp = &s.particles;
        let front = (0..pp.len())
            .filter(|&i| pp.body[i] == 0)
            .map(|i| pp.x[i][0])
            .fold(Real::NEG_INFINITY, Real::max);
        let back = (0..pp.len())
            .filter(|&i| pp.body[i] == 1)
            .map(|i| pp.x[i][0])
            .fold(Real::INFINITY, Real::min);
        crossed += (front >= back) as usize;
    }
    let wall = start.elapsed().as_secs_f64();
    let pp = &s.particles;
    // The interface moves at u_t; sample the shocked material within 1.5 mm of it.
    let x_if = state.target_particle_velocity * s.time;
    let near = |i: usize| (pp.x[i][0] - x_if).abs() < 1.5e-3;
    let pressure = median((0..pp.len()).filter(|&i| near(i)).map(|i| s.p[i]).collect());
    let speed = median(
        (0..pp.len())
            .filter(|&i| near(i))
            .map(|i| pp.v[i][0])
            .collect(),
    );
    let n_all = pp.len();
    let mut r = vec![
        record(
            "two_materials_6.23km_s",
            "interface_pressure_gpa",
            pressure / 1e9,
            state.pressure / 1e9,
            0.03,
            true,
            n_all,
            wall,
        ),
        record(
            "two_materials_6.23km_s",
            "interface_speed_km_s",
            speed / 1e3,
            state.target_particle_velocity / 1e3,
            0.02,
            true,
            n_all,
            wall,
        ),
        record(
            "two_materials_6.23km_s",
            "steps_with_interpenetration",
            crossed as Real,
            0.0,
            0.0,
            false,
            n_all,
            wall,
        ),
    ];
    r.extend(conservation(
        "two_materials_6.23km_s",
        before,
        &s,
        before.mass * v,
        1e-3,
        wall,
    ));
    Ok(r)
}

/// The shared spall set-up: a 2 mm flyer at 500 m/s on a 4 mm plate of the same material,
/// both at density `rho`, run to 3 us. Returns the simulation, the flyer's particle count
/// (flyer first, then target) and the particle spacing.
fn flyer_on_plate(mat: SphMaterial, rho: Real) -> Result<(Simulation<1>, usize, Real), SphError> {
    let (l1, n1) = (2e-3, 200usize);
    let dx = l1 / n1 as Real;
    let mut p = Particles::<1>::default();
    for i in 0..n1 {
        p.push(
            [-l1 + (i as Real + 0.5) * dx],
            [500.0],
            rho * dx,
            rho,
            0.0,
            2.0 * dx,
            0,
            0,
        );
    }
    for i in 0..2 * n1 {
        p.push(
            [(i as Real + 0.5) * dx],
            [0.0],
            rho * dx,
            rho,
            0.0,
            2.0 * dx,
            1,
            0,
        );
    }
    let mut s = Simulation::new(p, vec![mat], Options::default())?;
    s.run_until(3e-6)?;
    Ok((s, n1, dx))
}

/// Spall by the tension cut-off: a 2 mm Al 6061-T6 flyer at 500 m/s on a 4 mm plate (1-D,
/// 100 particles per mm), spall pressure -1.2 GPa, run for 3 us. The compressive pulse (about
/// 3.4 GPa) reflects from the free rear face as tension; for a square pulse of length 2 L1 the
/// full tension first appears L1 = 2 mm from the rear face. A gap of more than 10 spacings must
/// open there (within 25 %: the release from the flyer's rear is a fan, not a step, so the
/// tension builds before the square-pulse point); without the cut-off none opens.
pub fn spall() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let al = material("al6061-t6")?;
    let run = |p_min: Real| -> Result<(Real, Real, usize), SphError> {
        let mat = SphMaterial::fluid(
            "al6061-t6",
            Eos::mie_gruneisen(&al, p_min),
            (0.05 * al.density, 3.0 * al.density),
        );
        let (s, n1, dx) = flyer_on_plate(mat, al.density)?;
        let pp = &s.particles;
        let mut best = (0.0, 0.0);
        for i in n1..pp.len() - 1 {
            let gap = pp.x[i + 1][0] - pp.x[i][0];
            if gap > best.0 {
                best = (gap, 0.5 * (pp.x[i + 1][0] + pp.x[i][0]));
            }
        }
        let rear = pp.x[pp.len() - 1][0];
        Ok((best.0 / dx, rear - best.1, pp.len()))
    };
    let (gap, depth, n) = run(-1.2e9)?;
    let (gap_none, _, _) = run(Real::NEG_INFINITY)?;
    let wall = start.elapsed().as_secs_f64();
    Ok(vec![
        Record {
            name: "spall_cutoff",
            quantity: "largest_gap_in_spacings",
            measured: gap,
            reference: 10.0,
            tolerance: 0.0,
            relative: false,
            passed: gap > 10.0,
            particles: n,
            wall_time_s: wall,
        },
        record(
            "spall_cutoff",
            "spall_plane_depth_mm",
            depth * 1e3,
            2.0,
            0.25,
            true,
            n,
            wall,
        ),
        Record {
            name: "spall_cutoff",
            quantity: "largest_gap_without_cutoff_spacings",
            measured: gap_none,
            reference: 3.0,
            tolerance: 0.0,
            relative: false,
            passed: gap_none < 3.0,
            particles: n,
            wall_time_s: wall,
        },
    ])
}

/// Johnson-Cook strength and damage on the same flyer-plate spall set-up, no tension cut-off.
/// The reflected tension at high triaxiality drives Johnson-Cook failure (eps_f falls to its
/// floor above sigma* of about 1.35 for 6061-T6): particles in the target reach D = 1 and the
/// layers separate, while the flyer, loaded in compression (sigma* < 0, eps_f large), barely
/// damages; without damage the same run does not separate. Qualitative thresholds: more than
/// 10 failed target particles, flyer damage below 0.1, and a gap at least twice the undamaged run's.
pub fn jc_damage_spall() -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let al = material("al6061-t6")?;
    let run = |damage: bool| -> Result<(usize, Real, Real, usize), SphError> {
        let st = Strength {
            shear_modulus: al.shear_modulus(),
            yield_model: Yield::JohnsonCook {
                law: al.strength,
                specific_heat: al.specific_heat,
            },
            damage: damage.then_some(al.damage),
        };
        let mat = SphMaterial {
            name: "al6061-t6",
            eos: Eos::mie_gruneisen(&al, Real::NEG_INFINITY),
            density_bounds: (0.05 * al.density, 3.0 * al.density),
            strength: Some(st),
        };
        let (s, n1, dx) = flyer_on_plate(mat, al.density)?;
        let pp = &s.particles;
        let gap = (n1..pp.len() - 1)
            .map(|i| pp.x[i + 1][0] - pp.x[i][0])
            .fold(0.0, Real::max)
            / dx;
        let failed = (n1..pp.len()).filter(|&i| pp.damage[i] >= 1.0).count();
        let flyer = (0..n1).map(|i| pp.damage[i]).fold(0.0, Real::max);
        Ok((failed, flyer, gap, pp.len()))
    };
    let (failed, flyer, gap, n) = run(true)?;
    let (_, _, gap_intact, _) = run(false)?;
    let wall = start.elapsed().as_secs_f64();
    let at_least = |quantity, measured: Real, bound: Real| Record {
        name: "jc_damage_spall",
        quantity,
        measured,
        reference: bound,
        tolerance: 0.0,
        relative: false,
        passed: measured > bound,
        particles: n,
        wall_time_s: wall,
    };
    Ok(vec![
        at_least("failed_target_particles", failed as Real, 10.0),
        Record {
            passed: flyer < 0.1,
            ..at_least("max_flyer_damage", flyer, 0.1)
        },
        at_least("gap_ratio_damaged_over_intact", gap / gap_intact, 2.0),
    ])
}

/// The smallest distance between two particles of the same body (brute force; for the small
/// ring runs): clumping inside a body, not the contact between bodies.
fn min_distance<const D: usize>(x: &[[Real; D]], body: &[u16]) -> Real {
    let mut best = Real::INFINITY;
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            if body[i] != body[j] {
                continue;
            }
            let mut r2 = 0.0;
            for k in 0..D {
                r2 += (x[i][k] - x[j][k]).powi(2);
            }
            best = best.min(r2);
        }
    }
    best.sqrt()
}

/// Colliding rubber rings (Monaghan 2000; Gray et al. 2001; sph-reference table row 6), 2-D
/// plane strain: r 3-4, E 1e7, nu 0.3975, rho 1 (c0 = 4032), each ring at 0.059 c0 toward the
/// other, spacing `dx`. With artificial stress (epsilon 0.3, n 4) the rings bounce (ring 0's
/// mean speed reverses) and no two particles of one ring come closer than half a spacing;
/// without it the tensile instability pairs them up (closer than 0.3 spacing) before the bounce
/// ends.
pub fn rubber_rings(dx: Real) -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (e, nu, rho): (Real, Real, Real) = (1.0e7, 0.3975, 1.0);
    let (mat, c0) = linear_solid("rubber", e, nu, rho, (0.5, 2.0), Yield::Elastic);
    let (ri, ro, v) = (3.0, 4.0, 0.059 * c0);
    let n = (2.0 * ro / dx).ceil() as i64;
    let mut p = Particles::<2>::default();
    for (body, cx, vx) in [(0u16, -(ro + 0.25 * dx), v), (1u16, ro + 0.25 * dx, -v)] {
        for i in -n..=n {
            for j in -n..=n {
                let (x, y) = (i as Real * dx, j as Real * dx);
                let r = x.hypot(y);
                if (ri..=ro).contains(&r) {
                    p.push(
                        [cx + x, y],
                        [vx, 0.0],
                        rho * dx * dx,
                        rho,
                        0.0,
                        1.3 * dx,
                        body,
                        0,
                    );
                }
            }
        }
    }
    let run = |stress: bool, t_end: Real| -> Result<(Simulation<2>, Real), SphError> {
        let o = Options {
            artificial_stress: stress.then_some(ArtificialStress::gray(dx)),
            ..Options::default()
        };
        let mut s = Simulation::new(p.clone(), vec![mat], o)?;
        let mut closest = Real::INFINITY;
        while s.time < t_end {
            s.step()?;
            if s.steps.is_multiple_of(100) {
                closest = closest.min(min_distance(&s.particles.x, &s.particles.body) / dx);
            }
        }
        Ok((s, closest))
    };
    let (with, closest) = run(true, 0.03)?;
    let before_e = {
        let s0 = Simulation::new(p.clone(), vec![mat], Options::default())?;
        s0.totals()
    };
    let (_, closest_without) = run(false, 0.015)?;
    let wall = start.elapsed().as_secs_f64();
    let pp = &with.particles;
    let ring0: Vec<usize> = (0..pp.len()).filter(|&i| pp.body[i] == 0).collect();
    let mean_vx = ring0.iter().map(|&i| pp.v[i][0]).sum::<Real>() / ring0.len() as Real;
    let n_all = pp.len();
    let rec = |quantity, measured: Real, reference: Real, passed: bool| Record {
        name: "rubber_rings",
        quantity,
        measured,
        reference,
        tolerance: 0.0,
        relative: false,
        passed,
        particles: n_all,
        wall_time_s: wall,
    };
    let mut r = vec![
        rec(
            "ring0_rebound_speed_ratio",
            mean_vx / v,
            -0.5,
            mean_vx / v < -0.5,
        ),
        rec(
            "closest_pair_with_artificial_stress_dx",
            closest,
            0.5,
            closest > 0.5,
        ),
        rec(
            "closest_pair_without_artificial_stress_dx",
            closest_without,
            0.3,
            closest_without < 0.3,
        ),
    ];
    r.extend(conservation(
        "rubber_rings",
        before_e,
        &with,
        before_e.mass * v,
        1e-3,
        wall,
    ));
    // Angular momentum (zero at the start by symmetry): the deviatoric pair forces are not
    // central, so it is conserved only to the discretisation error; scale sum m |x| |v|.
    // (3.9e-4 at dx = 0.1, where round-off breaks the mirror symmetry; 0 at dx = 0.2.)
    let (mut lz, mut scale) = (0.0, 0.0);
    for i in 0..n_all {
        lz += pp.mass[i] * (pp.x[i][0] * pp.v[i][1] - pp.x[i][1] * pp.v[i][0]);
        scale += pp.mass[i] * pp.x[i][0].hypot(pp.x[i][1]) * pp.v[i][0].hypot(pp.v[i][1]);
    }
    r.push(record(
        "rubber_rings",
        "angular momentum / scale",
        lz / scale,
        0.0,
        1e-3,
        false,
        n_all,
        wall,
    ));
    Ok(r)
}

/// The 3-D Sedov-Taylor blast (sph-reference table row 3): E = 1 in the particles within 1.5
/// spacings of the centre of a uniform gas (rho 1, gamma 5/3, n^3 particles on the unit cube),
/// t = 0.05. Shock radius R = xi0 (E t^2 / rho)^(1/5), xi0 = 1.15 [L]: 0.347. Measured as the
/// outer radius where the shell's mean density (bins 0.005 wide) still exceeds half-way from
/// ambient to its peak; 5 %. The shell's peak density (4 in theory) is far from resolved at
/// n = 30 and is reported, not checked.
pub fn sedov(n: usize) -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let gamma = 5.0 / 3.0;
    let dx = 1.0 / n as Real;
    let mut p = Particles::<3>::default();
    let mut centre = Vec::new();
    for k in 0..n.pow(3) {
        let mut x = [0.0; 3];
        let mut rem = k;
        for c in x.iter_mut() {
            *c = ((rem % n) as Real + 0.5) * dx - 0.5;
            rem /= n;
        }
        if (x[0] * x[0] + x[1] * x[1] + x[2] * x[2]).sqrt() < 1.5 * dx {
            centre.push(p.len());
        }
        p.push(x, [0.0; 3], dx.powi(3), 1.0, 1e-8, 1.3 * dx, 0, 0);
    }
    let mc: Real = centre.iter().map(|&i| p.mass[i]).sum();
    for &i in &centre {
        p.e[i] = 1.0 / mc;
    }
    let gas = SphMaterial::fluid("gas", Eos::IdealGas { gamma }, (1e-8, 1e3));
    let mut s = Simulation::new(p, vec![gas], Options::default())?;
    let before = s.totals();
    let t_end = 0.05;
    s.run_until(t_end)?;
    let wall = start.elapsed().as_secs_f64();
    let pp = &s.particles;
    let nb = 100;
    let (mut sum, mut cnt) = (vec![0.0; nb], vec![0.0; nb]);
    for i in 0..pp.len() {
        let r = (pp.x[i][0].powi(2) + pp.x[i][1].powi(2) + pp.x[i][2].powi(2)).sqrt();
        let b = (r / 0.5 * nb as Real) as usize;
        if b < nb {
            sum[b] += pp.rho[i];
            cnt[b] += 1.0;
        }
    }
    let mean = |b: usize| if cnt[b] > 0.0 { sum[b] / cnt[b] } else { 0.0 };
    let peak = (0..nb).map(mean).fold(0.0, Real::max);
    let half = 0.5 * (1.0 + peak);
    let r_shock = (0..nb)
        .filter(|&b| mean(b) > half)
        .map(|b| (b as Real + 1.0) * 0.5 / nb as Real)
        .fold(0.0, Real::max);
    let reference = 1.15 * (t_end * t_end).powf(0.2);
    let mut r = vec![
        record(
            "sedov_3d",
            "shock_radius",
            r_shock,
            reference,
            0.05,
            true,
            pp.len(),
            wall,
        ),
        Record {
            name: "sedov_3d",
            quantity: "peak_shell_density (reported)",
            measured: peak,
            reference: 4.0,
            tolerance: Real::INFINITY,
            relative: false,
            passed: peak > 1.0,
            particles: pp.len(),
            wall_time_s: wall,
        },
    ];
    r.extend(conservation(
        "sedov_3d",
        before,
        &s,
        before.mass,
        1e-3,
        wall,
    ));
    Ok(r)
}

/// The Taylor anvil test (sph-reference table row 7, the bilinear copper benchmark): r0 3.2 mm,
/// L0 32.4 mm, 227 m/s, E 117 GPa, nu 0.35, Y0 0.4 GPa, tangent modulus 0.1 GPa, rho 8930,
/// 80 us, against a frictionless rigid wall, here as two bars colliding at +-227 m/s (their
/// mid-plane is that wall). Final length 21.4 mm (3 %, the issue's) [L]; the mushroom radius
/// (7.0 mm) is reported. 3-D, spacing `dx`; linear EOS (the benchmark is elastic-plastic);
/// artificial stress and the Balsara switch on.
pub fn taylor_bar(dx: Real) -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (r0, l0, v, rho): (Real, Real, Real, Real) = (3.2e-3, 32.4e-3, 227.0, 8930.0);
    let (e, nu, y0, et): (Real, Real, Real, Real) = (117e9, 0.35, 0.4e9, 0.1e9);
    // The tangent modulus E_t of the bilinear curve is a plastic modulus E E_t / (E - E_t).
    let hardening = Yield::LinearHardening {
        y0,
        modulus: e * et / (e - et),
    };
    let (mat, _) = linear_solid("copper", e, nu, rho, (0.5, 2.0), hardening);
    let mut p = Particles::<3>::default();
    let (nr, nl) = ((r0 / dx).ceil() as i64, (l0 / dx).round() as i64);
    for (body, sign) in [(0u16, -1.0), (1u16, 1.0)] {
        for kz in 0..nl {
            for i in -nr..=nr {
                for j in -nr..=nr {
                    let (x, y) = (i as Real * dx, j as Real * dx);
                    if x * x + y * y <= r0 * r0 {
                        let z = sign * ((kz as Real + 0.5) * dx);
                        p.push(
                            [x, y, z],
                            [0.0, 0.0, -sign * v],
                            rho * dx.powi(3),
                            rho,
                            0.0,
                            1.3 * dx,
                            body,
                            0,
                        );
                    }
                }
            }
        }
    }
    // The Balsara switch keeps the viscosity out of the shear of the plastic flow: without it
    // the bar stays 6 % long at any spacing (22.66 mm at 0.8 mm, 22.76 at 0.6), with it 20.93.
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(dx)),
        balsara: true,
        ..Options::default()
    };
    let mut s = Simulation::new(p, vec![mat], o)?;
    let before = s.totals();
    s.run_until(80e-6)?;
    let wall = start.elapsed().as_secs_f64();
    let pp = &s.particles;
    let bar: Vec<usize> = (0..pp.len()).filter(|&i| pp.body[i] == 1).collect();
    let length = bar.iter().map(|&i| pp.x[i][2]).fold(0.0, Real::max) + 0.5 * dx;
    let radius = bar
        .iter()
        .map(|&i| pp.x[i][0].hypot(pp.x[i][1]))
        .fold(0.0, Real::max)
        + 0.5 * dx;
    // The footprint: the volume of the layer at the wall (0 < z < dx) over its thickness is
    // the contact area, R = sqrt(A / pi); a sum over a few hundred particles, not one particle.
    let layer: Real = bar
        .iter()
        .filter(|&&i| pp.x[i][2] < dx)
        .map(|&i| pp.mass[i] / pp.rho[i])
        .sum();
    let footprint = (layer / dx / std::f64::consts::PI).sqrt();
    let n = pp.len();
    let mut r = vec![
        record(
            "taylor_bar",
            "final_length_mm",
            length * 1e3,
            21.4,
            0.03,
            true,
            n,
            wall,
        ),
        // Two radius measures bracket the 7.0 mm: the footprint area (5.97-6.04 mm, by build) and the
        // outermost particle (7.71-7.78 mm; 7.29 without the switch, 5.92 at 0.6 mm spacing). With
        // four particles across the initial radius the rim is not resolved: reported, not
        // checked; the issue checks the length.
        Record {
            name: "taylor_bar",
            quantity: "footprint_radius_mm (reported)",
            measured: footprint * 1e3,
            reference: 7.0,
            tolerance: Real::INFINITY,
            relative: false,
            passed: footprint.is_finite(),
            particles: n,
            wall_time_s: wall,
        },
        Record {
            name: "taylor_bar",
            quantity: "mushroom_radius_mm (reported)",
            measured: radius * 1e3,
            reference: 7.0,
            tolerance: Real::INFINITY,
            relative: false,
            passed: radius.is_finite(),
            particles: n,
            wall_time_s: wall,
        },
    ];
    r.extend(conservation(
        "taylor_bar",
        before,
        &s,
        before.mass * v,
        1e-2,
        wall,
    ));
    Ok(r)
}

/// A case of the suite: its name and how to run it.
pub type Case = (&'static str, Box<dyn Fn() -> Result<Vec<Record>, SphError>>);

/// A 3-D hypervelocity impact, the stress test of the whole solver: a 5 mm Al 6061-T6 sphere at
/// 6.7 km/s onto a 1 mm Al 6061-T6 sheet (t/D = 0.2, a Piekutowski-type shot), both with
/// Johnson-Cook strength and damage and the artificial stress, spacing `dx`, 4 us. The sheet
/// must be perforated and the run must stay sound while the debris spreads (the neighbour
/// grid goes sparse); momentum to round-off, energy to 1e-3. The debris-cloud leading edge
/// (the 99th percentile of the axial velocity behind the sheet) is checked against the
/// physics reference's sanity bound: about 1.0-1.05 V from u_p = V/2 released twice [I],
/// within 10 % of V here; it is a bound, not validation data.
pub fn sphere_on_plate(dx: Real) -> Result<Vec<Record>, SphError> {
    let start = Instant::now();
    let (s, before, t, v) = sphere_run(dx)?;
    let wall = start.elapsed().as_secs_f64();
    Ok(sphere_records(&s, before, t, v, wall))
}

/// Sets up and runs the sphere on the sheet; the run, its initial totals, the sheet thickness
/// and the impact speed.
fn sphere_run(dx: Real) -> Result<(Simulation<3>, crate::Totals<3>, Real, Real), SphError> {
    let mut s = sphere_on_plate_setup(dx)?;
    let before = s.totals();
    s.run_until(SPHERE_END)?;
    Ok((s, before, SHEET, SPHERE_SPEED))
}

/// The sphere on the sheet: 1 mm sheet, 6.7 km/s, 4 us.
const SHEET: Real = 1e-3;
const SPHERE_SPEED: Real = 6700.0;
pub const SPHERE_END: Real = 4e-6;

/// The sphere-on-sheet initial state at spacing `dx` (see [`sphere_on_plate`]), to be run to
/// [`SPHERE_END`]; for benchmarks of the target problem.
pub fn sphere_on_plate_setup(dx: Real) -> Result<Simulation<3>, SphError> {
    let al = material("al6061-t6")?;
    let mat = SphMaterial {
        name: "al6061-t6",
        eos: Eos::mie_gruneisen(&al, Real::NEG_INFINITY),
        density_bounds: (0.01 * al.density, 3.0 * al.density),
        strength: Some(Strength {
            shear_modulus: al.shear_modulus(),
            yield_model: Yield::JohnsonCook {
                law: al.strength,
                specific_heat: al.specific_heat,
            },
            damage: Some(al.damage),
        }),
    };
    let (d, t, half, v) = (5e-3, SHEET, 10e-3, SPHERE_SPEED);
    let mut p = Particles::<3>::default();
    let m = al.density * dx.powi(3);
    let h = 1.3 * dx;
    // The sheet occupies 0 < z < t; the sphere sits one spacing above it, moving in +z.
    let (nl, nt) = ((half / dx).round() as i64, (t / dx).round() as i64);
    for i in -nl..nl {
        for j in -nl..nl {
            for k in 0..nt {
                let x = [
                    (i as Real + 0.5) * dx,
                    (j as Real + 0.5) * dx,
                    (k as Real + 0.5) * dx,
                ];
                p.push(x, [0.0; 3], m, al.density, 0.0, h, 1, 0);
            }
        }
    }
    let nr = (0.5 * d / dx).ceil() as i64;
    let zc = -0.5 * d - dx;
    for i in -nr..=nr {
        for j in -nr..=nr {
            for k in -nr..=nr {
                let o = [i as Real * dx, j as Real * dx, k as Real * dx];
                if o[0] * o[0] + o[1] * o[1] + o[2] * o[2] <= 0.25 * d * d {
                    p.push(
                        [o[0], o[1], zc + o[2]],
                        [0.0, 0.0, v],
                        m,
                        al.density,
                        0.0,
                        h,
                        0,
                        0,
                    );
                }
            }
        }
    }
    let o = Options {
        artificial_stress: Some(ArtificialStress::gray(dx)),
        ..Options::default()
    };
    Simulation::new(p, vec![mat], o)
}

/// The records of [`sphere_on_plate`] from its run.
fn sphere_records(
    s: &Simulation<3>,
    before: crate::Totals<3>,
    t: Real,
    v: Real,
    wall: Real,
) -> Vec<Record> {
    let name = "sphere_on_plate_6.7km_s";
    let pp = &s.particles;
    let n = pp.len();
    let projectile: Vec<usize> = (0..n).filter(|&i| pp.body[i] == 0).collect();
    let through =
        projectile.iter().filter(|&&i| pp.x[i][2] > t).count() as Real / projectile.len() as Real;
    let behind: Vec<Real> = (0..n)
        .filter(|&i| pp.x[i][2] > t)
        .map(|i| pp.v[i][2])
        .collect();
    let leading = if behind.is_empty() {
        Real::NAN
    } else {
        let mut b = behind;
        b.sort_by(Real::total_cmp);
        b[((b.len() - 1) as Real * 0.99) as usize]
    };
    let failed = (0..n)
        .filter(|&i| pp.body[i] == 1 && pp.damage[i] >= 1.0)
        .count();
    let mut r = vec![
        record(
            name,
            "leading_edge_velocity_over_v",
            leading / v,
            1.0,
            0.1,
            false,
            n,
            wall,
        ),
        Record {
            name,
            quantity: "projectile_fraction_behind_the_sheet",
            measured: through,
            reference: 0.9,
            tolerance: 0.0,
            relative: false,
            passed: through > 0.9,
            particles: n,
            wall_time_s: wall,
        },
        Record {
            name,
            quantity: "failed_sheet_particles (reported)",
            measured: failed as Real,
            reference: 0.0,
            tolerance: Real::INFINITY,
            relative: false,
            passed: true,
            particles: n,
            wall_time_s: wall,
        },
    ];
    r.extend(conservation(
        name,
        before,
        s,
        before.momentum[2],
        1e-3,
        wall,
    ));
    r
}

/// The benchmark block (also used by the allocation and thread-count tests): per_side^D
/// particles at spacing 1/per_side, h = 1.3 dx, with a gentle shear and compression velocity
/// field so the viscosity and the stress rate are exercised. As a gas (ideal, gamma 1.4, e = 1)
/// or as a cold elastic-plastic solid at its reference density (Mie-Grueneisen, G 0.3, von
/// Mises 0.01, tension cut-off -0.1) with artificial stress: the target case.
pub fn block<const D: usize>(per_side: usize, solid: bool) -> Result<Simulation<D>, SphError> {
    let dx = 1.0 / per_side as Real;
    let n = per_side.pow(D as u32);
    let mut p = Particles::<D>::default();
    for k in 0..n {
        let mut x = [0.0; D];
        let mut rem = k;
        for c in x.iter_mut() {
            *c = ((rem % per_side) as Real + 0.5) * dx;
            rem /= per_side;
        }
        let mut v = [0.0; D];
        v[0] = 0.01 * (6.0 * x[D - 1]).sin() - 0.01 * x[0];
        let e = if solid { 0.0 } else { 1.0 };
        p.push(x, v, dx.powi(D as i32), 1.0, e, 1.3 * dx, 0, 0);
    }
    let mut mat = SphMaterial::fluid("gas", Eos::IdealGas { gamma: 1.4 }, (1e-3, 1e3));
    let mut o = Options::default();
    if solid {
        mat = SphMaterial {
            name: "solid",
            eos: Eos::MieGruneisen {
                rho0: 1.0,
                c0: 1.0,
                s: 1.3,
                gamma0: 2.0,
                p_min: -0.1,
            },
            density_bounds: (0.1, 10.0),
            strength: Some(Strength {
                shear_modulus: 0.3,
                yield_model: Yield::VonMises(0.01),
                damage: None,
            }),
        };
        o.artificial_stress = Some(ArtificialStress::gray(dx));
    }
    Simulation::new(p, vec![mat], o)
}

/// Every case, to run one at a time (a caller can report each as it finishes); `quick` leaves
/// out the heavy cases (3-D Sedov, the Taylor bar, the 2-D plate, the sphere on a sheet) and runs
/// the rings coarser.
pub fn cases(quick: bool) -> Vec<Case> {
    let ring_dx = if quick { 0.2 } else { 0.1 };
    let mut c: Vec<Case> = vec![
        ("sod", Box::new(|| sod(800).map(|r| r.0))),
        ("sod_convergence", Box::new(sod_convergence)),
        ("noh_planar", Box::new(noh)),
        ("al_plate_impact", Box::new(plate_impact)),
        ("elastic_wave", Box::new(elastic_wave)),
        ("plastic_yield", Box::new(plastic_yield)),
        ("two_materials", Box::new(two_materials)),
        ("spall_cutoff", Box::new(spall)),
        ("jc_damage_spall", Box::new(jc_damage_spall)),
        ("rubber_rings", Box::new(move || rubber_rings(ring_dx))),
    ];
    if !quick {
        c.push(("sedov_3d", Box::new(|| sedov(30))));
        c.push(("taylor_bar", Box::new(|| taylor_bar(0.8e-3))));
        c.push(("oscillating_plate", Box::new(oscillating_plate)));
        c.push(("sphere_on_plate", Box::new(|| sphere_on_plate(0.25e-3))));
    }
    c
}
