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
    Scenario(#[from] crate::ScenarioError),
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
    let bytes = std::fs::read(path).map_err(io(path))?;
    let text = String::from_utf8_lossy(&bytes);
    let whole = &text[..text.rfind('\n').map_or(0, |i| i + 1)];
    let mut lines = whole.split_inclusive('\n');
    let found = lines.next().unwrap_or("").trim_end();
    let expected = format!("# {}", name.replace('\n', " "));
    if found != expected {
        return Err(CompareError::Mismatch {
            path: path.into(),
            found: found.trim_start_matches("# ").into(),
            expected: name.into(),
        });
    }
    let rest: String = lines.collect();
    parse_runs(&rest).map_err(|(line, message)| CompareError::Corrupt {
        path: path.into(),
        line: line + 1,
        message,
    })
}
