//! `sph-impact` keeps its energy budget for a thin, fast, coarsely resolved flyer: the stress
//! battery's case sph-9 (0.30 mm of Al 6061 at 12.92 km/s on 4.92 mm of AlSi10Mg, 21
//! particles/mm), which lost 1.7e-3 of the energy while the flyer started in contact.

use ricochet_pipeline::sph_impact::{run_impact, ImpactStudy, RunLimits, StopReason};

#[test]
fn a_thin_fast_flyer_keeps_the_energy_budget() {
    let dir = std::env::temp_dir().join(format!("ricochet-impact-{}", std::process::id()));
    let study = ImpactStudy {
        flyer_material: "al6061-paper".into(),
        target_material: "alsi10mg-slm".into(),
        flyer_thickness_mm: 0.30,
        target_thickness_mm: 4.92,
        velocity_km_s: 12.92,
        resolution_per_mm: 21.0,
        end_us: 1.0,
        frame_interval_us: 0.0,
        strength: true,
        spall_mpa: None,
        restart: None,
        out_dir: dir.clone(),
        limits: RunLimits::default(),
        material_file: None,
    };
    let s = run_impact(&study, None, None).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    assert!(matches!(s.stop, StopReason::Completed), "{:?}", s.stop);
    // 1e-3: the solver's verification bound on the energy budget (docs/sph.md), the stress
    // battery's; measured 6.3e-5.
    assert!(s.energy_error().abs() < 1e-3, "{}", s.energy_error());
    // The flyer reached the target and drove a shock into it: half the kinetic energy is
    // internal energy by 1 us (the symmetric impact's share; here 0.52).
    assert!(s.internal_final > 0.4 * (s.kinetic_final + s.internal_final));
}
