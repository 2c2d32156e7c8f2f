//! Kept runs know the build: a finished run is reused for the same scene and results version,
//! and run again when its summary records another version (an older build's).

use ricochet_pipeline::scene::{Scene, RESULTS_VERSION};
use ricochet_pipeline::sph_runs::{run_kept, Reuse};

fn short_scene() -> Scene {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../data/scenes/plate-impact-2d.json"),
    )
    .unwrap();
    let mut s: Scene = serde_json::from_str(&text).unwrap();
    s.end_time_us = 0.1;
    s.frame_interval_us = None;
    s
}

#[test]
fn a_stale_kept_run_is_run_again() {
    let dir = std::env::temp_dir().join(format!("ricochet-kept-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let scene = short_scene();
    let (first, how) = run_kept(&dir, &scene, None).unwrap();
    assert_eq!(how, Reuse::Ran);
    assert_eq!(first["results_version"], RESULTS_VERSION);
    let (again, how) = run_kept(&dir, &scene, None).unwrap();
    assert_eq!(how, Reuse::Kept, "the same scene and version is reused");
    assert_eq!(again, first);
    // An older build's summary: the same scene, another results version.
    let path = dir.join("summary.json");
    let mut old: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
    old["results_version"] = (RESULTS_VERSION + 1).into();
    old["steps"] = 0.into();
    ricochet_io_write(&path, &old);
    let (redone, how) = run_kept(&dir, &scene, None).unwrap();
    assert_eq!(how, Reuse::Stale(Some(RESULTS_VERSION as u64 + 1)));
    assert!(how.note().contains("run again"), "{}", how.note());
    assert_eq!(redone["results_version"], RESULTS_VERSION);
    assert_eq!(redone["steps"], first["steps"], "the run was done again");
    // A summary without a version (before versioning) is stale too.
    let mut older = redone.clone();
    older.as_object_mut().unwrap().remove("results_version");
    ricochet_io_write(&path, &older);
    assert_eq!(run_kept(&dir, &scene, None).unwrap().1, Reuse::Stale(None));
    let _ = std::fs::remove_dir_all(&dir);
}

fn ricochet_io_write(path: &std::path::Path, v: &serde_json::Value) {
    std::fs::write(path, serde_json::to_string_pretty(v).unwrap()).unwrap();
}
