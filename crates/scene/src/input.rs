//! Reading what a user names: text files refused above a size limit before they are read,
//! and lattice files, or the embedded paper lattice by its name.

use std::io::Read;
use std::path::Path;
use std::sync::atomic::{AtomicU64, Ordering};

use ricochet_lattice::{LatticeFile, ZHENG2025_JSON, ZHENG2025_REVOLVED_JSON};
use ricochet_units::Real;

use crate::error::{message, Context, Result};

/// The largest input file read (bytes): 64 MiB unless the CLI's `--max-input-mb` says otherwise.
static MAX_INPUT_BYTES: AtomicU64 = AtomicU64::new(64 << 20);

/// Sets the input-file limit for this process.
pub fn set_max_input_bytes(n: u64) {
    MAX_INPUT_BYTES.store(n, Ordering::Relaxed);
}

/// Reads a text file (`what` says which, for messages), refusing one larger than the limit
/// before reading it all (`/dev/zero` is refused, not read until memory runs out).
pub fn read_text(path: &Path, what: &str) -> Result<String> {
    let limit = MAX_INPUT_BYTES.load(Ordering::Relaxed);
    let fail = |e: std::io::Error| message(format!("reading {what} {}: {e}", path.display()));
    let f = std::fs::File::open(path).map_err(fail)?;
    let mut bytes = Vec::new();
    f.take(limit + 1).read_to_end(&mut bytes).map_err(fail)?;
    if bytes.len() as u64 > limit {
        return Err(message(format!(
            "{what} {} is larger than {} MiB (raise the limit with --max-input-mb)",
            path.display(),
            limit >> 20
        )));
    }
    String::from_utf8(bytes)
        .map_err(|e| message(format!("{what} {} is not UTF-8 text: {e}", path.display())))
}

/// The name that selects the embedded paper lattice when no such file exists.
pub const BUILTIN_LATTICE: &str = "zheng2025";

/// The fastest impact any input may name: 100 km/s, above the fastest meteoroids (72 km/s).
/// Beyond it nothing in Ricochet (equations of state, ballistic-limit fits, trajectory data)
/// has any meaning, so the input is refused rather than warned about.
pub const MAX_VELOCITY_KM_S: Real = 100.0;

/// The lattice file a name stands for: a path, or `zheng2025` for the embedded paper lattice
/// (`zheng2025-revolved` for its revolved, axisymmetric form) when no file of that name exists.
pub fn lattice_file(name: &str) -> Result<LatticeFile> {
    let p = Path::new(name);
    let text = if !p.exists() && name == BUILTIN_LATTICE {
        ZHENG2025_JSON.to_string()
    } else if !p.exists() && name == "zheng2025-revolved" {
        ZHENG2025_REVOLVED_JSON.to_string()
    } else {
        read_text(p, "lattice")?
    };
    serde_json::from_str(&text)
        .map_err(|e| ricochet_lattice::LatticeError::Parse(e.to_string()))
        .context(format!("lattice {name}"))
}
