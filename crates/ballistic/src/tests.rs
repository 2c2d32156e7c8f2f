//! The equations against worked values: NNO (Christiansen 1993; NASA/TM-2009-214785) and
//! Christiansen & Kerr (2001) evaluated by hand, and pyBLOSSUM's stored results (1e-4 relative
//! for the exact-interpolation form: the stored results' five figures).

use super::*;
use ricochet_units::{deg, g_cm3, ksi, mm};

fn shield(tb_mm: f64, tw_mm: f64, s_mm: f64, sigma_ksi: f64) -> WhippleShield {
    WhippleShield {
        bumper_thickness: mm(tb_mm),
        bumper_density: g_cm3(2.7),
        spacing: mm(s_mm),
        wall_thickness: mm(tw_mm),
        wall_density: g_cm3(2.7),
        wall_yield: ksi(sigma_ksi),
    }
}

fn impact(v_km_s: f64, angle: f64, rho_p: f64) -> Impact {
    Impact {
        velocity: v_km_s * 1e3,
        obliquity: deg(angle),
        projectile_density: g_cm3(rho_p),
    }
}

fn nno_cm(s: &WhippleShield, v: f64, angle: f64) -> f64 {
    whipple_limit(Equation::Nno, s, &impact(v, angle, 2.8))
        .unwrap()
        .diameter
        * 100.0
}

/// Physics-reference 2.5: t_b 1 mm, t_w 2.5 mm, S 100 mm, 40 ksi, rho_p 2.8, rho_b 2.7.
/// 0.4453 cm at 6.5 km/s and 0 deg (exact interpolation), and the whole table (4 figures).
#[test]
fn nno_worked_example_table() {
    let s = shield(1.0, 2.5, 100.0, 40.0);
    assert!((nno_cm(&s, 6.5, 0.0) - 0.44533).abs() / 0.44533 < 1e-4);
    let table: [(f64, [f64; 5]); 8] = [
        (1.0, [0.3685, 0.4624, 0.6369, 1.1009, 1.4356]),
        (2.0, [0.2378, 0.2985, 0.4111, 0.7106, 0.9266]),
        (3.0, [0.1841, 0.2311, 0.3182, 0.5500, 0.7173]),
        (5.0, [0.3334, 0.3013, 0.2861, 0.3984, 0.5195]),
        (6.5, [0.4453, 0.3895, 0.3462, 0.3630, 0.4402]),
        (7.0, [0.4826, 0.4190, 0.3663, 0.3710, 0.4200]),
        (10.0, [0.3805, 0.4188, 0.4794, 0.4188, 0.4367]),
        (15.0, [0.2904, 0.3196, 0.3659, 0.4610, 0.4717]),
    ];
    for (v, row) in table {
        for (a, want) in [0.0, 30.0, 45.0, 60.0, 75.0].into_iter().zip(row) {
            let got = nno_cm(&s, v, a);
            // The table is printed to 4 figures: half a unit of the last one.
            assert!(
                (got - want).abs() <= 0.5e-4 + 1e-9,
                "{v} km/s {a} deg: {got} vs {want}"
            );
        }
    }
    // With rho_p = 2.7: 0.4509 cm (NNO of Christiansen 1993 evaluated by hand at the same point).
    let d = whipple_limit(Equation::Nno, &s, &impact(6.5, 0.0, 2.7))
        .unwrap()
        .diameter;
    assert!((d * 100.0 - 0.4509).abs() < 0.5e-4);
}

/// Physics-reference 2.5, second vector (pyBLOSSUM's BLC example at 45 deg), 5 figures.
#[test]
fn nno_45_degree_curve_vector() {
    let s = shield(1.0, 4.0, 100.0, 40.0);
    let v = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 10.0, 12.0, 15.0];
    let want = [
        0.89296, 0.57638, 0.44616, 0.37203, 0.39886, 0.45221, 0.50556, 0.55891, 0.65582, 0.58076,
        0.50049,
    ];
    for (v, w) in v.into_iter().zip(want) {
        let got = nno_cm(&s, v, 45.0);
        assert!((got - w).abs() / w < 1e-4, "{v}: {got} vs {w}");
    }
}

/// JSC shot A1467 as the pyBLOSSUM Whipple database records it (rho_p 2.796, rho_b 2.713, 36 ksi): NNO
/// 0.27058 cm (1e-4 relative: pyBLOSSUM's stored NNO result to its 5 figures).
#[test]
fn shot_a1467() {
    let s = WhippleShield {
        bumper_thickness: mm(2.03),
        bumper_density: g_cm3(2.713),
        spacing: mm(19.8),
        wall_thickness: mm(2.03),
        wall_density: g_cm3(2.713),
        wall_yield: ksi(36.0),
    };
    let i = impact(6.1, 45.0, 2.796);
    let nno = whipple_limit(Equation::Nno, &s, &i).unwrap();
    assert!((nno.diameter * 100.0 - 0.27058).abs() / 0.27058 < 1e-4);
    assert_eq!(nno.regime, Some(Regime::Shatter));
}

/// pyBLOSSUM's stored curve for this configuration (`results/result-A1466.csv`: rho_p 2.8,
/// rho_b = rho_w 2.7, 36 ksi, t_b = t_w 0.203 cm, S 1.98 cm, 45 deg): its NNO and its "modNNO"
/// (Christiansen-Kerr with the reversed k_h rule), to 1e-9 relative. The physics reference's
/// 0.33987 cm for A1467 does not follow from the inputs it lists (they give 0.33761); the stored
/// file is the checkable vector.
#[test]
fn pyblossum_stored_curve() {
    let s = WhippleShield {
        bumper_thickness: mm(2.03),
        bumper_density: g_cm3(2.7),
        spacing: mm(19.8),
        wall_thickness: mm(2.03),
        wall_density: g_cm3(2.7),
        wall_yield: ksi(36.0),
    };
    let rows = [
        (1.0, 0.7152393468389384, 0.8474871578302791),
        (3.0000000000000004, 0.3573647056096133, 0.40742932974058893),
        (6.1, 0.27045878333352763, 0.3365375788852282),
        (10.0, 0.2348080714621479, 0.507628339485541),
    ];
    for (v, nno, ck) in rows {
        let i = impact(v, 45.0, 2.8);
        let a = whipple_limit(Equation::Nno, &s, &i).unwrap().diameter * 100.0;
        let b = whipple_limit(Equation::ChristiansenKerr(KhRule::Reversed), &s, &i)
            .unwrap()
            .diameter
            * 100.0;
        assert!((a - nno).abs() / nno < 1e-9, "{v}: {a} vs {nno}");
        assert!((b - ck).abs() / ck < 1e-9, "{v}: {b} vs {ck}");
    }
}

/// The regimes meet: continuity at V_n = 3 and 7 km/s, at several obliquities.
#[test]
fn regimes_are_continuous_at_their_boundaries() {
    let s = shield(1.0, 2.5, 100.0, 40.0);
    for eq in [
        Equation::Nno,
        Equation::ChristiansenKerr(KhRule::Printed),
        Equation::ChristiansenKerr(KhRule::Reversed),
    ] {
        for a in [0.0, 30.0, 45.0, 60.0] {
            let c = deg(a).cos();
            let lo = if eq == Equation::Nno {
                3.0 / c
            } else {
                3.0 / c.powf(1.5)
            };
            for vb in [lo, 7.0 / c] {
                let d = |v: f64| whipple_limit(eq, &s, &impact(v, a, 2.8)).unwrap().diameter;
                let (below, above) = (d(vb * (1.0 - 1e-9)), d(vb * (1.0 + 1e-9)));
                assert!(
                    (below - above).abs() / below < 1e-6,
                    "{eq:?} {a} deg at {vb}"
                );
            }
        }
    }
}

/// Above 65 deg the Whipple equations hold the 65 deg value, and say so.
#[test]
fn obliquity_clamp() {
    let s = shield(1.0, 2.5, 100.0, 40.0);
    for v in [2.0, 6.5, 12.0] {
        let d65 = whipple_limit(Equation::Nno, &s, &impact(v, 65.0, 2.8)).unwrap();
        let d75 = whipple_limit(Equation::Nno, &s, &impact(v, 75.0, 2.8)).unwrap();
        assert_eq!(d65.diameter, d75.diameter);
        assert!(d75.warnings.contains(&Warning::ObliquityClamped));
        assert!(!d65.warnings.contains(&Warning::ObliquityClamped));
    }
}

/// Physics-reference 2.2: 0.25 cm 6061-T6 (BHN 95, 2.713, C 5.1 km/s), Al 2.8 at 0 deg.
#[test]
fn cour_palais_single_wall_example() {
    let wall = |failure| SingleWall {
        thickness: mm(2.5),
        density: g_cm3(2.713),
        brinell: 95.0,
        sound_speed: 5100.0,
        failure,
    };
    let d = |v: f64, f| {
        single_wall_limit(&wall(f), &impact(v, 0.0, 2.8))
            .unwrap()
            .diameter
            * 100.0
    };
    // Table values to 3 figures.
    assert!((d(5.0, WallFailure::Perforation) - 0.0941).abs() < 0.5e-4);
    assert!((d(7.0, WallFailure::Perforation) - 0.0761).abs() < 0.5e-4);
    assert!((d(7.0, WallFailure::DetachedSpall) - 0.0629).abs() < 0.5e-4);
    assert!((d(10.0, WallFailure::Perforation) - 0.0607).abs() < 0.5e-4);
    let r = single_wall_limit(&wall(WallFailure::Perforation), &impact(10.0, 0.0, 2.8)).unwrap();
    assert!(r.warnings.contains(&Warning::VelocityOutsideData));
}

/// Outside the validated envelope a result carries a warning; non-physical input is an error
/// naming the field.
#[test]
fn warnings_and_errors() {
    let s = shield(1.0, 2.5, 100.0, 40.0);
    let r = whipple_limit(Equation::Nno, &s, &impact(12.0, 0.0, 2.8)).unwrap();
    assert!(r.warnings.contains(&Warning::VelocityOutsideData));
    let r = whipple_limit(Equation::Nno, &s, &impact(6.5, 0.0, 2.8)).unwrap();
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let tiny = shield(1.0, 2.5, 5.0, 40.0);
    let r = whipple_limit(Equation::Nno, &tiny, &impact(8.0, 0.0, 2.8)).unwrap();
    assert!(r.warnings.contains(&Warning::SmallStandoffRatio));
    for (sh, im, field) in [
        (
            shield(0.0, 2.5, 100.0, 40.0),
            impact(6.5, 0.0, 2.8),
            "bumper_thickness_mm",
        ),
        (
            shield(1.0, -2.5, 100.0, 40.0),
            impact(6.5, 0.0, 2.8),
            "wall_thickness_mm",
        ),
        (
            shield(1.0, 2.5, f64::NAN, 40.0),
            impact(6.5, 0.0, 2.8),
            "spacing_mm",
        ),
        (
            shield(1.0, 2.5, 100.0, 0.0),
            impact(6.5, 0.0, 2.8),
            "wall_yield_mpa",
        ),
        (s, impact(0.0, 0.0, 2.8), "velocity_km_s"),
        (s, impact(6.5, 90.0, 2.8), "angle_deg"),
        (s, impact(6.5, 0.0, -1.0), "projectile_density_g_cm3"),
    ] {
        let e = whipple_limit(Equation::Nno, &sh, &im)
            .unwrap_err()
            .to_string();
        assert!(e.contains(field), "{e}");
    }
    assert!(whipple_limit(
        Equation::CourPalais(WallFailure::Perforation),
        &s,
        &impact(6.5, 0.0, 2.8)
    )
    .is_err());
}

/// Both k_h readings meet at 1.35 at the 0.126 threshold (to the constants' rounding) and split
/// on either side.
#[test]
fn christiansen_kerr_kh_rules() {
    let at = |tb_cm: f64| native::Whipple {
        t_b: tb_cm,
        rho_b: 2.7,
        s: 8.0,
        t_w: 0.3,
        rho_w: 2.7,
        sigma: 40.0,
    };
    // R = t_b / (0.3^(2/3) 8^(1/3)) = 0.126 at t_b = 0.126 x 0.4481 x 2.
    let tb0 = 0.126 * 0.3f64.powf(2.0 / 3.0) * 2.0;
    for rule in [KhRule::Printed, KhRule::Reversed] {
        let lo = native::k_h(&at(tb0 * (1.0 - 1e-9)), rule);
        let hi = native::k_h(&at(tb0 * (1.0 + 1e-9)), rule);
        // The published constants meet to 1.7e-4 (7.451 x 0.126 + 0.411 = 1.349826).
        assert!(
            (lo - 1.35).abs() < 2e-4 && (hi - 1.35).abs() < 2e-4,
            "{rule:?} {lo} {hi}"
        );
    }
    assert!(native::k_h(&at(0.05), KhRule::Printed) < 1.35);
    assert_eq!(native::k_h(&at(0.05), KhRule::Reversed), 1.35);
    assert_eq!(native::k_h(&at(0.5), KhRule::Printed), 1.35);
    assert!(native::k_h(&at(0.5), KhRule::Reversed) > 1.35);
}
