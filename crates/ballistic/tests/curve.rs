//! The Christiansen-type fit recovers the NNO curve it is shaped after, and reports residuals.

use ricochet_ballistic::{
    fit_christiansen, whipple_limit, BallisticLimitCurve, Equation, FitOptions, Impact,
    WhippleShield,
};
use ricochet_units::{g_cm3, ksi, mm};

fn shield() -> WhippleShield {
    WhippleShield {
        bumper_thickness: mm(1.0),
        bumper_density: g_cm3(2.7),
        spacing: mm(100.0),
        wall_thickness: mm(2.5),
        wall_density: g_cm3(2.7),
        wall_yield: ksi(40.0),
    }
}

fn nno_points(vs: &[f64]) -> Vec<(f64, f64)> {
    vs.iter()
        .map(|&v| {
            let i = Impact {
                velocity: v * 1e3,
                obliquity: 0.0,
                projectile_density: g_cm3(2.8),
            };
            (
                v * 1e3,
                whipple_limit(Equation::Nno, &shield(), &i)
                    .unwrap()
                    .diameter,
            )
        })
        .collect()
}

/// NNO at normal incidence is exactly the form (exponents -12/19 and -2/3, 3 and 7 km/s): the
/// fit reproduces it to round-off, and the branch constants by hand.
#[test]
fn the_fit_recovers_nno_exactly() {
    let vs: Vec<f64> = (2..=30).map(|i| 0.5 * i as f64).collect();
    let pts = nno_points(&vs);
    let fit = fit_christiansen(&pts, &FitOptions::default()).unwrap();
    for &(v, d) in &pts {
        assert!((fit.diameter(v) - d).abs() / d < 1e-12);
    }
    assert!(fit.relative_sd.unwrap() < 1e-12);
    // k_l = ((t_w (40/40)^0.5 + t_b) / (0.6 sqrt(2.8)))^(18/19) cm at 1 km/s.
    let kl_cm = ((0.25 + 0.1) / (0.6 * 2.8f64.sqrt())).powf(18.0 / 19.0);
    assert!((fit.k_low * 100.0 - kl_cm).abs() / kl_cm < 1e-12);
    // With the transitions free, the grid finds 3 and 7 km/s.
    let free = fit_christiansen(
        &pts,
        &FitOptions {
            fit_transitions: true,
            ..FitOptions::default()
        },
    )
    .unwrap();
    assert!(
        (free.v_low - 3000.0).abs() < 1e-6 && (free.v_high - 7000.0).abs() < 1e-6,
        "{free:?}"
    );
}

/// Scattered points: residuals are reported point by point, the band widens with the scatter.
#[test]
fn scattered_points_give_residuals_and_a_band() {
    let vs = [2.0, 2.5, 4.0, 5.0, 6.0, 7.5, 9.0, 11.0];
    let noise = [0.05, -0.04, 0.03, -0.06, 0.02, 0.04, -0.03, 0.01];
    let pts: Vec<_> = nno_points(&vs)
        .into_iter()
        .zip(noise)
        .map(|((v, d), e)| (v, d * (1.0 + e)))
        .collect();
    let c = BallisticLimitCurve::new("scatter", 0.0, pts.clone())
        .with_fit(&FitOptions::default())
        .unwrap();
    let f = c.fit.as_ref().unwrap();
    assert_eq!(f.residuals.len(), pts.len());
    let s = f.relative_sd.unwrap();
    assert!(s > 0.02 && s < 0.08, "{s}");
    let (lo, hi) = c.band(6000.0, 2.0).unwrap();
    let d = c.diameter(6000.0).unwrap();
    assert!(lo < d && d < hi && ((hi - d) / d - 2.0 * s).abs() < 1e-12);
}

/// Points that cannot constrain the form are refused, naming why.
#[test]
fn bad_points_are_refused() {
    assert!(fit_christiansen(&[(1000.0, 0.001)], &FitOptions::default()).is_err());
    let only_fast = nno_points(&[8.0, 9.0, 10.0, 12.0]);
    let e = fit_christiansen(&only_fast, &FitOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("branches"), "{e}");
    let e = fit_christiansen(&[(1000.0, -1.0), (2000.0, 0.001)], &FitOptions::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("points[0]"), "{e}");
}
