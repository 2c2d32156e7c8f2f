//! Hostile but realistic input, by class (issue 14): no panic, no unbounded size, no output
//! that loses or changes data, no silent nonsense, and messages in the user's terms.

mod common;
use common::ricochet;

use std::io::Read;
use std::path::PathBuf;
use std::process::{Command, Stdio};

/// A Whipple shield's flags.
const WHIPPLE: [&str; 9] = [
    "whipple",
    "--bumper-thickness",
    "1",
    "--wall-thickness",
    "2",
    "--spacing",
    "50",
    "--wall-yield-mpa",
    "276",
];

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ricochet-hard-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Exit 2 with a message that contains every one of `want`, and none of Rust's internals.
fn refused(args: &[&str], want: &[&str]) -> String {
    let (code, _, err) = ricochet(args);
    assert_eq!(code, 2, "{args:?}: {err}");
    for w in want {
        assert!(err.contains(w), "{args:?}: `{w}` not in: {err}");
    }
    for internal in ["Os {", "ImageError", "panicked", "kind:"] {
        assert!(
            !err.contains(internal),
            "{args:?}: Rust internals in: {err}"
        );
    }
    err
}

#[test]
fn value_lists_never_overflow() {
    let whipple = WHIPPLE;
    for (flag, v) in [
        ("--angles", "0:75:1e-300"),
        ("--angles", "0:1e300:1"),
        ("--offsets", "-30:30:1e-300"),
    ] {
        refused(&["sweep", "zheng2025", flag, v], &[flag, "at most 100000"]);
    }
    let mut a = whipple.to_vec();
    a.extend(["--velocities", "0.5:15:1e-300"]);
    refused(&a, &["--velocities", "at most 100000"]);
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(["trace", "zheng2025", "--angle", "30", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut one = [0u8; 1];
    out.read_exact(&mut one).unwrap();
    drop(out);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(0));
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    if std::path::Path::new("/dev/full").exists() {
        let o = Command::new(env!("CARGO_BIN_EXE_ricochet"))
            .arg("materials")
            .stdout(std::fs::File::create("/dev/full").unwrap())
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("writing to standard output"));
    }
}

#[test]
fn every_size_has_a_limit_that_says_what_was_needed() {
    refused(
        &["sph-impact", "--target-thickness", "1e300", "--quiet"],
        &["particles", "--max-particles"],
    );
    refused(
        &["sph-impact", "--end", "1e300", "--quiet"],
        &["steps", "--max-steps"],
    );
    refused(
        &["sph-impact", "--frame-interval", "1e-9", "--quiet"],
        &["frames", "--max-frames"],
    );
    refused(
        &[
            "sweep",
            "zheng2025",
            "--angles",
            "0:75:0.001",
            "--offsets",
            "-30:30:0.001",
        ],
        &["traces", "--max-traces"],
    );
    let mut many = WHIPPLE.to_vec();
    many.extend([
        "--velocities",
        "1:8:1",
        "--angle",
        "0:89:1",
        "--png",
        "x.png",
    ]);
    refused(&many, &["90 curves", "--max-curves"]);
    let d = scratch("sizes");
    // A lattice of many plates is refused before it is checked (the check is quadratic).
    let plate = |k: usize| {
        format!(
            r#"{{"name": "p{k}", "role": "inclined", "from_mm": [0, 1], "to_mm": [1, 2], "thickness_mm": 1, "material": "alsi10mg-slm"}}"#
        )
    };
    let plates: Vec<String> = (0..1500).map(plate).collect();
    let big = d.join("big.json");
    std::fs::write(
        &big,
        format!(
            r#"{{"name": "big", "cell_width_mm": 10, "depth_mm": 10, "plates": [{}], "solid": {{"extrude_mm": 10}}}}"#,
            plates.join(",")
        ),
    )
    .unwrap();
    refused(
        &["trace", big.to_str().unwrap(), "--angle", "0"],
        &["1500 plates", "--max-plates"],
    );
    // An input file above the limit is refused, not read to the end.
    refused(
        &[
            "trace",
            big.to_str().unwrap(),
            "--angle",
            "0",
            "--max-input-mb",
            "0",
        ],
        &["larger than 0 MiB", "--max-input-mb"],
    );
    if std::path::Path::new("/dev/zero").exists() {
        refused(
            &["trace", "/dev/zero", "--angle", "0"],
            &["larger than 64 MiB"],
        );
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn restarts_refuse_other_inputs_damaged_files_and_past_end_times() {
    let d = scratch("restart");
    let out = d.to_str().unwrap();
    let ckpt = d.join("checkpoint.bin");
    let ck = ckpt.to_str().unwrap();
    // sph-impact to `end` us in `d`, continuing from its checkpoint with `restart`.
    let impact = |end: &str, restart: bool, extra: &[&str]| {
        let mut a = vec![
            "sph-impact",
            "--resolution",
            "10",
            "--end",
            end,
            "--out-dir",
            out,
            "--quiet",
        ];
        if restart {
            a.extend(["--restart", ck]);
        }
        a.extend(extra);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let run = |a: Vec<String>| ricochet(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let refuse = |a: Vec<String>, want: &[&str]| {
        refused(&a.iter().map(String::as_str).collect::<Vec<_>>(), want)
    };
    let (code, _, err) = run(impact("0.4", false, &[]));
    assert_eq!(code, 0, "{err}");
    let err = refuse(
        impact("0.8", true, &["--velocity", "5"]),
        &["--velocity", "6.23", "only --end"],
    );
    assert_eq!(err.matches("--velocity").count(), 1, "{err}");
    refuse(impact("0.8", true, &["--strength"]), &["--strength"]);
    refuse(
        impact("0.2", true, &[]),
        &["--end = 0.2 us", "not after the checkpoint's time"],
    );
    // A changed end time is allowed, and continues.
    let (code, out_json, err) = run(impact("0.6", true, &[]));
    assert_eq!(code, 0, "{err}");
    assert!(out_json.contains("\"stopped\": \"completed\""));
    let mut bytes = std::fs::read(&ckpt).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x01;
    std::fs::write(&ckpt, &bytes).unwrap();
    refuse(impact("0.8", true, &[]), &["checksum"]);
    std::fs::remove_dir_all(&d).ok();
}

/// A signal while the scene is still being built (the whole 3-D paper lattice at 0.25 mm, 3.2 M
/// particles, takes seconds to fill before it is refused above `--max-particles`) ends the
/// process at once with status 130 and says so; left alone the same command ends with the
/// size refusal (status 2), so the status tells which happened.
#[test]
fn a_signal_while_building_ends_the_run_at_once() {
    if !std::path::Path::new("/bin/kill").exists()
        && !std::path::Path::new("/usr/bin/kill").exists()
    {
        return;
    }
    let d = scratch("signal-building");
    let child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args([
            "sph",
            "lattice",
            "zheng2025",
            "--dim",
            "3d",
            "--angle",
            "0",
            "--velocity",
            "6.23",
            "--diameter",
            "5.02",
            "--particle-spacing",
            "0.25",
            "--mirror",
            "none",
            "--max-particles",
            "2500000",
            "--quiet",
            "--out",
        ])
        .arg(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1000));
    let killed = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{o:?}");
    assert!(err.contains("interrupted before the first step"), "{err}");
    assert!(!d.join("summary.json").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// A spacing that would fill plates forever is refused from the scene's dimensions before
/// anything is built, naming the estimate and the limit.
#[test]
fn an_absurd_spacing_is_refused_before_building() {
    let e = refused(
        &[
            "sph",
            "lattice",
            "zheng2025",
            "--angle",
            "0",
            "--velocity",
            "6",
            "--diameter",
            "5",
            "--particle-spacing",
            "1e-9",
            "--out",
            "/tmp/ricochet-absurd-spacing",
        ],
        &["particles", "--max-particles", "nothing was built"],
    );
    assert!(e.contains("0.000000001"), "{e}");
}

/// SIGINT and SIGTERM stop the run after a checkpoint and the summary, with status 130.
#[test]
fn signals_stop_with_a_checkpoint_and_status_130() {
    if !std::path::Path::new("/bin/kill").exists()
        && !std::path::Path::new("/usr/bin/kill").exists()
    {
        return;
    }
    for signal in ["-INT", "-TERM"] {
        let d = scratch(&format!("signal{signal}"));
        let child = Command::new(env!("CARGO_BIN_EXE_ricochet"))
            .args([
                "sph-impact",
                "--resolution",
                "200",
                "--end",
                "50",
                "--frame-interval",
                "0",
                "--quiet",
                "--out-dir",
            ])
            .arg(&d)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        // Let it start stepping (the summary's step count shows that it did).
        std::thread::sleep(std::time::Duration::from_millis(1500));
        let killed = Command::new("kill")
            .args([signal, &child.id().to_string()])
            .status()
            .unwrap();
        assert!(killed.success());
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(130), "{signal}: {o:?}");
        let summary = String::from_utf8_lossy(&o.stdout);
        assert!(
            summary.contains("\"stopped\": \"interrupted\""),
            "{summary}"
        );
        assert!(d.join("checkpoint.bin").exists());
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn outputs_are_atomic_and_never_clobber_a_users_file() {
    let d = scratch("atomic");
    std::fs::write(d.join("keep.tmp"), "mine").unwrap();
    let csv = d.join("new/sub/keep.csv");
    let png = d.join("keep.png");
    let (code, _, err) = ricochet(&[
        "whipple",
        "--bumper-thickness",
        "2.03",
        "--wall-thickness",
        "2.03",
        "--spacing",
        "19.8",
        "--wall-yield-mpa",
        "275.8",
        "--velocities",
        "1:8:1",
        "--csv",
        csv.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(d.join("keep.tmp")).unwrap(), "mine");
    assert!(csv.exists() && png.exists());
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().contains("partial"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    // An unwritable place: the error names the user's path, in the system's words.
    refused(
        &["angle-plot", "--out", "/proc/ricochet.png"],
        &["/proc/ricochet.png", "No such file or directory"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn names_with_control_characters_are_refused() {
    let d = scratch("names");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/lattices/zheng2025.json"),
    )
    .unwrap();
    let bad = d.join("bell.json");
    std::fs::write(&bad, text.replacen("\"zheng2025\"", "\"bell\\u0007\"", 1)).unwrap();
    refused(
        &[
            "trace",
            bad.to_str().unwrap(),
            "--angle",
            "10",
            "--svg",
            "x.svg",
        ],
        &["`name`", "control characters"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn trace_and_sweep_warn_outside_the_data_range_as_angles_does() {
    let (code, out, err) = ricochet(&[
        "trace",
        "zheng2025",
        "--angle",
        "30",
        "--velocity",
        "0.001",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["warning_codes"]
        .as_array()
        .unwrap()
        .contains(&"velocity_outside_data".into()));
    let (_, text, _) = ricochet(&["trace", "zheng2025", "--angle", "30", "--velocity", "0.001"]);
    assert!(
        text.contains("warning: velocity 0.001 km/s is outside the data range"),
        "{text}"
    );
    let (code, out, err) = ricochet(&[
        "sweep",
        "zheng2025",
        "--angles",
        "0,30",
        "--offsets",
        "0",
        "--diameter",
        "80",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["warning_codes"]
        .as_array()
        .unwrap()
        .contains(&"projectile_wider_than_cell".into()));
}

#[test]
fn empty_and_malformed_databases_say_so() {
    let d = scratch("db");
    let db = include_str!("../../../data/pyblossum/database_whipple_pyBLOSSUM.csv");
    let mut lines = db.lines();
    let (header, units) = (lines.next().unwrap(), lines.next().unwrap());
    let empty = d.join("empty.csv");
    std::fs::write(&empty, format!("{header}\n{units}\n")).unwrap();
    let (code, out, err) = ricochet(&["ble", "score", empty.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["shots"], 0);
    assert!(v["accuracy"].is_null(), "an empty score is not 0: {out}");
    let short = d.join("short.csv");
    let row = lines.next().unwrap();
    let cut = &row[..row.rfind(',').unwrap()];
    std::fs::write(&short, format!("{header}\n{units}\n{row}\n{cut}\n")).unwrap();
    let (_, out, _) = ricochet(&["ble", "score", short.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["shots"], 1);
    assert!(v["rejected_rows"][0]["reason"]
        .as_str()
        .unwrap()
        .contains("the header has"));
    let twice = d.join("twice.csv");
    let first = header.split(',').nth(3).unwrap();
    std::fs::write(&twice, format!("{header},{first}\n{units},x\n")).unwrap();
    refused(&["ble", "score", twice.to_str().unwrap()], &["twice"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn requests_and_flyers_are_checked_in_the_users_terms() {
    let d = scratch("req");
    let req: serde_json::Value =
        serde_json::from_str(include_str!("../../../data/designs/zheng2025-request.json")).unwrap();
    let write = |name: &str, v: &serde_json::Value| {
        let p = d.join(name);
        std::fs::write(&p, v.to_string()).unwrap();
        p.to_str().unwrap().to_string()
    };
    let mut dup = req.clone();
    dup["plates"][1]["name"] = dup["plates"][0]["name"].clone();
    refused(
        &[
            "design",
            &write("dup.json", &dup),
            "--no-plots",
            "--out-dir",
            d.to_str().unwrap(),
        ],
        &["plates[1].name", "no other plate"],
    );
    let mut cs = req.clone();
    cs["sound_speed_km_s"] = (-1.0).into();
    refused(
        &[
            "design",
            &write("cs.json", &cs),
            "--no-plots",
            "--out-dir",
            d.to_str().unwrap(),
        ],
        &["sound_speed_km_s = -1"],
    );
    let mut env = req.clone();
    env["envelope"]["to_deg"] = 1e300.into();
    let e = refused(
        &[
            "design",
            &write("env.json", &env),
            "--no-plots",
            "--out-dir",
            d.to_str().unwrap(),
        ],
        &["envelope.to_deg", "1e300"],
    );
    assert!(e.len() < 200, "{e}");
    let mut bounds = req.clone();
    bounds["optimise"]["bounds_deg"]["p1"] = serde_json::json!([45.0, 5.0]);
    refused(
        &[
            "design",
            &write("bounds.json", &bounds),
            "--no-plots",
            "--out-dir",
            d.to_str().unwrap(),
        ],
        &["optimise.bounds_deg.p1", "[45, 5] deg"],
    );
    refused(
        &["sph-impact", "--flyer-thickness", "0.01", "--quiet"],
        &["--flyer-thickness", "--resolution 100"],
    );
    // Flags, degrees, the panel edge itself, each message once.
    refused(
        &["trace", "zheng2025", "--angle", "95"],
        &["--angle = 95 deg"],
    );
    refused(
        &["sweep", "zheng2025", "--angles", "0,95"],
        &["--angles = 95 deg"],
    );
    refused(
        &["trace", "zheng2025", "--angle", "3", "--azimuth", "nan"],
        &["--azimuth"],
    );
    let e = refused(
        &["trace", "zheng2025", "--angle", "3", "--offset", "200"],
        &["[-113.25, 113.25] mm"],
    );
    assert!(!e.contains("99999"), "{e}");
    let (code, _, err) = ricochet(&["trace", "zheng2025", "--angle", "3", "--offset", "113.25"]);
    assert_eq!(code, 0, "the panel's edge is on the panel: {err}");
    let e = refused(
        &["trace", "no-such-lattice.json", "--angle", "3"],
        &["no-such-lattice.json"],
    );
    assert_eq!(e.matches("No such file").count(), 1, "{e}");
    std::fs::remove_dir_all(&d).ok();
}
