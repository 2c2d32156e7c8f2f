//! The trajectory equations pinned to hand-computed values, regimes, clamps and errors.

use approx::assert_relative_eq;
use proptest::prelude::*;
use ricochet_schonberg::*;
use ricochet_units::{deg, km_s, mm, to_deg};

const C_REF: f64 = 5.35; // km/s, the Hugoniot intercept of Al 6061-T6 (Marsh 1980, LASL Shock Hugoniot Data)

fn impact(v_km_s: f64, theta_deg: f64, t_over_d: f64) -> Impact {
    Impact::new(
        deg(theta_deg),
        km_s(v_km_s),
        km_s(C_REF),
        mm(t_over_d),
        mm(1.0),
    )
    .unwrap()
}

/// Physics-reference 1.3, table of the printed forms (C = 5.35 km/s), quoted to 0.1 deg:
/// (V km/s, theta deg, t/d, gamma1 with 0.417, gamma1 with 0.471, alpha_c printed).
const TABLE: [(f64, f64, f64, f64, f64, f64); 8] = [
    (6.5, 30.0, 0.2, 27.9, 31.5, 4.5),
    (6.5, 45.0, 0.1, 56.2, 63.5, 18.6),
    (6.5, 45.0, 0.2, 40.0, 45.2, 12.9),
    (6.5, 45.0, 0.4, 28.5, 32.1, 8.9),
    (6.5, 60.0, 0.2, 49.3, 55.7, 52.3),
    (6.5, 75.0, 0.2, 53.2, 60.0, 543.0),
    (5.0, 75.0, 0.4, 35.6, 40.2, 291.0),
    (8.0, 75.0, 0.1, 78.3, 88.5, 963.0),
];

#[test]
fn raw_formulas_match_the_reference_table() {
    let printed = coefficient_set("printed").unwrap();
    let alt = coefficient_set("a0.471").unwrap();
    for (v, th, td, g417, g471, ac) in TABLE {
        let i = impact(v, th, td);
        let a = trajectory_angles(&i, printed);
        let b = trajectory_angles(&i, alt);
        assert_relative_eq!(to_deg(a.transmitted_raw), g417, epsilon = 0.06);
        assert_relative_eq!(to_deg(b.transmitted_raw), g471, epsilon = 0.06);
        // The table rounds the large ricochet values to whole degrees.
        assert_relative_eq!(to_deg(a.ricochet_raw), ac, epsilon = 0.06f64.max(ac * 2e-3));
    }
}

#[test]
fn guards_clamp_to_incidence_and_specular_angle() {
    let printed = coefficient_set("printed").unwrap();
    for (v, th, td, g417, _, ac) in TABLE {
        let a = trajectory_angles(&impact(v, th, td), printed);
        let g = to_deg(a.transmitted);
        let r = to_deg(a.ricochet);
        assert!(g <= th + 1e-12 && r <= 90.0 - th + 1e-12);
        assert_eq!(
            a.warnings.contains(Warning::TransmittedClamped),
            g417 > th,
            "{v} {th} {td}"
        );
        assert_eq!(
            a.warnings.contains(Warning::RicochetClamped),
            ac > 90.0 - th
        );
        if g417 > th {
            assert_relative_eq!(g, th, max_relative = 1e-12);
        }
        if ac > 90.0 - th {
            assert_relative_eq!(r, 90.0 - th, max_relative = 1e-12);
        }
    }
    // 0.471 at 30 deg, t/d 0.2 gives 31.5 deg raw: clamped to 30.
    let b = trajectory_angles(&impact(6.5, 30.0, 0.2), coefficient_set("a0.471").unwrap());
    assert_relative_eq!(to_deg(b.transmitted), 30.0, max_relative = 1e-12);
    assert!(b.warnings.contains(Warning::TransmittedClamped));
    assert!(b
        .warning_messages()
        .iter()
        .any(|m| m.contains("clamped") && m.contains("31.5")));
}

/// Hand evaluation of eq. (1) at a point inside every data range: V 6.23, C 5.0, theta 50,
/// t/d 0.24: 50 * 0.417 * 1.246^0.228 * cos(50)^0.225 * 0.24^-0.491 = 40.00 deg (python, 4 digits).
#[test]
fn hand_value_inside_data_range_has_no_warnings() {
    let i = Impact::new(deg(50.0), km_s(6.23), km_s(5.0), mm(1.2), mm(5.0)).unwrap();
    let a = trajectory_angles(&i, coefficient_set("printed").unwrap());
    let hand = 50.0
        * 0.417
        * (6.23f64 / 5.0).powf(0.228)
        * deg(50.0).cos().powf(0.225)
        * 0.24f64.powf(-0.491);
    assert_relative_eq!(to_deg(a.transmitted), hand, max_relative = 1e-12);
    assert_relative_eq!(hand, 40.00, epsilon = 0.01);
    assert_eq!(a.regime, Regime::TransmissionAndRicochet);
    assert!(a.warnings.is_empty(), "{:?}", a.warning_messages());
}

#[test]
fn regimes_switch_at_45_and_75_degrees() {
    assert_eq!(Regime::of(deg(0.0)), Regime::Transmission);
    assert_eq!(Regime::of(deg(44.999)), Regime::Transmission);
    assert_eq!(Regime::of(deg(45.0)), Regime::TransmissionAndRicochet);
    assert_eq!(Regime::of(deg(74.999)), Regime::TransmissionAndRicochet);
    assert_eq!(Regime::of(deg(75.0)), Regime::Ricochet);
    assert_eq!(Regime::of(deg(89.9)), Regime::Ricochet);
    assert_eq!(
        Regime::TransmissionAndRicochet.name(),
        "transmission_and_ricochet"
    );
}

#[test]
fn data_range_warnings() {
    let p = coefficient_set("printed").unwrap();
    let w = |v, th, td| trajectory_angles(&impact(v, th, td), p).warnings;
    assert!(w(4.0, 50.0, 0.3).contains(Warning::VelocityOutsideData));
    assert!(!w(5.0, 50.0, 0.3).contains(Warning::VelocityOutsideData));
    assert!(w(6.0, 20.0, 0.3).contains(Warning::IncidenceOutsideData));
    assert!(w(6.0, 80.0, 0.3).contains(Warning::IncidenceOutsideData));
    assert!(w(6.0, 40.0, 0.3).is_empty());
    assert!(w(6.0, 50.0, 0.05).contains(Warning::ThicknessRatioOutsideData));
    assert!(w(6.0, 50.0, 0.6).contains(Warning::ThicknessRatioOutsideData));
    // The ricochet range starts at 45: no ricochet-range warning below, where there is no ricochet.
    assert!(!w(6.0, 40.0, 0.3).contains(Warning::RicochetIncidenceOutsideData));
    assert!(w(6.0, 80.0, 0.3).contains(Warning::RicochetIncidenceOutsideData));
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let e = |r: Result<Impact, TrajectoryError>| r.unwrap_err().to_string();
    let ok = (deg(30.0), km_s(6.0), km_s(5.0), mm(1.0), mm(5.0));
    assert!(e(Impact::new(f64::NAN, ok.1, ok.2, ok.3, ok.4)).contains("incidence"));
    assert!(e(Impact::new(deg(90.0), ok.1, ok.2, ok.3, ok.4)).contains("[0, 90) deg"));
    assert!(e(Impact::new(deg(-1.0), ok.1, ok.2, ok.3, ok.4)).contains("incidence"));
    assert!(e(Impact::new(ok.0, -1.0, ok.2, ok.3, ok.4)).contains("velocity"));
    assert!(e(Impact::new(ok.0, ok.1, f64::INFINITY, ok.3, ok.4)).contains("sound_speed"));
    assert!(e(Impact::new(ok.0, ok.1, ok.2, -1e-3, ok.4)).contains("thickness"));
    assert!(e(Impact::new(ok.0, ok.1, ok.2, 0.0, ok.4)).contains("thickness"));
    assert!(e(Impact::new(ok.0, ok.1, ok.2, ok.3, -5e-3)).contains("diameter"));
    assert!(e(Impact::new(ok.0, ok.1, ok.2, ok.3, f64::NAN)).contains("diameter"));
    assert!(coefficient_set("nope")
        .unwrap_err()
        .to_string()
        .contains("printed"));
}

#[test]
fn normal_incidence_is_undeflected() {
    let i = Impact::new(0.0, km_s(6.0), km_s(5.0), mm(1.0), mm(5.0)).unwrap();
    let a = trajectory_angles(&i, coefficient_set("printed").unwrap());
    assert_eq!(a.transmitted, 0.0);
    assert_eq!(a.ricochet, 0.0);
    assert_eq!(a.regime, Regime::Transmission);
}

fn positive() -> impl Strategy<Value = f64> {
    // Any positive finite f64, spread over the whole exponent range.
    (-300.0f64..300.0, 1.0f64..10.0).prop_map(|(e, m)| m * 10f64.powf(e))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// Over the whole finite input space: no panic, no NaN or inf, guards always hold.
    #[test]
    fn no_nan_and_guards_hold_everywhere(
        theta in 0.0f64..std::f64::consts::FRAC_PI_2,
        v in positive(), c in positive(), t in positive(), d in positive(),
        alt in proptest::bool::ANY,
    ) {
        let i = Impact::new(theta, v, c, t, d).unwrap();
        let set = coefficient_set(if alt { "a0.471" } else { "printed" }).unwrap();
        let a = trajectory_angles(&i, set);
        prop_assert!(a.transmitted.is_finite() && a.ricochet.is_finite());
        prop_assert!(a.transmitted_raw.is_finite() && a.ricochet_raw.is_finite());
        prop_assert!(a.transmitted >= 0.0 && a.transmitted <= theta);
        prop_assert!(a.ricochet >= 0.0 && a.ricochet <= std::f64::consts::FRAC_PI_2 - theta + 1e-15);
        for m in a.warning_messages() { prop_assert!(!m.is_empty()); }
    }

    /// Any f64 at all (NaN, inf, negative, huge): `Impact::new` either errors or yields finite angles.
    #[test]
    fn arbitrary_f64_inputs_never_panic(
        theta in proptest::num::f64::ANY, v in proptest::num::f64::ANY,
        c in proptest::num::f64::ANY, t in proptest::num::f64::ANY, d in proptest::num::f64::ANY,
    ) {
        if let Ok(i) = Impact::new(theta, v, c, t, d) {
            let a = trajectory_angles(&i, coefficient_set("printed").unwrap());
            prop_assert!(a.transmitted.is_finite() && a.ricochet.is_finite());
        }
    }

    /// gamma1 grows with V/C and falls with t/d (the signs of the exponents), until clamped.
    #[test]
    fn transmitted_angle_monotone(theta in 1.0f64..74.0, td in 0.1f64..0.5, v in 3.0f64..8.0) {
        let p = coefficient_set("printed").unwrap();
        let g = |v: f64, td: f64| trajectory_angles(&impact(v, theta, td), p).transmitted;
        prop_assert!(g(v + 0.5, td) >= g(v, td));
        prop_assert!(g(v, td + 0.05) <= g(v, td));
    }
}
