//! Writing run outputs: every file is written to a temporary name and renamed into place, so a
//! reader never sees a half-written file.

use aiauv_sim::Trajectory;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// A temporary sibling of `path` that keeps its extension (plotters picks the format from it).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    path.with_file_name(format!(".partial-{}-{name}", std::process::id()))
}

/// Writes `path` atomically: `write` fills a temporary sibling, which is then renamed into
/// place; the temporary is removed when either step fails.
///
/// # Errors
/// `path` is a directory, or the write or the rename failed.
fn write_via_temp(path: &Path, write: impl FnOnce(&Path) -> std::io::Result<()>) -> Result<()> {
    if path.is_dir() {
        let why = format!(
            "cannot write {}: it is a directory; name a file",
            path.display()
        );
        return Err(std::io::Error::new(std::io::ErrorKind::IsADirectory, why).into());
    }
    let tmp = temp_path(path);
    let r = write(&tmp)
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

/// Writes `bytes` to `path` atomically (see [`write_via_temp`]).
///
/// # Errors
/// `path` is a directory, or the write or the rename failed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_via_temp(path, |tmp| std::fs::write(tmp, bytes))
}

/// Writes the trajectory as CSV to `path` atomically, streamed (no copy of it in memory).
///
/// # Errors
/// As [`write_atomic`].
pub fn write_trajectory_csv(path: &Path, t: &Trajectory) -> Result<()> {
    use std::io::Write as _;
    write_via_temp(path, |tmp| {
        let mut w = std::io::BufWriter::new(std::fs::File::create(tmp)?);
        writeln!(w, "{}", t.columns().join(","))?;
        for i in 0..t.len() {
            for (j, v) in t.row(i).iter().enumerate() {
                if j > 0 {
                    w.write_all(b",")?;
                }
                write!(w, "{v}")?;
            }
            w.write_all(b"\n")?;
        }
        w.into_inner().map_err(|e| e.into_error())?.sync_all()
    })
}
