//! Strength in 1-D uniaxial strain, where the answers are closed-form: the elastic wave travels
//! at the longitudinal speed, and in plastic flow the deviator sits on the yield surface,
//! |S_xx| = 2Y/3 (von Mises with S_yy = S_zz = -S_xx/2).

use ricochet_materials::MaterialLibrary;
use ricochet_sph::{Eos, Options, Particles, Simulation, SphMaterial, Strength, Yield};

/// Two 10 mm Al 6061-T6 plates closing at `v` (m/s), 400 particles each, with `yield_model`.
fn plates(v: f64, yield_model: Yield) -> (Simulation<1>, f64, f64) {
    plates_n(v, yield_model, 400)
}

fn plates_n(v: f64, yield_model: Yield, n: usize) -> (Simulation<1>, f64, f64) {
    let lib = MaterialLibrary::embedded().unwrap();
    let al = lib.get("al6061-t6").unwrap();
    let g = al.shear_modulus();
    let mat = SphMaterial {
        name: "al6061-t6",
        eos: Eos::mie_gruneisen(al, f64::NEG_INFINITY),
        density_bounds: (0.5 * al.density, 2.0 * al.density),
        strength: Some(Strength {
            shear_modulus: g,
            yield_model,
            damage: None,
        }),
    };
    let len = 0.01;
    let dx = len / n as f64;
    let mut p = Particles::<1>::default();
    for i in 0..2 * n {
        let x = -len + (i as f64 + 0.5) * dx;
        let (u, body) = if x < 0.0 { (0.5 * v, 0) } else { (-0.5 * v, 1) };
        p.push(
            [x],
            [u],
            al.density * dx,
            al.density,
            0.0,
            2.0 * dx,
            body,
            0,
        );
    }
    let c_l = (al.eos.c0.powi(2) + 4.0 * g / (3.0 * al.density)).sqrt();
    (
        Simulation::new(p, vec![mat], Options::default()).unwrap(),
        c_l,
        g,
    )
}

/// The elastic front (the rightmost target particle slowed by more than half) moves at
/// c_L = sqrt(c0^2 + 4G/(3 rho)) through the target, which moves at -v/2: in the lab c_L - v/2.
/// h = 2 dx: in 1-D the M4 gradient at h = 1.3 dx over-counts by 2.2 % and the wave comes out
/// 2.4 % fast at every resolution; at h = 2 dx the sum is exact. Tolerance 2 % (the front's smearing over two smoothing lengths at 400 particles).
#[test]
fn elastic_wave_travels_at_the_longitudinal_speed() {
    let v = 20.0;
    let (mut s, c_l, _) = plates_n(v, Yield::Elastic, 400);
    let e0 = s.totals().energy();
    let front = |s: &Simulation<1>| {
        (0..s.particles.len())
            .filter(|&i| s.particles.x[i][0] > 0.0 && s.particles.v[i][0] > -0.25 * v)
            .map(|i| s.particles.x[i][0])
            .fold(0.0, f64::max)
    };
    s.run_until(0.4e-6).unwrap();
    let x1 = front(&s);
    s.run_until(0.8e-6).unwrap();
    let x2 = front(&s);
    let speed = (x2 - x1) / 0.4e-6 + 0.5 * v;
    assert!((speed - c_l).abs() / c_l < 0.02, "{speed} vs {c_l}");
    let t = s.totals();
    assert!(t.momentum[0].abs() < 1e-12 * t.mass * v);
    assert!(((t.energy() - e0) / e0).abs() < 1e-3);
    eprintln!("elastic front {speed:.1} m/s, c_L {c_l:.1} m/s");
}

/// At 600 m/s with a 0.3 GPa von Mises yield the shocked plateau flows plastically: no particle
/// leaves the yield surface, and in the plateau |S_xx| = 2Y/3 (2 %: the ringing behind the
/// shock unloads the deviator slightly, elastically).
#[test]
fn plastic_flow_sits_on_the_yield_surface() {
    let y = 0.3e9;
    let (mut s, _, _) = plates(600.0, Yield::VonMises(y));
    s.run_until(0.8e-6).unwrap();
    let pp = &s.particles;
    for i in 0..pp.len() {
        assert!(
            1.5 * pp.s[i][0][0].abs() <= y * (1.0 + 1e-9),
            "particle {i}"
        );
    }
    let mut plateau: Vec<f64> = (0..pp.len())
        .filter(|&i| pp.x[i][0].abs() < 1e-3)
        .map(|i| pp.s[i][0][0].abs())
        .collect();
    plateau.sort_by(|a, b| a.total_cmp(b));
    let m = plateau[plateau.len() / 2];
    assert!((m - 2.0 * y / 3.0).abs() / (2.0 * y / 3.0) < 0.02, "{m}");
    assert!(pp.eps_p.iter().any(|&e| e > 0.0));
    eprintln!(
        "plateau |S_xx| {:.4} GPa (2Y/3 = {:.4})",
        m / 1e9,
        2.0 * y / 3e9
    );
}
