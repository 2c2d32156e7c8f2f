//! What the CLI's test files share: running the binary.

use std::process::Command;

/// Runs `ricochet` with `args`: (exit code, stdout, stderr).
pub fn ricochet(args: &[&str]) -> (i32, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_ricochet"))
        .args(args)
        .output()
        .unwrap();
    (
        o.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}
