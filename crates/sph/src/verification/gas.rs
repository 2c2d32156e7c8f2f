//! Gas-dynamics cases: Sod, planar Noh, the 3-D Sedov-Taylor blast.

use super::*;

/// Sod's initial state: `n` equal-mass particles per unit length on [-0.5, 0.5] at (1, 1), an
/// eighth as many on [0.5, 1.5] at (0.125, 0.1); summation density, adaptive h = 2 (m/rho).
pub fn sod_setup(n: usize) -> Result<Simulation<1>, SphError> {
    let dx = 1.0 / n as Real;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        p.add(ParticleInit {
            x: [-0.5 + (i as Real + 0.5) * dx],
            v: [0.0],
            mass: dx,
            rho: 1.0,
            e: 2.5,
            h: 2.0 * dx,
            body: BodyId(0),
            material: MaterialId(0),
        });
    }
    for j in 0..n / 8 {
        let dxr = 8.0 * dx;
        p.add(ParticleInit {
            x: [0.5 + (j as Real + 0.5) * dxr],
            v: [0.0],
            mass: dx,
            rho: 0.125,
            e: 2.0,
            h: 2.0 * dxr,
            body: BodyId(1),
            material: MaterialId(0),
        });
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
        name: "sod_convergence".into(),
        quantity: "L1(rho) ratio 400 -> 800".into(),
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
        p.add(ParticleInit {
            x: [x],
            v: [-x.signum()],
            mass: dx,
            rho: 1.0,
            e: 1e-6,
            h: 2.0 * dx,
            body: BodyId(0),
            material: MaterialId(0),
        });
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

/// The 3-D Sedov-Taylor blast (Sedov 1959; xi0 = 1.15 for gamma 5/3 in 3-D): E = 1 in the particles within 1.5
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
        p.add(ParticleInit {
            x,
            v: [0.0; 3],
            mass: dx.powi(3),
            rho: 1.0,
            e: 1e-8,
            h: 1.3 * dx,
            body: BodyId(0),
            material: MaterialId(0),
        });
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
            name: "sedov_3d".into(),
            quantity: "peak_shell_density (reported)".into(),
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
