//! Output directories written whole.
//!
//! A command writes into a staging directory beside `DIR` (`.DIR.staging-PID`) and renames it into
//! place once everything is written, so `DIR` holds a complete earlier output, the new complete
//! output, or nothing: never a mix of two runs, never a half-written file, whatever stops the
//! program (an error, Ctrl-C, SIGKILL). `DIR` is checked before any computation:
//!
//! - missing or empty: written;
//! - the output of an earlier run of the same command and scenario (its marker file says so):
//!   replaced whole;
//! - anything else (another scenario's output, files of your own): refused unless `--force`,
//!   which replaces it whole.
//!
//! Staging directories of processes that no longer exist are removed on the next run; an earlier
//! output that a killed process had moved aside (`.DIR.replaced-PID`) is put back first.

use anyhow::{Context, Result, bail};
use std::path::{Path, PathBuf};

/// The marker file of an output directory: which command and scenario wrote it.
pub const MARKER: &str = ".aiauv-output.json";

/// What wrote an output directory.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Origin {
    /// `run`, `reproduce` or `compare`.
    pub command: String,
    /// The scenario's name (or the command's subject).
    pub subject: String,
    /// The aiauv version.
    pub version: String,
}

impl Origin {
    /// The origin of an output written by this program now.
    pub fn new(command: &str, subject: &str) -> Self {
        Self {
            command: command.into(),
            subject: subject.into(),
            version: env!("CARGO_PKG_VERSION").into(),
        }
    }
}

/// A staging directory that becomes `target` on [`OutputDir::commit`], and is removed when
/// dropped uncommitted.
#[derive(Debug)]
pub struct OutputDir {
    target: PathBuf,
    staging: PathBuf,
    origin: Origin,
    committed: bool,
}

fn sibling(target: &Path, kind: &str, pid: u32) -> Result<PathBuf> {
    let name = target
        .file_name()
        .with_context(|| format!("--out {}: name a directory", target.display()))?;
    Ok(target.with_file_name(format!(".{}.{kind}-{pid}", name.to_string_lossy())))
}

/// Whether a process of this id runs (unknown where `/proc` is missing: assumed running).
fn alive(pid: u32) -> bool {
    !Path::new("/proc/self").exists() || Path::new(&format!("/proc/{pid}")).exists()
}

/// Puts back an earlier output moved aside by a killed process, and removes stale staging
/// directories of `target`.
fn recover(target: &Path) -> Result<()> {
    let name = target
        .file_name()
        .with_context(|| format!("--out {}: name a directory", target.display()))?
        .to_string_lossy()
        .into_owned();
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(rest) = file.strip_prefix(&format!(".{name}.")) else {
            continue;
        };
        let Some((kind, pid)) = rest.rsplit_once('-') else {
            continue;
        };
        let Ok(pid) = pid.parse::<u32>() else {
            continue;
        };
        if alive(pid) {
            continue;
        }
        match kind {
            "replaced" if !target.exists() => std::fs::rename(e.path(), target)
                .with_context(|| format!("cannot restore {}", target.display()))?,
            "replaced" | "staging" => {
                let _ = std::fs::remove_dir_all(e.path());
            }
            _ => {}
        }
    }
    Ok(())
}

/// The origin recorded in an existing output directory, if it has one.
fn recorded_origin(dir: &Path) -> Option<Origin> {
    let text = std::fs::read_to_string(dir.join(MARKER)).ok()?;
    serde_json::from_str(&text).ok()
}

impl OutputDir {
    /// Checks `target` and creates the staging directory.
    ///
    /// # Errors
    /// `target` is a file, or holds something other than an earlier output of the same command
    /// and subject (without `force`), or its parent cannot be written.
    pub fn prepare(target: &Path, origin: Origin, force: bool) -> Result<Self> {
        recover(target)?;
        if target.exists() && !target.is_dir() {
            bail!(
                "--out {}: is a file, not a directory; choose another path",
                target.display()
            );
        }
        if target.is_dir() && !force {
            let empty = std::fs::read_dir(target)
                .with_context(|| format!("cannot read {}", target.display()))?
                .next()
                .is_none();
            match recorded_origin(target) {
                Some(o) if o.command == origin.command && o.subject == origin.subject => {}
                _ if empty => {}
                Some(o) => bail!(
                    "--out {}: holds the output of `{} {}`; choose another directory, or pass \
                     --force to replace it whole",
                    target.display(),
                    o.command,
                    o.subject
                ),
                None => bail!(
                    "--out {}: is not empty and not an aiauv output; choose another directory, \
                     or pass --force to replace it whole",
                    target.display()
                ),
            }
        }
        let staging = sibling(target, "staging", std::process::id())?;
        if let Some(parent) = staging.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .with_context(|| format!("cannot create {}", parent.display()))?;
        }
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir(&staging)
            .with_context(|| format!("cannot write into {}", staging.display()))?;
        Ok(Self {
            target: target.to_path_buf(),
            staging,
            origin,
            committed: false,
        })
    }

    /// Where to write the files (the staging directory).
    pub fn path(&self) -> &Path {
        &self.staging
    }

    /// The directory the output will have once committed.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Moves the staging directory into place, replacing an earlier output whole.
    ///
    /// # Errors
    /// A rename or removal failed (the earlier output is put back where possible).
    pub fn commit(mut self) -> Result<()> {
        let marker = serde_json::to_string_pretty(&self.origin)?;
        std::fs::write(self.staging.join(MARKER), marker)
            .with_context(|| format!("cannot write into {}", self.staging.display()))?;
        let aside = sibling(&self.target, "replaced", std::process::id())?;
        let had = self.target.exists();
        if had {
            std::fs::rename(&self.target, &aside).with_context(|| {
                format!("cannot move the earlier {} aside", self.target.display())
            })?;
        }
        if let Err(e) = std::fs::rename(&self.staging, &self.target) {
            if had {
                let _ = std::fs::rename(&aside, &self.target);
            }
            return Err(e)
                .with_context(|| format!("cannot move {} into place", self.target.display()));
        }
        self.committed = true;
        if had {
            std::fs::remove_dir_all(&aside)
                .with_context(|| format!("cannot remove {}", aside.display()))?;
        }
        Ok(())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_dir_all(&self.staging);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("aiauv-outdir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn a_commit_replaces_an_earlier_output_whole() {
        let root = scratch("replace");
        let target = root.join("out");
        let o = OutputDir::prepare(&target, Origin::new("run", "a"), false).unwrap();
        std::fs::write(o.path().join("old.txt"), "old").unwrap();
        o.commit().unwrap();
        let o = OutputDir::prepare(&target, Origin::new("run", "a"), false).unwrap();
        std::fs::write(o.path().join("new.txt"), "new").unwrap();
        assert!(target.join("old.txt").exists(), "untouched until committed");
        o.commit().unwrap();
        assert!(!target.join("old.txt").exists());
        assert!(target.join("new.txt").exists());
        assert_eq!(
            std::fs::read_dir(&root).unwrap().count(),
            1,
            "no temporaries left"
        );
    }

    #[test]
    fn another_output_or_foreign_files_are_refused_without_force() {
        let root = scratch("refuse");
        let target = root.join("out");
        let o = OutputDir::prepare(&target, Origin::new("run", "a"), false).unwrap();
        o.commit().unwrap();
        let e = OutputDir::prepare(&target, Origin::new("run", "b"), false).unwrap_err();
        assert!(format!("{e:#}").contains("`run a`"), "{e:#}");
        let mine = root.join("mine");
        std::fs::create_dir_all(&mine).unwrap();
        std::fs::write(mine.join("notes.txt"), "keep").unwrap();
        let e = OutputDir::prepare(&mine, Origin::new("run", "a"), false).unwrap_err();
        assert!(format!("{e:#}").contains("--force"), "{e:#}");
        let o = OutputDir::prepare(&mine, Origin::new("run", "a"), true).unwrap();
        o.commit().unwrap();
        assert!(!mine.join("notes.txt").exists());
        let file = root.join("file");
        std::fs::write(&file, "x").unwrap();
        let e = OutputDir::prepare(&file, Origin::new("run", "a"), true).unwrap_err();
        assert!(format!("{e:#}").contains("is a file"), "{e:#}");
    }

    #[test]
    fn an_uncommitted_output_leaves_nothing_and_a_killed_one_is_recovered() {
        let root = scratch("drop");
        let target = root.join("out");
        {
            let o = OutputDir::prepare(&target, Origin::new("run", "a"), false).unwrap();
            std::fs::write(o.path().join("x"), "x").unwrap();
        }
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 0);
        // A process (of an id that cannot exist) killed between moving the earlier output aside
        // and moving its own into place, with its staging directory still there.
        let dead = u32::MAX - 1;
        let aside = sibling(&target, "replaced", dead).unwrap();
        std::fs::create_dir_all(&aside).unwrap();
        std::fs::write(aside.join("summary.json"), "{}").unwrap();
        std::fs::create_dir_all(sibling(&target, "staging", dead).unwrap()).unwrap();
        let o = OutputDir::prepare(&target, Origin::new("run", "a"), true).unwrap();
        assert!(
            target.join("summary.json").exists(),
            "the earlier output is back"
        );
        drop(o);
        assert_eq!(std::fs::read_dir(&root).unwrap().count(), 1);
    }
}
