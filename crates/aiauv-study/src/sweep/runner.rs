//! Running a study (or one shard of it) into a directory: every run in parallel, each row
//! appended to a journal as it finishes (so an interrupted sweep resumes), the table and the
//! aggregate written at the end.

use super::aggregate::{Aggregate, aggregate};
use super::error::SweepError;
use super::row::{Layout, Row, failed_row, row};
use super::study::{Sample, Study};
use super::table::{self, PARQUET, csv_bytes, meta, write_atomic, write_parquet};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

/// Shard `index` of `count`: the runs `r` with `r % count == index` (strided, so every shard
/// gets a share of every region of a grid).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// `0..count`.
    pub index: u64,
    /// Number of shards.
    pub count: u64,
}

impl std::str::FromStr for Shard {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, SweepError> {
        let bad = || SweepError::Shard { given: s.into() };
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }
}

impl Shard {
    /// Whether run `r` belongs to this shard.
    pub fn contains(&self, r: u64) -> bool {
        r % self.count == self.index
    }

    /// `shard-i-of-N`.
    pub fn stem(&self) -> String {
        format!("shard-{}-of-{}", self.index, self.count)
    }

    /// `DIR/shard-i-of-N.parquet`.
    pub fn file(&self, dir: &Path) -> PathBuf {
        dir.join(format!("{}.parquet", self.stem()))
    }
}

/// How to run a sweep.
#[derive(Default)]
pub struct Options<'a> {
    /// Only this shard (none: every run, and the complete table and aggregate).
    pub shard: Option<Shard>,
    /// Continue the unfinished sweep in the directory (its journal) instead of refusing it.
    pub resume: bool,
    /// Set to stop: runs not started are left for `resume` (as they are when
    /// [`aiauv_sim::interrupt::request`] is called, by Ctrl-C say: a run it interrupts is not
    /// written).
    pub cancel: Option<&'a AtomicBool>,
    /// Called after every run with (runs done, runs of the shard).
    pub progress: Option<&'a (dyn Fn(usize, usize) + Sync)>,
}

/// What a sweep wrote.
#[derive(Debug, Clone)]
pub struct Finished {
    /// The table's columns.
    pub layout: Layout,
    /// Its rows, by run index.
    pub rows: Vec<Row>,
    /// The aggregate (complete sweeps and merges; none for a shard).
    pub aggregate: Option<Aggregate>,
    /// Files written.
    pub files: Vec<PathBuf>,
    /// Runs taken from the journal of an earlier attempt.
    pub resumed: usize,
    /// Wall-clock time of this invocation (s).
    pub wall_s: f64,
}

#[derive(Serialize, Deserialize, PartialEq)]
struct JournalHeader {
    study_hash: String,
    shard: String,
    runs: usize,
}

fn shard_name(shard: Option<Shard>) -> String {
    shard.map_or("all".into(), |s| format!("{}/{}", s.index, s.count))
}

fn journal_path(dir: &Path, shard: Option<Shard>) -> PathBuf {
    dir.join(format!(
        ".journal-{}.jsonl",
        shard.map_or("all".into(), |s| s.stem())
    ))
}

/// The rows of a journal, and the byte length of its intact part: only lines that end with a
/// newline count (a line cut short by an interruption is dropped). A journal without an intact
/// header is empty.
fn read_journal(path: &Path, header: &JournalHeader) -> Result<(Vec<Row>, u64), SweepError> {
    let text = std::fs::read(path).map_err(SweepError::io(path))?;
    let mut lines = text
        .split_inclusive(|b| *b == b'\n')
        .take_while(|l| l.ends_with(b"\n"));
    let found = lines
        .next()
        .and_then(|l| serde_json::from_slice::<JournalHeader>(l).ok());
    let mut good = match found {
        None => return Ok((Vec::new(), 0)),
        Some(h) if h != *header => {
            return Err(SweepError::Mismatch {
                path: path.into(),
                found: format!("{} (shard {})", h.study_hash, h.shard),
                expected: format!("{} (shard {})", header.study_hash, header.shard),
            });
        }
        Some(_) => text.iter().position(|b| *b == b'\n').map_or(0, |i| i + 1),
    };
    let mut rows = Vec::new();
    for l in lines {
        let Ok(r) = serde_json::from_slice::<Row>(l) else {
            break;
        };
        rows.push(r);
        good += l.len();
    }
    Ok((rows, good as u64))
}

/// Opens the journal for appending: fresh with a header, or (on resume) truncated to its intact
/// part; returns the rows already done.
fn open_journal(
    path: &Path,
    header: &JournalHeader,
    resume: bool,
) -> Result<(std::fs::File, Vec<Row>), SweepError> {
    if path.exists() {
        let (rows, good) = read_journal(path, header)?;
        if !resume {
            return Err(SweepError::Unfinished {
                journal: path.into(),
                done: rows.len(),
            });
        }
        if good > 0 {
            let f = std::fs::OpenOptions::new()
                .append(true)
                .open(path)
                .map_err(SweepError::io(path))?;
            f.set_len(good).map_err(SweepError::io(path))?;
            return Ok((f, rows));
        }
    }
    let mut f = std::fs::File::create(path).map_err(SweepError::io(path))?;
    let mut line = serde_json::to_vec(header).expect("a header serialises");
    line.push(b'\n');
    f.write_all(&line).map_err(SweepError::io(path))?;
    Ok((f, Vec::new()))
}

/// One run, never panicking out: a panic in the simulator is a row with status `panicked`.
/// `None` when the run was interrupted (it is left for `resume`, never written as a row).
fn run_one(layout: &Layout, s: &Sample) -> Option<Row> {
    let start = Instant::now();
    let result =
        std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| aiauv_sim::run(&s.scenario)));
    let wall = start.elapsed().as_secs_f64();
    Some(match result {
        Ok(r) if aiauv_sim::cut_short(&r) => return None,
        Ok(r) => row(layout, s, &r, wall),
        Err(p) => {
            let msg = p
                .downcast_ref::<&str>()
                .map(|m| m.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "the simulator panicked".into());
            failed_row(
                layout,
                s,
                aiauv_sim::outcome::RunStatus::Panicked,
                &msg,
                wall,
            )
        }
    })
}

/// The metadata of a table of `study`.
fn table_meta(study: &Study, shard: Option<Shard>) -> [(&'static str, String); 4] {
    [
        (meta::HASH, study.hash.clone()),
        (meta::STUDY, study.text.clone()),
        (meta::BASE, study.base_toml.clone()),
        (meta::SHARD, shard_name(shard)),
    ]
}

/// Writes the complete table (`runs.csv`, `runs.parquet` with the feature) and the aggregate
/// (`aggregate.json`, `aggregate.md`) of `rows` (every run, in order).
pub(crate) fn write_complete(
    study: &Study,
    layout: &Layout,
    rows: &[Row],
    dir: &Path,
) -> Result<(Aggregate, Vec<PathBuf>), SweepError> {
    let mut files = Vec::new();
    let csv = dir.join("runs.csv");
    write_atomic(&csv, &csv_bytes(layout, rows))?;
    files.push(csv);
    if PARQUET {
        let pq = dir.join("runs.parquet");
        let m = table_meta(study, None);
        let m: Vec<(&str, &str)> = m.iter().map(|(k, v)| (*k, v.as_str())).collect();
        write_parquet(&pq, layout, rows, &m)?;
        files.push(pq);
    }
    let agg = aggregate(study, layout, rows);
    let json = dir.join("aggregate.json");
    let mut text = serde_json::to_string_pretty(&agg).expect("an aggregate serialises");
    text.push('\n');
    write_atomic(&json, text.as_bytes())?;
    files.push(json);
    let md = dir.join("aggregate.md");
    write_atomic(&md, agg.markdown().as_bytes())?;
    files.push(md);
    Ok((agg, files))
}

/// The runs of `todo` on the rayon pool, each appended to the journal (`jpath`) as it finishes
/// and counted to the progress (from `resumed` of `total`); `None` for a run a stop request
/// left undone.
fn run_parallel(
    layout: &Layout,
    todo: &[&Sample],
    (journal, jpath): (&Mutex<std::fs::File>, &Path),
    (resumed, total): (usize, usize),
    opts: &Options,
) -> Vec<Result<Option<Row>, SweepError>> {
    use rayon::prelude::*;
    let done = AtomicUsize::new(resumed);
    if let Some(p) = opts.progress {
        p(resumed, total);
    }
    todo.par_iter()
        .map(|s| {
            let stop = || {
                aiauv_sim::interrupt::requested()
                    || opts.cancel.is_some_and(|c| c.load(Ordering::Relaxed))
            };
            if stop() {
                return Ok(None);
            }
            let Some(r) = run_one(layout, s) else {
                return Ok(None);
            };
            let mut line = serde_json::to_vec(&r).expect("a row serialises");
            line.push(b'\n');
            journal
                .lock()
                .expect("no writer panics holding the journal")
                .write_all(&line)
                .map_err(SweepError::io(&jpath))?;
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if let Some(p) = opts.progress {
                p(d, total);
            }
            Ok(Some(r))
        })
        .collect()
}

/// Runs `study` (or the shard of `opts`) into `dir`.
///
/// Every run's scenario is built and checked first (an invalid one anywhere in the study stops
/// the sweep before it starts, whatever the shard). The runs then go in parallel on the current
/// rayon pool, each appended to `DIR/.journal-….jsonl` when it finishes; a failing run is a row
/// with its reason. At the end a shard writes `DIR/shard-i-of-N.parquet`, a complete sweep the
/// table and the aggregate (`write_complete`); the journal is removed.
///
/// # Errors
/// [`SweepError::Invalid`] before anything runs; [`SweepError::Unfinished`] when the directory
/// holds an interrupted sweep and `resume` is off; [`SweepError::Mismatch`] when its journal is
/// another study's; [`SweepError::Interrupted`] when `cancel` was set;
/// [`SweepError::NoParquet`] for a shard without Parquet support; I/O errors.
pub fn run_sweep(study: &Study, dir: &Path, opts: &Options) -> Result<Finished, SweepError> {
    let start = Instant::now();
    if opts.shard.is_some() && !PARQUET {
        return Err(SweepError::NoParquet { what: "a shard" });
    }
    let layout = Layout::of(study);
    let samples = study.samples(|r| opts.shard.is_none_or(|s| s.contains(r)))?;
    std::fs::create_dir_all(dir).map_err(SweepError::io(dir))?;
    let jpath = journal_path(dir, opts.shard);
    let header = JournalHeader {
        study_hash: study.hash.clone(),
        shard: shard_name(opts.shard),
        runs: samples.len(),
    };
    let (file, mut rows) = open_journal(&jpath, &header, opts.resume)?;
    rows.retain(|r| samples.binary_search_by_key(&r.run(), |s| s.run).is_ok());
    rows.sort_by_key(Row::run);
    rows.dedup_by_key(|r| r.run());
    let resumed = rows.len();
    let todo: Vec<&Sample> = samples
        .iter()
        .filter(|s| rows.binary_search_by_key(&s.run, Row::run).is_err())
        .collect();
    let journal = Mutex::new(file);
    let new = run_parallel(
        &layout,
        &todo,
        (&journal, &jpath),
        (resumed, samples.len()),
        opts,
    );
    let total = samples.len();
    for r in new {
        if let Some(r) = r? {
            rows.push(r);
        }
    }
    if rows.len() < total {
        return Err(SweepError::Interrupted {
            done: rows.len(),
            total,
        });
    }
    rows.sort_by_key(Row::run);
    let (aggregate, files) = write_outputs(study, &layout, &rows, dir, opts.shard)?;
    drop(journal);
    std::fs::remove_file(&jpath).map_err(SweepError::io(&jpath))?;
    Ok(Finished {
        layout,
        rows,
        aggregate,
        files,
        resumed,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// What a finished sweep writes: a shard's Parquet table, or the whole study's tables and
/// aggregate.
fn write_outputs(
    study: &Study,
    layout: &Layout,
    rows: &[Row],
    dir: &Path,
    shard: Option<Shard>,
) -> Result<(Option<Aggregate>, Vec<PathBuf>), SweepError> {
    Ok(match shard {
        Some(shard) => {
            let path = shard.file(dir);
            let m = table_meta(study, Some(shard));
            let m: Vec<(&str, &str)> = m.iter().map(|(k, v)| (*k, v.as_str())).collect();
            write_parquet(&path, layout, rows, &m)?;
            (None, vec![path])
        }
        None => {
            let (a, f) = write_complete(study, layout, rows, dir)?;
            (Some(a), f)
        }
    })
}

/// The table of a finished sweep read back (`runs.parquet`).
///
/// # Errors
/// As `table::read_parquet`.
pub fn read_table(path: &Path) -> Result<table::ReadTable, SweepError> {
    table::read_parquet(path)
}
