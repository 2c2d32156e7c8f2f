//! Speed of the ballistic-limit work: scoring the whole database with each equation, and a
//! curve of 100 velocities at 4 obliquities. `cargo bench -p ricochet-ballistic`

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use ricochet_ballistic::{
    score, whipple_limit, Database, Equation, Impact, KhRule, MaterialTable, WallFailure,
    WhippleShield, MATERIAL_TABLE_CSV, WHIPPLE_DATABASE_CSV,
};
use ricochet_units::{deg, g_cm3, ksi, mm};
use std::hint::black_box;

fn benches(c: &mut Criterion) {
    let db = Database::parse(WHIPPLE_DATABASE_CSV).unwrap();
    let m = MaterialTable::parse(MATERIAL_TABLE_CSV).unwrap();
    let mut g = c.benchmark_group("score_1135_shots");
    g.throughput(Throughput::Elements(db.shots.len() as u64));
    for eq in [
        Equation::Nno,
        Equation::ChristiansenKerr(KhRule::Printed),
        Equation::CourPalais(WallFailure::Perforation),
    ] {
        g.bench_function(eq.name(), |b| b.iter(|| black_box(score(eq, &db, &m))));
    }
    g.bench_function("parse_database", |b| {
        b.iter(|| black_box(Database::parse(WHIPPLE_DATABASE_CSV).unwrap()))
    });
    g.finish();

    let s = WhippleShield {
        bumper_thickness: mm(1.0),
        bumper_density: g_cm3(2.7),
        spacing: mm(100.0),
        wall_thickness: mm(2.5),
        wall_density: g_cm3(2.7),
        wall_yield: ksi(40.0),
    };
    let mut g = c.benchmark_group("curve");
    g.throughput(Throughput::Elements(400));
    g.bench_function("nno_100_velocities_x_4_angles", |b| {
        b.iter(|| {
            let mut sum = 0.0;
            for a in [0.0, 30.0, 45.0, 60.0] {
                for i in 1..=100 {
                    let imp = Impact {
                        velocity: 150.0 * i as f64,
                        obliquity: deg(a),
                        projectile_density: g_cm3(2.8),
                    };
                    sum += whipple_limit(Equation::Nno, &s, &imp).unwrap().diameter;
                }
            }
            black_box(sum)
        })
    });
    g.finish();
}

criterion_group!(ballistic_benches, benches);
criterion_main!(ballistic_benches);
