//! Writing run outputs: every file is written to a temporary name and renamed into place, so a
//! reader never sees a half-written file.

use aiauv_sim::Trajectory;
use anyhow::{Context, Result};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// A temporary sibling of `path` that keeps its extension (plotters picks the format from it).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".partial-{}-{name}", std::process::id()))
}

/// Writes `bytes` to `path` atomically: to a temporary sibling, then renamed; the temporary is
/// removed when either step fails.
///
/// # Errors
/// `path` is a directory, or the write or the rename failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    if path.is_dir() {
        let why = format!(
            "cannot write {}: it is a directory; name a file",
            path.display()
        );
        return Err(std::io::Error::new(std::io::ErrorKind::IsADirectory, why).into());
    }
    let tmp = temp_path(path);
    let r = std::fs::write(&tmp, bytes)
        .with_context(|| format!("cannot write {}", path.display()))
        .and_then(|()| {
            std::fs::rename(&tmp, path)
                .with_context(|| format!("cannot move {} into place", path.display()))
        });
    if r.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    r
}

/// The trajectory as CSV: one header line, then one line per sample.
pub fn trajectory_csv(t: &Trajectory) -> String {
    let mut s = t.columns().join(",");
    s.push('\n');
    for i in 0..t.len() {
        for (j, v) in t.row(i).iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            let _ = write!(s, "{v}");
        }
        s.push('\n');
    }
    s
}
