//! Output and control: VTU/PVD frames, the CSV history, and checkpoint/restart that matches an
//! uninterrupted run bit for bit.

mod common;

use common::on_threads;
use ricochet_sph::output::{
    checkpoint, history_header, history_row, pvd, read_checkpoint, restore, vtu, write_checkpoint,
};
use ricochet_sph::{
    BodyId, Eos, Integrator, MaterialId, Options, ParticleInit, Particles, Simulation, SphMaterial,
};

fn tube() -> Simulation<1> {
    let n = 200;
    let dx = 1.0 / n as f64;
    let mut p = Particles::<1>::default();
    for i in 0..n {
        let x = (i as f64 + 0.5) * dx;
        let (rho, e, body) = if x < 0.5 {
            (1.0, 2.5, 0)
        } else {
            (1.0, 0.25, 1)
        };
        p.add(ParticleInit {
            x: [x],
            v: [0.0],
            mass: dx * rho,
            rho,
            e,
            h: 2.0 * dx,
            body: BodyId(body),
            material: MaterialId(0),
        });
    }
    let gas = SphMaterial::fluid("gas", Eos::IdealGas { gamma: 1.4 }, (1e-6, 1e6));
    Simulation::new(p, vec![gas], Options::default()).unwrap()
}

/// A run stopped, checkpointed and restarted ends where the uninterrupted run ends, to the bit
/// (one thread: the order of sums is then fixed).
#[test]
fn restart_matches_the_uninterrupted_run() {
    on_threads(1, || {
        let mut whole = tube();
        for _ in 0..60 {
            whole.step().unwrap();
        }
        let mut first = tube();
        for _ in 0..30 {
            first.step().unwrap();
        }
        let dir = std::env::temp_dir().join(format!("ricochet-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let file = dir.join("state.ckpt");
        write_checkpoint(&first, "", &file).unwrap();
        let mut resumed = tube();
        read_checkpoint(&mut resumed, &file).unwrap();
        assert_eq!(resumed.time, first.time);
        for _ in 0..30 {
            resumed.step().unwrap();
        }
        assert_eq!(resumed.steps, whole.steps);
        assert_eq!(resumed.time, whole.time);
        assert_eq!(resumed.particles, whole.particles);
        std::fs::remove_dir_all(&dir).ok();
        // A damaged checkpoint is refused, not half-read.
        let bytes = checkpoint(&first, "");
        let mut s = tube();
        assert!(restore(&mut s, &bytes[..bytes.len() / 2]).is_err());
        assert!(restore(&mut s, b"not a checkpoint at all").is_err());
        // One flipped bit anywhere in the body is caught by the checksum.
        for at in [9, bytes.len() / 2, bytes.len() - 9] {
            let mut bad = bytes.clone();
            bad[at] ^= 0x10;
            let e = restore(&mut s, &bad).unwrap_err().to_string();
            assert!(e.contains("checksum"), "{e}");
        }
        // The recorded inputs come back.
        let tagged = checkpoint(&first, "{\"velocity_km_s\": 6.23}");
        assert_eq!(
            restore(&mut s, &tagged).unwrap(),
            "{\"velocity_km_s\": 6.23}"
        );
    });
}

/// A run interrupted by the stop flag and restarted from its checkpoint writes the same frames
/// (names, times and contents, pressure included) and the same history as the run that was
/// never interrupted.
#[test]
fn a_restarted_run_writes_the_uninterrupted_runs_frames() {
    use ricochet_sph::run::{run, RunControl, StopReason};
    use std::sync::atomic::{AtomicBool, Ordering};
    let base = std::env::temp_dir().join(format!("ricochet-restart-{}", std::process::id()));
    let (whole, parts) = (base.join("whole"), base.join("parts"));
    let control = |dir, stop, progress| RunControl {
        t_end: 0.02,
        out_dir: Some(dir),
        frame_interval: Some(0.003),
        history_interval: 0.0,
        checkpoint_interval: Some(0.01),
        stop,
        progress,
        inputs: "tube".into(),
        frame_encoding: Default::default(),
    };
    let all = run(&mut tube(), control(&whole, None, None)).unwrap();
    let flag = AtomicBool::new(false);
    // Half-way, between two frames and between two checkpoints.
    let mut stop_at_40 = |_t: f64, _end: f64, steps: u64| {
        if steps == all.steps / 2 {
            flag.store(true, Ordering::Relaxed);
        }
    };
    let first = run(
        &mut tube(),
        control(&parts, Some(&flag), Some(&mut stop_at_40)),
    )
    .unwrap();
    assert_eq!(first.stop, StopReason::Interrupted);
    let mut resumed = tube();
    assert_eq!(
        read_checkpoint(&mut resumed, &parts.join("checkpoint.bin")).unwrap(),
        "tube"
    );
    let last = run(&mut resumed, control(&parts, None, None)).unwrap();
    assert_eq!(last.stop, StopReason::Completed);
    // Bytes: frames are binary VTU.
    let read = |d: &std::path::Path, f: &str| std::fs::read(d.join(f)).unwrap();
    assert_eq!(read(&parts, "frames.pvd"), read(&whole, "frames.pvd"));
    assert_eq!(read(&parts, "history.csv"), read(&whole, "history.csv"));
    let names: Vec<_> = std::fs::read_dir(whole.join("frames"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert!(names.len() >= 6);
    for n in names {
        let f = std::path::Path::new("frames").join(n);
        let f = f.to_str().unwrap();
        assert_eq!(read(&parts, f), read(&whole, f), "{f}");
    }
    std::fs::remove_dir_all(&base).ok();
}

/// The same in 3-D with strength, artificial stress and the lagged Balsara switch, where the
/// neighbour list is kept across steps: the checkpoint carries the list's build positions and
/// the Balsara factors, so the continued run sums in the same order and ends on the same bits,
/// on one thread and on two.
/// With the leapfrog, the checkpoint also carries the rates of the next step's first kick.
#[test]
fn restart_matches_in_3d_with_the_list_kept() {
    for (threads, integrator) in [
        (1, Integrator::Heun),
        (2, Integrator::Heun),
        (1, Integrator::Leapfrog),
        (2, Integrator::Leapfrog),
    ] {
        on_threads(threads, || {
            let block = || {
                let mut s = ricochet_sph::fixtures::block::<3>(14, true).unwrap();
                s.options.balsara = true;
                s.options.integrator = integrator;
                s
            };
            let mut whole = block();
            for _ in 0..24 {
                whole.step().unwrap();
            }
            let mut first = block();
            for _ in 0..12 {
                first.step().unwrap();
            }
            let bytes = checkpoint(&first, "");
            let mut resumed = block();
            restore(&mut resumed, &bytes).unwrap();
            for _ in 0..12 {
                resumed.step().unwrap();
            }
            assert_eq!(resumed.time, whole.time, "{threads} threads");
            assert_eq!(resumed.list_builds, whole.list_builds);
            assert_eq!(resumed.particles, whole.particles, "{threads} threads");
            assert_eq!(resumed.evaluations, whole.evaluations, "{integrator:?}");
        });
    }
}

/// The leapfrog evaluates the rates once a step, and afresh (twice) in a step whose start state
/// a caller changed, so a changed particle never moves on stale rates.
#[test]
fn the_leapfrog_reuses_rates_only_for_the_state_they_belong_to() {
    let mut s = ricochet_sph::fixtures::block::<2>(12, true).unwrap();
    s.options.integrator = Integrator::Leapfrog;
    s.step().unwrap();
    assert_eq!(s.evaluations, 2, "the first step has no rates to reuse");
    s.step().unwrap();
    assert_eq!(s.evaluations, 3, "one evaluation a step after the first");
    s.particles.v[5][0] += 1.0;
    s.step().unwrap();
    assert_eq!(s.evaluations, 5, "a changed state is evaluated afresh");
    s.step().unwrap();
    assert_eq!(s.evaluations, 6);
    let mut h = ricochet_sph::fixtures::block::<2>(12, true).unwrap();
    h.options.integrator = Integrator::Heun;
    h.step().unwrap();
    h.step().unwrap();
    assert_eq!(h.evaluations, 4, "Heun: two a step");
}

#[test]
fn frames_index_and_history() {
    let mut s = tube();
    s.step().unwrap();
    let v = vtu(&s);
    assert!(v.contains("NumberOfPoints=\"200\""));
    for field in [
        "velocity_m_s",
        "pressure_pa",
        "density_kg_m3",
        "damage",
        "plastic_strain",
        "body",
    ] {
        assert!(v.contains(&format!("Name=\"{field}\"")), "{field}");
    }
    let index = pvd(&[(0.0, "f0.vtu".into()), (1e-6, "f1.vtu".into())]);
    assert_eq!(index.matches("<DataSet").count(), 2);
    let header = history_header::<1>(2);
    let row = history_row(&s, 2);
    assert_eq!(header.split(',').count(), row.split(',').count());
    assert!(header.starts_with("time_us,kinetic_j_body0"));
    // The per-body totals add up to the run's totals.
    let cols: Vec<f64> = row.trim().split(',').map(|c| c.parse().unwrap()).collect();
    let t = s.totals();
    assert!((cols[3] + cols[7] - t.energy()).abs() < 1e-12 * t.energy());
}

/// The driver writes frames, the PVD index, the history, a checkpoint and the summary; a stop
/// flag ends the run early with a checkpoint and an "interrupted" summary; a failure is reported.
#[test]
fn the_run_driver_writes_everything_and_stops_cleanly() {
    use ricochet_sph::run::{run, RunControl, StopReason};
    use std::sync::atomic::{AtomicBool, Ordering};
    let dir = std::env::temp_dir().join(format!("ricochet-run-{}", std::process::id()));
    let mut s = tube();
    let mut calls = 0;
    let mut progress = |_t: f64, _end: f64, _steps: u64| calls += 1;
    let summary = run(
        &mut s,
        RunControl {
            t_end: 0.02,
            out_dir: Some(&dir),
            frame_interval: Some(0.005),
            history_interval: 0.0,
            checkpoint_interval: Some(0.01),
            stop: None,
            progress: Some(&mut progress),
            inputs: String::new(),
            frame_encoding: Default::default(),
        },
    )
    .unwrap();
    assert_eq!(summary.stop, StopReason::Completed);
    assert!((summary.time - 0.02).abs() < 1e-12);
    assert_eq!(summary.frames, 5);
    assert_eq!(calls as u64, summary.steps);
    assert!(summary.energy_error().abs() < 1e-3);
    for f in [
        "frames.pvd",
        "history.csv",
        "summary.json",
        "checkpoint.bin",
        "frames/frame_00004.vtu",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let json: String = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(json.contains("\"stopped\": \"completed\"") && json.contains("energy_error_relative"));
    let rows = std::fs::read_to_string(dir.join("history.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows as u64, summary.steps + 2);
    // Interrupted: the flag is already set; the run stops at once, with a checkpoint.
    let flag = AtomicBool::new(false);
    flag.store(true, Ordering::Relaxed);
    let mut s = tube();
    let summary = run(
        &mut s,
        RunControl {
            t_end: 1.0,
            out_dir: Some(&dir),
            frame_interval: None,
            history_interval: 0.0,
            checkpoint_interval: None,
            stop: Some(&flag),
            progress: None,
            inputs: String::new(),
            frame_encoding: Default::default(),
        },
    )
    .unwrap();
    assert_eq!(summary.stop, StopReason::Interrupted);
    assert!(summary.checkpoint.is_some());
    // A failing run says why in its summary.
    let mut s = tube();
    s.options.dt_min = 1.0;
    let summary = run(
        &mut s,
        RunControl {
            t_end: 1.0,
            out_dir: Some(&dir),
            frame_interval: None,
            history_interval: 0.0,
            checkpoint_interval: None,
            stop: None,
            progress: None,
            inputs: String::new(),
            frame_encoding: Default::default(),
        },
    )
    .unwrap();
    assert!(
        matches!(summary.stop, StopReason::Failed(ref m) if m.contains("time step")),
        "{:?}",
        summary.stop
    );
    std::fs::remove_dir_all(&dir).ok();
}
