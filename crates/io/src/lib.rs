//! The one atomic file writer. Every output of Ricochet (reports, plots, frames, checkpoints)
//! goes through [`write_atomic`] or [`write_atomic_with`]: the bytes go to a temporary file
//! with a unique name in the target's own folder (so the rename cannot cross file systems and
//! no user file is ever clobbered), the file is synced, then renamed over the target. An
//! interrupted run leaves the old file or the new one, never a torn one. Missing parent folders
//! are created. Errors name the user's path, never the temporary one.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// A file could not be written (or its folder made).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: {message}", path.display())]
pub struct IoError {
    /// The path the caller asked for.
    pub path: PathBuf,
    pub message: String,
}

impl IoError {
    pub fn new(path: &Path, message: impl ToString) -> Self {
        Self {
            path: path.to_path_buf(),
            message: message.to_string(),
        }
    }
}

/// A temporary name beside `path` that no other writer of this or another process uses. It
/// keeps the file's extension, so writers that choose a format by extension still do.
fn temporary(path: &Path) -> PathBuf {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let k = COUNTER.fetch_add(1, Ordering::Relaxed);
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".partial-{}-{k}-{name}", std::process::id()))
}

/// Creates the folder `path` will live in, if it has one and it is missing.
pub fn ensure_parent(path: &Path) -> Result<(), IoError> {
    if let Some(dir) = path.parent() {
        if !dir.as_os_str().is_empty() && !dir.is_dir() {
            std::fs::create_dir_all(dir)
                .map_err(|e| IoError::new(path, format!("cannot create its folder: {e}")))?;
        }
    }
    Ok(())
}

/// Writes `bytes` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    write_atomic_with(path, |tmp| {
        let mut f = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
        f.write_all(bytes).map_err(|e| e.to_string())
    })
}

/// Lets `write` produce the file at a temporary path (for writers that only take a path, such
/// as plotters' backends), then syncs it and renames it to `path`. `write`'s error text is
/// reported against `path`.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), IoError> {
    if path.is_dir() {
        return Err(IoError::new(path, "is a folder, not a file"));
    }
    ensure_parent(path)?;
    let tmp = temporary(path);
    // Made here first, so an unwritable folder is reported as the system says it, not in a
    // writer's own wording (plotters' is a Rust debug dump).
    std::fs::File::create(&tmp).map_err(|e| IoError::new(path, e))?;
    let result = write(&tmp)
        .and_then(|()| {
            std::fs::File::open(&tmp)
                .and_then(|f| f.sync_all())
                .map_err(|e| e.to_string())
        })
        .and_then(|()| std::fs::rename(&tmp, path).map_err(|e| e.to_string()));
    if let Err(message) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(IoError::new(path, message));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("ricochet-io-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn writes_creates_folders_and_leaves_no_temporary() {
        let d = scratch("a");
        let p = d.join("sub/report.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(d.join("sub"))
            .unwrap()
            .flatten()
            .collect();
        assert_eq!(names.len(), 1, "a temporary file was left behind");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_user_file_named_like_a_temporary_survives() {
        let d = scratch("b");
        std::fs::create_dir_all(&d).unwrap();
        std::fs::write(d.join("keep.tmp"), b"mine").unwrap();
        write_atomic(&d.join("keep.csv"), b"x").unwrap();
        assert_eq!(std::fs::read(d.join("keep.tmp")).unwrap(), b"mine");
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_write_names_the_users_path_and_keeps_the_old_file() {
        let d = scratch("c");
        let p = d.join("plot.png");
        write_atomic(&p, b"old").unwrap();
        let e = write_atomic_with(&p, |_| Err("backend failed".into())).unwrap_err();
        assert_eq!(e.path, p);
        assert!(e.to_string().contains("plot.png: backend failed"), "{e}");
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        let e = write_atomic(&d, b"x").unwrap_err();
        assert!(e.to_string().contains("is a folder"), "{e}");
        std::fs::remove_dir_all(&d).unwrap();
    }
}
