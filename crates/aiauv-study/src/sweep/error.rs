//! The errors of a sweep.

use std::fmt;
use std::path::PathBuf;

/// One problem of a study file, named by the field (or scenario path) it concerns.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyProblem {
    /// Where: `param[2].uniform`, `set."simulation.t_end"`, `run 17`, …
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for StudyProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

fn list(p: &[StudyProblem]) -> String {
    p.iter()
        .map(|p| format!("  - {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Why a sweep could not be set up, run, resumed or merged.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
    /// The study file is not valid TOML or not a study (unknown key, wrong type).
    #[error("the study file {path} is not valid: {message}")]
    Parse {
        /// The file.
        path: String,
        /// The parser's message (line, column, what was expected).
        message: String,
    },
    /// The study was read, but some of its fields, paths or sampled scenarios are invalid; every
    /// problem found is listed (nothing has run).
    #[error("the study is invalid (nothing was run):\n{}", list(.0))]
    Invalid(Vec<StudyProblem>),
    /// `--shard` was not `i/N` with `0 ≤ i < N`.
    #[error("invalid shard {given:?}: expected i/N with 0 <= i < N, e.g. 0/4")]
    Shard {
        /// What was given.
        given: String,
    },
    /// The output directory holds an unfinished sweep and `--resume` was not given.
    #[error(
        "{} holds an interrupted sweep ({done} runs done); continue it with --resume, or delete that file",
        .journal.display()
    )]
    Unfinished {
        /// The journal of the unfinished sweep.
        journal: PathBuf,
        /// Runs it holds.
        done: usize,
    },
    /// A journal, shard or table belongs to another study (or another shard).
    #[error(
        "{} belongs to another study or shard (study hash {found}, expected {expected}); use another output directory",
        .path.display()
    )]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// Its study hash.
        found: String,
        /// The hash of this study.
        expected: String,
    },
    /// The merge found shards missing, of different counts, or from different studies.
    #[error("cannot merge {}: {message}", .dir.display())]
    Merge {
        /// The directory.
        dir: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A shard or table file could not be read or written as Parquet.
    #[error("{}: {message}", .path.display())]
    Table {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// The sweep was stopped before every run was done; `--resume` continues it.
    #[error("the sweep was interrupted after {done} of {total} runs; continue it with --resume")]
    Interrupted {
        /// Runs done (kept in the journal).
        done: usize,
        /// Runs of the shard.
        total: usize,
    },
    /// This build has no Parquet support (the `parquet` feature of aiauv-study).
    #[error("{what} needs Parquet support; rebuild with the `parquet` feature")]
    NoParquet {
        /// What needed it.
        what: &'static str,
    },
    /// An output could not be written in place.
    #[error(transparent)]
    Write(#[from] aiauv_sim::atomic::AtomicWriteError),
    /// An input or output error (the cause is its source).
    #[error("cannot read or write {}", .path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The error.
        #[source]
        source: std::io::Error,
    },
}

impl SweepError {
    pub(crate) fn io(path: impl Into<PathBuf>) -> impl FnOnce(std::io::Error) -> Self {
        let path = path.into();
        move |source| SweepError::Io { path, source }
    }
}
