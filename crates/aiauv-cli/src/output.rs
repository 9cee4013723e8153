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

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = temp_path(path);
    std::fs::write(&tmp, bytes).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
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
