//! The Whipple database: parsing, and each equation scored against its 1135 shots.

use ricochet_ballistic::{
    score, Database, Equation, KhRule, MaterialTable, Outcome, WallFailure, MATERIAL_TABLE_CSV,
    WHIPPLE_DATABASE_CSV,
};

fn db() -> Database {
    Database::parse(WHIPPLE_DATABASE_CSV).unwrap()
}

fn materials() -> MaterialTable {
    MaterialTable::parse(MATERIAL_TABLE_CSV).unwrap()
}

/// The pyBLOSSUM Whipple database (data/pyblossum/, NASA JSC's Whipple test shots): 1135
/// shots, 609 NP / 526 P, none unusable.
#[test]
fn the_database_parses_into_typed_shots() {
    let d = db();
    assert_eq!(d.shots.len(), 1135);
    assert!(d.rejected.is_empty(), "{:?}", d.rejected);
    let p = d
        .shots
        .iter()
        .filter(|s| s.outcome == Outcome::Perforated)
        .count();
    assert_eq!((p, d.shots.len() - p), (526, 609));
    let s = &d.shots[0];
    assert_eq!(s.id, "4-2110");
    assert!((s.velocity - 9890.0).abs() < 1e-9 && (s.diameter - 0.0014).abs() < 1e-15);
    // Ranges of the reference table: d 0.04-1.908 cm, V 0.72-9.89 km/s, theta 0-85 deg.
    let (mut dmin, mut dmax) = (f64::MAX, 0.0f64);
    for s in &d.shots {
        dmin = dmin.min(s.diameter);
        dmax = dmax.max(s.diameter);
    }
    assert!((dmin - 0.0004).abs() < 1e-12 && (dmax - 0.01908).abs() < 1e-12);
    // Every wall material has a row in the material table (the single-wall equation needs it).
    let m = materials();
    assert!(d
        .shots
        .iter()
        .all(|s| m.rows.contains_key(&s.wall_material)));
    let al6061 = m.rows["AA6061-T6"];
    assert_eq!(al6061.brinell, 95.0);
    assert!(
        (al6061.bar_sound_speed() - 5052.0).abs() < 5.0,
        "{}",
        al6061.bar_sound_speed()
    );
}

/// NNO (Christiansen 1993) on those 1135 shots, counted independently of Ricochet: TP 399, TN 431,
/// FP 178, FN 127, accuracy 0.731.
#[test]
fn nno_scores_399_431_178_127() {
    let s = score(Equation::Nno, &db(), &materials());
    let c = s.overall;
    assert_eq!(
        (
            c.true_positive,
            c.true_negative,
            c.false_positive,
            c.false_negative
        ),
        (399, 431, 178, 127)
    );
    assert!((c.accuracy() - 0.7313).abs() < 1e-4);
    assert!((c.failures_predicted() - 0.759).abs() < 1e-3);
    assert!(s.skipped.is_empty());
    // The bands partition the shots, twice (by velocity and by obliquity).
    for kind in ["velocity", "obliquity"] {
        let n: u32 = s
            .by_band
            .iter()
            .filter(|b| b.kind == kind)
            .map(|b| b.confusion.shots())
            .sum();
        assert_eq!(n, 1135, "{kind}");
    }
}

/// Christiansen & Kerr (2001) on the same shots, counted independently: the printed k_h rule scores 72.4 % with 86.7 % of failures predicted
/// (70 missed); pyBLOSSUM's reversed rule 73.0 %, 67.3 % (172 missed). 0.1 % (the table's rounding).
#[test]
fn christiansen_kerr_scores_for_both_readings() {
    let printed = score(
        Equation::ChristiansenKerr(KhRule::Printed),
        &db(),
        &materials(),
    )
    .overall;
    assert!((printed.accuracy() - 0.724).abs() < 1e-3, "{printed:?}");
    assert!(
        (printed.failures_predicted() - 0.867).abs() < 1e-3,
        "{printed:?}"
    );
    assert_eq!(printed.false_negative, 70);
    let reversed = score(
        Equation::ChristiansenKerr(KhRule::Reversed),
        &db(),
        &materials(),
    )
    .overall;
    assert!((reversed.accuracy() - 0.730).abs() < 1e-3, "{reversed:?}");
    assert!(
        (reversed.failures_predicted() - 0.673).abs() < 1e-3,
        "{reversed:?}"
    );
    assert_eq!(reversed.false_negative, 172);
}

/// The single-wall equation on the bumper and wall as one plate ignores the standoff, the whole
/// point of a Whipple: it must call far more failures than the shots show (more false
/// positives than NNO) and miss fewer.
#[test]
fn cour_palais_is_the_conservative_monolithic_baseline() {
    let cp = score(
        Equation::CourPalais(WallFailure::Perforation),
        &db(),
        &materials(),
    );
    assert!(cp.skipped.is_empty(), "{:?}", cp.skipped);
    let nno = score(Equation::Nno, &db(), &materials()).overall;
    assert!(
        cp.overall.false_positive > nno.false_positive,
        "{:?}",
        cp.overall
    );
    assert!(
        cp.overall.false_negative < nno.false_negative,
        "{:?}",
        cp.overall
    );
    assert_eq!(cp.overall.shots(), 1135);
}

/// Unusable rows are reported with their line and reason, not dropped; a wrong units row or a
/// missing column is an error naming it.
#[test]
fn bad_rows_and_headers_are_reported() {
    let mut lines: Vec<String> = WHIPPLE_DATABASE_CSV
        .lines()
        .take(5)
        .map(String::from)
        .collect();
    lines[3] = lines[3].replace(",NP,0", ",maybe,0");
    lines[4] = lines[4].replacen("AA2017-T4,2.8,", "AA2017-T4,-2.8,", 1);
    let d = Database::parse(&lines.join("\n")).unwrap();
    assert_eq!(d.shots.len(), 1);
    assert_eq!(d.rejected.len(), 2);
    assert_eq!(d.rejected[0].line, 4);
    assert!(d.rejected[0].reason.contains("result"), "{:?}", d.rejected);
    assert!(
        d.rejected[1].reason.contains("proj_density"),
        "{:?}",
        d.rejected
    );
    let e = Database::parse(&WHIPPLE_DATABASE_CSV.replacen("km/s", "m/s", 1)).unwrap_err();
    assert!(e.to_string().contains("velocity"), "{e}");
    let e = Database::parse(&WHIPPLE_DATABASE_CSV.replacen("standoff", "gap", 1)).unwrap_err();
    assert!(e.to_string().contains("standoff"), "{e}");
}
