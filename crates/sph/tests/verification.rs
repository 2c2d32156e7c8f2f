//! Verification problems (sph-reference section 2), each with its number, tolerance and source,
//! in an optimised build. Conservation is checked in every one.

use ricochet_materials::MaterialLibrary;
use ricochet_sph::analytic::{noh_planar, symmetric_impact, Gas, Riemann};
use ricochet_sph::{Eos, Options, Particles, Simulation, SphError, SphMaterial};

fn gas(gamma: f64) -> SphMaterial {
    SphMaterial::fluid("gas", Eos::IdealGas { gamma }, (1e-6, 1e6))
}

/// Sod on [-0.5, 1.5], diaphragm at 0.5; `n` particles per unit length on the left, equal
/// masses (so 1/8 of the spacing density on the right).
fn sod(n: usize) -> Simulation<1> {
    let dx = 1.0 / n as f64;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        p.push(
            [-0.5 + (i as f64 + 0.5) * dx],
            [0.0],
            dx,
            1.0,
            1.0 / (0.4 * 1.0),
            2.0 * dx,
            0,
            0,
        );
    }
    for j in 0..n / 8 {
        let dxr = 8.0 * dx;
        p.push(
            [0.5 + (j as f64 + 0.5) * dxr],
            [0.0],
            dx,
            0.125,
            0.1 / (0.4 * 0.125),
            2.0 * dxr,
            1,
            0,
        );
    }
    let o = Options {
        adaptive_h: Some(2.0),
        ..Options::default()
    };
    let mut s = Simulation::new(p, vec![gas(1.4)], o).unwrap();
    // A density step the kernel can represent (summation), and the pressure step of the problem.
    s.density_by_summation();
    for i in 0..s.particles.len() {
        let p0 = if s.particles.x[i][0] < 0.5 { 1.0 } else { 0.1 };
        s.particles.e[i] = p0 / (0.4 * s.particles.rho[i]);
    }
    s
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

struct SodResult {
    p_star: f64,
    u_star: f64,
    shock: f64,
    l1_rho: f64,
}

fn run_sod(n: usize) -> (Simulation<1>, SodResult) {
    let mut s = sod(n);
    let before = s.totals();
    s.run_until(0.2).unwrap();
    let after = s.totals();
    // Conservation: momentum to round-off (it starts at zero), energy within 1e-3 (the
    // integrator's error; AV heating is in the energy equation).
    let scale: f64 = s
        .particles
        .v
        .iter()
        .zip(&s.particles.mass)
        .map(|(v, m)| m * v[0].abs())
        .sum();
    assert!(
        after.momentum[0].abs() < 1e-12 * scale,
        "{:?}",
        after.momentum
    );
    assert!(((after.energy() - before.energy()) / before.energy()).abs() < 1e-3);
    let exact = Riemann::solve(
        Gas {
            rho: 1.0,
            u: 0.0,
            p: 1.0,
        },
        Gas {
            rho: 0.125,
            u: 0.0,
            p: 0.1,
        },
        1.4,
    );
    let pp = &s.particles;
    let pick = |lo: f64, hi: f64, f: &dyn Fn(usize) -> f64| {
        median(
            (0..pp.len())
                .filter(|&i| pp.x[i][0] > lo && pp.x[i][0] < hi)
                .map(f)
                .collect(),
        )
    };
    let p_star = pick(0.52, 0.65, &|i| s.p[i]);
    let u_star = pick(0.52, 0.82, &|i| pp.v[i][0]);
    // The shock: rightmost crossing of the mean of the post- and pre-shock densities.
    let (_, rr) = exact.star_densities();
    let mid = 0.5 * (rr + 0.125);
    let mut order: Vec<usize> = (0..pp.len()).collect();
    order.sort_by(|&a, &b| pp.x[a][0].total_cmp(&pp.x[b][0]));
    let mut shock = f64::NAN;
    for w in order.windows(2).rev() {
        let (a, b) = (w[0], w[1]);
        if pp.rho[a] >= mid && pp.rho[b] < mid {
            let f = (pp.rho[a] - mid) / (pp.rho[a] - pp.rho[b]);
            shock = pp.x[a][0] + f * (pp.x[b][0] - pp.x[a][0]);
            break;
        }
    }
    // L1 density error over [0, 1] (particle-weighted by spacing ~ m / rho).
    let (mut l1, mut len) = (0.0, 0.0);
    for &i in &order {
        let x = pp.x[i][0];
        if (0.0..=1.0).contains(&x) {
            let w = pp.mass[i] / pp.rho[i];
            l1 += w * (pp.rho[i] - exact.sample((x - 0.5) / 0.2).rho).abs();
            len += w;
        }
    }
    (
        s,
        SodResult {
            p_star,
            u_star,
            shock,
            l1_rho: l1 / len,
        },
    )
}

/// Sod (gamma 1.4, t = 0.2), sph-reference table row 1: p* = 0.30313, u* = 0.92745, shock at
/// x = 0.8504. Tolerances: p* and u* 2 %, shock position 0.01 (the smearing of a shock over
/// about 3 smoothing lengths at 800 particles per unit length). Convergence: the L1 density
/// error at 400 and 800 particles falls by at least 1.5 (shock-capturing schemes converge at
/// first order in L1, a factor 2).
#[test]
fn sod_shock_tube() {
    let (_, fine) = run_sod(800);
    assert!(
        (fine.p_star - 0.30313).abs() / 0.30313 < 0.02,
        "p* {}",
        fine.p_star
    );
    assert!(
        (fine.u_star - 0.92745).abs() / 0.92745 < 0.02,
        "u* {}",
        fine.u_star
    );
    assert!((fine.shock - 0.8504).abs() < 0.01, "shock {}", fine.shock);
    let (_, coarse) = run_sod(400);
    let rate = coarse.l1_rho / fine.l1_rho;
    assert!(
        rate > 1.5,
        "L1 {} -> {} (ratio {rate})",
        coarse.l1_rho,
        fine.l1_rho
    );
    eprintln!(
        "sod: p* {:.5} u* {:.5} shock {:.4}; L1(rho) {:.5} at 400, {:.5} at 800 (ratio {rate:.2})",
        fine.p_star, fine.u_star, fine.shock, coarse.l1_rho, fine.l1_rho
    );
}

/// Planar Noh (gamma 5/3, t = 0.6), sph-reference table row 2: post-shock density 4, shock at
/// x = 0.2. Tolerances: density 5 % away from the wall-heating dip at the centre, shock position
/// 0.01.
#[test]
fn noh_planar_implosion() {
    let n = 400;
    let dx = 2.0 / n as f64;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        let x = -1.0 + (i as f64 + 0.5) * dx;
        p.push([x], [-x.signum()], dx, 1.0, 1e-6, 2.0 * dx, 0, 0);
    }
    // Constant h: adaptive h without grad-h terms overshoots this 4x compression (4.33 at any
    // resolution, docs/sph.md); with h fixed the neighbour count only grows.
    let o = Options::default();
    let mut s = Simulation::new(p, vec![gas(5.0 / 3.0)], o).unwrap();
    let e0 = s.totals().energy();
    s.run_until(0.6).unwrap();
    let (rho_post, _, us) = noh_planar(5.0 / 3.0, 1.0, 1.0);
    let pp = &s.particles;
    let plateau = median(
        (0..n)
            .filter(|&i| (0.05..0.15).contains(&pp.x[i][0].abs()))
            .map(|i| pp.rho[i])
            .collect(),
    );
    assert!(
        (plateau - rho_post).abs() / rho_post < 0.05,
        "plateau {plateau}"
    );
    let mid = 0.5 * (1.0 + rho_post);
    let shock = (0..n)
        .filter(|&i| pp.x[i][0] > 0.0 && pp.rho[i] > mid)
        .map(|i| pp.x[i][0])
        .fold(0.0, f64::max);
    assert!((shock - us * 0.6).abs() < 0.01, "shock {shock}");
    let t = s.totals();
    assert!(t.momentum[0].abs() < 1e-12 * t.mass);
    assert!(
        ((t.energy() - e0) / e0).abs() < 1e-3,
        "{} vs {e0}",
        t.energy()
    );
    eprintln!("noh: plateau {plateau:.4}, shock {shock:.4}");
}

/// Symmetric Al 6061-T6 plate impact at 6.2 km/s (Steinberg set, the material file):
/// P = rho0 U_s u_p = 80.27 GPa, U_s = 9.58 km/s. Tolerances from the issue: pressure plateau 3 %,
/// shock speed 2 %. 400 particles per 10 mm plate.
#[test]
fn symmetric_aluminium_plate_impact() {
    let lib = MaterialLibrary::embedded().unwrap();
    let al = lib.get("al6061-t6").unwrap();
    let eos = Eos::mie_gruneisen(al, f64::NEG_INFINITY);
    let mat = SphMaterial::fluid("al6061-t6", eos, (0.2 * al.density, 3.0 * al.density));
    let (n, len) = (400, 0.01);
    let dx = len / n as f64;
    let mut p = Particles::<1>::default();
    for i in 0..2 * n {
        let x = -len + (i as f64 + 0.5) * dx;
        let (v, body) = if x < 0.0 { (3100.0, 0) } else { (-3100.0, 1) };
        p.push(
            [x],
            [v],
            al.density * dx,
            al.density,
            0.0,
            1.3 * dx,
            body,
            0,
        );
    }
    let mut s = Simulation::new(p, vec![mat], Options::default()).unwrap();
    let (up, us, p_ref, _) = symmetric_impact(al.density, al.eos.c0, al.eos.s, 6200.0);
    let front = |s: &Simulation<1>| {
        // The shock front in the target: rightmost particle above half the plateau pressure.
        (0..s.particles.len())
            .filter(|&i| s.particles.x[i][0] > 0.0 && s.p[i] > 0.5 * p_ref)
            .map(|i| s.particles.x[i][0])
            .fold(0.0, f64::max)
    };
    let e0 = s.totals().energy();
    s.run_until(0.4e-6).unwrap();
    let x1 = front(&s);
    s.run_until(0.8e-6).unwrap();
    let x2 = front(&s);
    let lab = (x2 - x1) / 0.4e-6;
    let us_measured = lab + up;
    let pp = &s.particles;
    let plateau = median(
        (0..pp.len())
            .filter(|&i| pp.x[i][0].abs() < 2e-3)
            .map(|i| s.p[i])
            .collect(),
    );
    assert!(
        (plateau - p_ref).abs() / p_ref < 0.03,
        "plateau {} GPa vs {}",
        plateau / 1e9,
        p_ref / 1e9
    );
    assert!(
        (us_measured - us).abs() / us < 0.02,
        "U_s {us_measured} vs {us}"
    );
    let t = s.totals();
    assert!(t.momentum[0].abs() < 1e-12 * t.mass * 3100.0);
    assert!(((t.energy() - e0) / e0).abs() < 1e-3);
    eprintln!(
        "plate impact: P {:.2} GPa (ref {:.2}), U_s {:.3} km/s (ref {:.3})",
        plateau / 1e9,
        p_ref / 1e9,
        us_measured / 1e3,
        us / 1e3
    );
}

/// The thread count changes only the order of sums: one thread and the default pool agree to
/// round-off.
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = sod(400);
            s.run_until(0.05).unwrap();
            s
        })
    };
    let (a, b) = (run(1), run(4));
    assert_eq!(a.steps, b.steps);
    for i in 0..a.particles.len() {
        assert!((a.particles.rho[i] - b.particles.rho[i]).abs() <= 1e-12 * a.particles.rho[i]);
        assert!((a.particles.x[i][0] - b.particles.x[i][0]).abs() <= 1e-12);
    }
}

/// A NaN, a collapsing time step and a density out of bounds each stop the run with the
/// particle, its body and the quantity named.
#[test]
fn blow_ups_stop_the_run_and_say_where() {
    let mut s = sod(200);
    s.run_until(0.01).unwrap();
    s.particles.e[17] = f64::NAN;
    match s.step().unwrap_err() {
        SphError::Blowup { particle, body, .. } => assert_eq!((particle, body), (17, 0)),
        e => panic!("{e}"),
    }
    let mut s = sod(200);
    s.options.dt_min = 1.0;
    let e = s.step().unwrap_err();
    assert!(matches!(e, SphError::TimeStepCollapse { .. }), "{e}");
    assert!(e.to_string().contains("particle"), "{e}");
    let mut s = sod(200);
    s.materials[0].density_bounds = (0.05, 0.9);
    let e = s.run_until(0.05).unwrap_err();
    match &e {
        SphError::DensityOutOfBounds {
            particle,
            body,
            density,
            ..
        } => {
            assert!(*density > 0.9);
            assert_eq!(s.particles.body[*particle], *body);
        }
        e => panic!("{e}"),
    }
    assert!(
        e.to_string().contains("body 0") && e.to_string().contains("density"),
        "{e}"
    );
}
