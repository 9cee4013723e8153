//! Merging the shards of a sweep into the table and aggregate an unsharded run writes.

use super::error::{StudyProblem, SweepError};
use super::row::{Layout, Row};
use super::runner::{Finished, Shard, write_complete};
use super::study::Study;
use super::table::{ReadTable, meta, read_parquet};
use aiauv_sim::Scenario;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `shard-i-of-N.parquet` → (i, N).
fn shard_of(name: &str) -> Option<(u64, u64)> {
    let rest = name.strip_prefix("shard-")?.strip_suffix(".parquet")?;
    let (i, n) = rest.split_once("-of-")?;
    Some((i.parse().ok()?, n.parse().ok()?))
}

/// The study a table was made from (its text and base scenario travel in its metadata).
fn study_of(t: &ReadTable, path: &Path) -> Result<Study, SweepError> {
    let missing = |key: &str| SweepError::Table {
        path: path.into(),
        message: format!("no {key} in the metadata: not a table of aiauv sweep"),
    };
    let text = t.get(meta::STUDY).ok_or_else(|| missing(meta::STUDY))?;
    let base = t.get(meta::BASE).ok_or_else(|| missing(meta::BASE))?;
    Study::from_text(text, &path.display().to_string(), |_| {
        Scenario::from_toml(base).map_err(|e| StudyProblem {
            field: "base".into(),
            message: e.to_string(),
        })
    })
}

/// Checks every shard `shard-i-of-N.parquet` of `dir` is there (one N, every i), from one
/// study (the hash in each), with the columns of that study, each holding exactly its runs;
/// then writes what an unsharded sweep writes: `runs.csv`, `runs.parquet`, `aggregate.json`,
/// `aggregate.md` — the same rows, byte for byte, but for the wall times.
///
/// # Errors
/// [`SweepError::Merge`] naming what is missing or inconsistent; table and I/O errors.
pub fn merge(dir: &Path) -> Result<Finished, SweepError> {
    let start = Instant::now();
    let fail = |message: String| SweepError::Merge {
        dir: dir.into(),
        message,
    };
    let found = find_shards(dir)?;
    let mut study: Option<(Study, Layout, PathBuf)> = None;
    let mut rows: Vec<Row> = Vec::new();
    for (i, n, path) in &found {
        let t = read_parquet(path)?;
        let hash = t.get(meta::HASH).unwrap_or("").to_string();
        if study.is_none() {
            let s = study_of(&t, path)?;
            if s.hash != hash {
                return Err(SweepError::Mismatch {
                    path: path.clone(),
                    found: hash,
                    expected: format!(
                        "{} (this build, version {}, hashes its study differently: merge with the version that ran the shards)",
                        s.hash,
                        env!("CARGO_PKG_VERSION")
                    ),
                });
            }
            let layout = Layout::of(&s);
            study = Some((s, layout, path.clone()));
        }
        let (s, layout, first) = study.as_ref().expect("set above");
        if hash != s.hash {
            return Err(fail(format!(
                "{} is from another study (hash {hash}) than {} (hash {})",
                path.display(),
                first.display(),
                s.hash
            )));
        }
        let shard = Shard {
            index: *i,
            count: *n,
        };
        check_shard(&t, path, shard, s, layout).map_err(fail)?;
        rows.extend(t.rows);
    }
    let (study, layout, _) = study.expect("at least one shard");
    rows.sort_by_key(Row::run);
    let (aggregate, files) = write_complete(&study, &layout, &rows, dir)?;
    Ok(Finished {
        layout,
        rows,
        aggregate: Some(aggregate),
        files,
        resumed: 0,
        wall_s: start.elapsed().as_secs_f64(),
    })
}

/// Every `shard-i-of-N.parquet` of `dir`, sorted: one N, and every i of it there.
fn find_shards(dir: &Path) -> Result<Vec<(u64, u64, PathBuf)>, SweepError> {
    let fail = |message: String| SweepError::Merge {
        dir: dir.into(),
        message,
    };
    let mut found: Vec<(u64, u64, PathBuf)> = Vec::new();
    for e in std::fs::read_dir(dir).map_err(SweepError::io(dir))? {
        let e = e.map_err(SweepError::io(dir))?;
        if let Some((i, n)) = e.file_name().to_str().and_then(shard_of) {
            found.push((i, n, e.path()));
        }
    }
    found.sort();
    let Some(&(_, count, _)) = found.first() else {
        return Err(fail("no shard-i-of-N.parquet files in it".into()));
    };
    let counts: std::collections::BTreeSet<u64> = found.iter().map(|f| f.1).collect();
    if counts.len() > 1 {
        return Err(fail(format!(
            "shards of different counts N = {counts:?}; keep the shards of one sharding"
        )));
    }
    let missing: Vec<String> = (0..count)
        .filter(|i| !found.iter().any(|f| f.0 == *i))
        .map(|i| i.to_string())
        .collect();
    if !missing.is_empty() {
        return Err(fail(format!(
            "shard(s) {} of {count} missing (shard-i-of-{count}.parquet)",
            missing.join(", ")
        )));
    }
    Ok(found)
}

/// A shard's table says it is `shard`, has its study's columns and holds exactly its runs.
fn check_shard(
    t: &ReadTable,
    path: &Path,
    shard: Shard,
    s: &Study,
    layout: &Layout,
) -> Result<(), String> {
    let (i, n) = (shard.index, shard.count);
    if t.get(meta::SHARD) != Some(&format!("{i}/{n}")) {
        return Err(format!(
            "{} says it is shard {:?}",
            path.display(),
            t.get(meta::SHARD)
        ));
    }
    let columns: Vec<(String, _)> = layout
        .columns
        .iter()
        .map(|c| (c.name.clone(), c.kind))
        .collect();
    if t.columns != columns {
        return Err(format!(
            "{} does not have the columns of its study",
            path.display()
        ));
    }
    let expected: Vec<u64> = (0..s.runs()).filter(|r| shard.contains(*r)).collect();
    let got: Vec<u64> = t.rows.iter().map(Row::run).collect();
    if got != expected {
        return Err(format!(
            "{} holds {} runs, not the {} runs of shard {i}/{n}",
            path.display(),
            got.len(),
            expected.len()
        ));
    }
    Ok(())
}
