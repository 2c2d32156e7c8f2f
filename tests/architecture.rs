//! Keeps docs/ARCHITECTURE.md honest: its code map lists exactly the workspace's crates, and the
//! dependency invariants it states hold in the manifests.

use ricochet_workspace_tests::root;
use std::collections::BTreeSet;

/// Every `.rs` file below `dir`.
fn walk(dir: &std::path::Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap().flatten() {
        let p = e.path();
        if p.is_dir() {
            walk(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// Crate directories named in the code map: lines of the form "### `crates/NAME`" (or xtask, tests).
fn code_map() -> BTreeSet<String> {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    doc.lines()
        .filter_map(|l| l.strip_prefix("### `"))
        .filter_map(|l| l.split('`').next())
        .map(str::to_string)
        .collect()
}

fn workspace_dirs() -> BTreeSet<String> {
    let mut s: BTreeSet<String> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("Cargo.toml").exists())
        .map(|e| format!("crates/{}", e.file_name().to_string_lossy()))
        .collect();
    s.insert("xtask".into());
    s.insert("tests".into());
    s
}

#[test]
fn code_map_lists_exactly_the_workspace_crates() {
    let map = code_map();
    let dirs = workspace_dirs();
    let missing: Vec<_> = dirs.difference(&map).collect();
    let stale: Vec<_> = map.difference(&dirs).collect();
    assert!(
        missing.is_empty(),
        "crates not in docs/ARCHITECTURE.md: {missing:?}"
    );
    assert!(
        stale.is_empty(),
        "docs/ARCHITECTURE.md lists crates that do not exist: {stale:?}"
    );
}

fn deps(dir: &str) -> String {
    let m = std::fs::read_to_string(root().join(dir).join("Cargo.toml")).unwrap();
    // Only [dependencies], not dev-dependencies: tests may use anything.
    let start = m.find("[dependencies]").map(|i| i + 14).unwrap_or(m.len());
    let rest = &m[start..];
    rest[..rest.find("\n[").unwrap_or(rest.len())].to_string()
}

/// The invariants of docs/ARCHITECTURE.md that manifests can show.
#[test]
fn dependency_invariants_hold() {
    for lib in [
        "units",
        "materials",
        "schonberg",
        "design",
        "plot",
        "lattice",
        "raytrace",
        "ballistic",
        "sph",
        "io",
        "pipeline",
    ] {
        let d = deps(&format!("crates/{lib}"));
        assert!(!d.contains("anyhow"), "library crate `{lib}` uses anyhow");
        assert!(!d.contains("clap"), "library crate `{lib}` uses clap");
    }
    assert!(
        !deps("crates/design").contains("ricochet-materials"),
        "design must not know the material file"
    );
    assert!(
        !deps("crates/schonberg").contains("ricochet-materials"),
        "schonberg must not know the material file"
    );
    assert!(
        !deps("crates/plot").contains("ricochet-"),
        "plot must not know the physics crates"
    );
    assert!(
        !deps("crates/ballistic").contains("ricochet-materials")
            && !deps("crates/ballistic").contains("ricochet-plot"),
        "ballistic depends on units only"
    );
    // The binary is thin: among the workspace crates it calls the pipeline (and units for
    // its number type), nothing else.
    let cli: Vec<String> = deps("crates/cli")
        .lines()
        .filter_map(|l| l.trim().split(['.', ' ', '=']).next().map(str::to_string))
        .filter(|d| d.starts_with("ricochet-"))
        .collect();
    assert_eq!(
        cli,
        ["ricochet-pipeline", "ricochet-units"],
        "the CLI's workspace dependencies"
    );
    assert!(
        !deps("crates/sph").contains("ricochet-lattice"),
        "geometry stays out of the solver"
    );
    let ws = std::fs::read_to_string(root().join("Cargo.toml")).unwrap();
    let plotters = ws.lines().find(|l| l.starts_with("plotters")).unwrap();
    assert!(
        plotters.contains("default-features = false"),
        "plotters defaults pull in fontconfig"
    );
    for crate_dir in workspace_dirs() {
        if crate_dir.starts_with("crates/") && crate_dir != "crates/units" {
            let d = deps(&crate_dir);
            assert!(
                !d.contains("nalgebra"),
                "{crate_dir}: vector types come from ricochet-units"
            );
        }
    }
}

/// parry3d is wrapped in one module: only crates/raytrace/src/scene.rs names it, so a parry
/// upgrade (five breaking minors in 2026) touches one file.
#[test]
fn parry_lives_in_one_module() {
    let mut files = Vec::new();
    for d in ["crates", "xtask", "tests"] {
        walk(&root().join(d), &mut files);
    }
    let users: Vec<_> = files
        .iter()
        .filter(|f| !f.ends_with("tests/architecture.rs"))
        .filter(|f| std::fs::read_to_string(f).unwrap().contains("parry3d_f64"))
        .map(|f| f.strip_prefix(root()).unwrap().display().to_string())
        .collect();
    assert_eq!(
        users,
        ["crates/raytrace/src/scene.rs"],
        "parry outside its seam"
    );
    for crate_dir in workspace_dirs() {
        if crate_dir != "crates/raytrace" && crate_dir.starts_with("crates/") {
            assert!(
                !deps(&crate_dir).contains("parry3d"),
                "{crate_dir} depends on parry3d"
            );
        }
    }
}

/// Every output goes through the one atomic writer: no other library's code (tests aside)
/// creates a file itself.
#[test]
fn files_are_written_only_by_ricochet_io() {
    let mut files = Vec::new();
    for e in std::fs::read_dir(root().join("crates")).unwrap().flatten() {
        if e.file_name() != "io" {
            walk(&e.path().join("src"), &mut files);
        }
    }
    let writers: Vec<_> = files
        .iter()
        .filter(|f| {
            let text = std::fs::read_to_string(f).unwrap();
            let code = text.split("#[cfg(test)]").next().unwrap_or("");
            code.contains("fs::write(") || code.contains("File::create(")
        })
        .map(|f| f.strip_prefix(root()).unwrap().display().to_string())
        .collect();
    assert!(
        writers.is_empty(),
        "files written outside ricochet-io: {writers:?}"
    );
}

/// Every repository path docs/ARCHITECTURE.md names in backticks exists (placeholders with
/// `<...>` aside), so the code map cannot drift from the tree.
#[test]
fn paths_in_the_architecture_doc_exist() {
    let doc = std::fs::read_to_string(root().join("docs/ARCHITECTURE.md")).unwrap();
    let missing: Vec<&str> = doc
        .split('`')
        .skip(1)
        .step_by(2)
        .filter(|s| {
            ["crates/", "docs/", "tests/", "data/", "xtask/", ".ci/"]
                .iter()
                .any(|p| s.starts_with(p))
                && !s.contains('<')
                && !s.contains(' ')
        })
        .filter(|s| !root().join(s.trim_end_matches('/')).exists())
        .collect();
    assert!(
        missing.is_empty(),
        "docs/ARCHITECTURE.md names missing paths: {missing:?}"
    );
}
