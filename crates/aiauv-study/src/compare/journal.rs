//! The runs of a comparison as CSV (`runs.csv`), and its journal: the same records appended as
//! each run finishes, after a header line naming the comparison, so that an interrupted
//! comparison resumes where it stopped. Numbers are written in their shortest form that reads
//! back to the same `f64` (so a resumed comparison equals an uninterrupted one, bit for bit).

use super::CompareRun;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Why a comparison could not run, resume or write its journal.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CompareError {
    /// A scene could not be drawn, or the template is invalid.
    #[error(transparent)]
    Scenario(#[from] aiauv_sim::ScenarioError),
    /// The comparison is larger than its bounds allow.
    #[error("{0}")]
    TooLarge(String),
    /// A journal belongs to another comparison.
    #[error(
        "{} is the journal of another comparison ({found}); this one is {expected}: give the same options to --resume it, or --force to start over",
        .path.display()
    )]
    Mismatch {
        /// The journal.
        path: PathBuf,
        /// What it holds.
        found: String,
        /// What this comparison is.
        expected: String,
    },
    /// A record of the journal could not be read.
    #[error("{}: line {line} is not a run of the comparison: {message}", .path.display())]
    Corrupt {
        /// The journal.
        path: PathBuf,
        /// Line (1-based).
        line: usize,
        /// What the reader said.
        message: String,
    },
    /// The comparison was stopped (Ctrl-C) before every run was done.
    #[error(
        "the comparison was interrupted after {done} of {total} runs; continue it with --resume"
    )]
    Interrupted {
        /// Runs done (kept in the journal).
        done: usize,
        /// Runs in all.
        total: usize,
    },
    /// Shards that do not make up one comparison.
    #[error("cannot merge the shards in {}: {message}", .dir.display())]
    Merge {
        /// The directory (or the shard's file).
        dir: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An input or output error.
    #[error("cannot read or write {}", .path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> CompareError + '_ {
    move |source| CompareError::Io {
        path: path.into(),
        source,
    }
}

/// The CSV header of the runs.
fn header_line() -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.serialize(super::score::placeholder())
        .expect("a run serialises");
    let bytes = w.into_inner().expect("writing to memory");
    let end = bytes.iter().position(|b| *b == b'\n').map_or(0, |i| i + 1);
    bytes[..end].to_vec()
}

/// One record, without the header (one line: reasons are kept on one line).
fn record_line(r: &CompareRun) -> Vec<u8> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    w.serialize(r).expect("a run serialises");
    w.into_inner().expect("writing to memory")
}

/// `runs.csv`: a header and one record per run.
pub fn runs_csv(runs: &[CompareRun]) -> String {
    let mut out = header_line();
    for r in runs {
        out.extend(record_line(r));
    }
    String::from_utf8(out).expect("the records are UTF-8")
}

/// The runs of a CSV text written by [`runs_csv`] (the header first).
///
/// # Errors
/// The first record that is not a run (its line and why).
pub fn parse_runs(text: &str) -> Result<Vec<CompareRun>, (usize, String)> {
    let mut rd = csv::Reader::from_reader(text.as_bytes());
    rd.deserialize()
        .enumerate()
        .map(|(k, r)| r.map_err(|e| (k + 2, e.to_string())))
        .collect()
}

/// The journal of a comparison being run: appended to as runs finish.
pub struct Journal {
    path: PathBuf,
    file: Mutex<std::fs::File>,
}

impl Journal {
    /// A new journal at `path` for the comparison `name` (one line, e.g. its options as JSON),
    /// holding `done` already.
    ///
    /// # Errors
    /// [`CompareError::Io`].
    pub fn create(path: &Path, name: &str, done: &[CompareRun]) -> Result<Self, CompareError> {
        let mut text = format!("# {}\n", name.replace('\n', " ")).into_bytes();
        text.extend(header_line());
        for r in done {
            text.extend(record_line(r));
        }
        let mut file = std::fs::File::create(path).map_err(io(path))?;
        file.write_all(&text).map_err(io(path))?;
        Ok(Self {
            path: path.into(),
            file: Mutex::new(file),
        })
    }

    /// Appends a finished run (a whole line in one write).
    ///
    /// # Errors
    /// [`CompareError::Io`].
    pub fn append(&self, r: &CompareRun) -> Result<(), CompareError> {
        let line = record_line(r);
        let mut f = self
            .file
            .lock()
            .expect("no writer panics holding the journal");
        f.write_all(&line).map_err(io(&self.path))?;
        f.flush().map_err(io(&self.path))
    }

    /// Where it is.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// The runs of the journal at `path`, which must be of the comparison `name`. Only lines that
/// end with a newline count: a record cut short by an interruption is dropped.
///
/// # Errors
/// [`CompareError::Mismatch`] for another comparison's journal, [`CompareError::Corrupt`] for a
/// whole line that is not a run, [`CompareError::Io`].
pub fn read_journal(path: &Path, name: &str) -> Result<Vec<CompareRun>, CompareError> {
    let (found, runs) = read_named(path)?;
    if found != name.replace('\n', " ") {
        return Err(CompareError::Mismatch {
            path: path.into(),
            found,
            expected: name.into(),
        });
    }
    Ok(runs)
}

/// The comparison a journal (or a shard's file, which is its finished journal) names, and its
/// runs. Only lines that end with a newline count.
///
/// # Errors
/// [`CompareError::Corrupt`] for a whole line that is not a run, [`CompareError::Io`].
pub fn read_named(path: &Path) -> Result<(String, Vec<CompareRun>), CompareError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let text = String::from_utf8_lossy(&bytes);
    let whole = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
    let mut lines = whole.split_inclusive('\n');
    let name = lines.next().unwrap_or("").trim_end();
    let name = name.strip_prefix("# ").unwrap_or(name).to_string();
    let rest: String = lines.collect();
    let runs = parse_runs(&rest).map_err(|(line, message)| CompareError::Corrupt {
        path: path.into(),
        line: line + 1,
        message,
    })?;
    Ok((name, runs))
}

/// `DIR/shard-i-of-N.csv`: the finished journal of one shard of a comparison.
pub fn shard_file(dir: &Path, shard: crate::sweep::Shard) -> PathBuf {
    dir.join(format!("{}.csv", shard.stem()))
}

/// The `shard-i-of-N.csv` files of `dir`, sorted by `i`: every `i` of one `N`, or the error
/// saying which are missing or mixed.
fn shard_files(dir: &Path) -> Result<Vec<(u64, u64, PathBuf)>, CompareError> {
    let fail = |message: String| CompareError::Merge {
        dir: dir.into(),
        message,
    };
    let mut found: Vec<(u64, u64, PathBuf)> = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io(dir))? {
        let path = entry.map_err(io(dir))?.path();
        let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
        let Some(stem) = name.as_deref().and_then(|n| n.strip_suffix(".csv")) else {
            continue;
        };
        let Some((i, n)) = stem
            .strip_prefix("shard-")
            .and_then(|r| r.split_once("-of-"))
        else {
            continue;
        };
        if let (Ok(i), Ok(n)) = (i.parse(), n.parse()) {
            found.push((i, n, path));
        }
    }
    found.sort();
    let Some(&(_, count, _)) = found.first() else {
        return Err(fail(
            "no shard-i-of-N.csv in it (each `compare --shard i/N --out DIR` writes one)".into(),
        ));
    };
    if let Some((_, other, p)) = found.iter().find(|(_, n, _)| *n != count) {
        return Err(fail(format!(
            "shards of {count} and of {other} ({}) are mixed",
            p.display()
        )));
    }
    let have: Vec<u64> = found.iter().map(|(i, _, _)| *i).collect();
    let missing: Vec<String> = (0..count)
        .filter(|i| !have.contains(i))
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() || have.len() as u64 != count {
        return Err(fail(format!(
            "{} of {count} shards there; missing: {}",
            have.len(),
            missing.join(", ")
        )));
    }
    Ok(found)
}

/// The comparison whose shards `DIR/shard-i-of-N.csv` are (every `i` of one `N`, all naming
/// the same comparison, each holding exactly the runs of its shard), and their runs together
/// in (scene, method) order: what the unsharded comparison gives.
///
/// # Errors
/// [`CompareError::Merge`] for missing, extra or foreign shards, or a shard with runs missing
/// or not its own; what reading a shard gives.
pub fn merge_shards(dir: &Path) -> Result<(super::CompareSpec, Vec<CompareRun>), CompareError> {
    let fail = |message: String| CompareError::Merge {
        dir: dir.into(),
        message,
    };
    let found = shard_files(dir)?;
    let mut whole: Option<(String, super::CompareSpec)> = None;
    let mut runs = Vec::new();
    for (index, count, path) in &found {
        let (name, mut part) = read_named(path)?;
        let spec = match &whole {
            None => {
                let spec = super::CompareSpec::from_identity(&name, path)?;
                whole = Some((name.clone(), spec.clone()));
                spec
            }
            Some((first, spec)) if *first == name => spec.clone(),
            Some(_) => {
                return Err(fail(format!(
                    "{} is a shard of another comparison than {}",
                    path.display(),
                    found[0].2.display()
                )));
            }
        };
        let shard = super::CompareSpec {
            shard: Some(crate::sweep::Shard {
                index: *index,
                count: *count,
            }),
            ..spec
        };
        part.sort_by_key(|r| (r.scene, r.method));
        let expected: Vec<(u64, super::AvoidMethod)> = (0..shard.scenes)
            .flat_map(|k| shard.methods(k).map(move |m| (k, m)))
            .collect();
        let got: Vec<(u64, super::AvoidMethod)> =
            part.iter().map(|r| (r.scene, r.method)).collect();
        if got != expected {
            let stray = got.iter().find(|r| !expected.contains(r));
            return Err(fail(match stray {
                Some((k, m)) => format!(
                    "{} holds a run that is not of its shard (scene {k}, {})",
                    path.display(),
                    m.name()
                ),
                None => format!(
                    "{} holds {} runs, its shard has {}",
                    path.display(),
                    got.len(),
                    expected.len()
                ),
            }));
        }
        runs.extend(part);
    }
    runs.sort_by_key(|r| (r.scene, r.method));
    let (_, spec) = whole.expect("at least one shard");
    Ok((spec, runs))
}
