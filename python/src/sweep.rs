//! `aiauv.sweep()`: a study file run as `aiauv sweep STUDY --out DIR` does, its table returned
//! as columns (numpy arrays for numbers, lists for text).

use crate::convert::json_to_py;
use crate::errors::SweepError;
use aiauv_study::sweep::{Cell, Kind, Options, Shard, Study, run_sweep};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Runs the study file `study` into the directory `out` as the CLI does (`runs.csv`, the
/// journal and `aggregate.json`/`.md` are written there — the CLI's figures are not; the
/// directory is created), every run in parallel with the GIL released. Rows are those of
/// `aiauv sweep`: the same study gives the same values. `shard="i/N"` runs one shard only; `resume=True` continues an interrupted sweep.
///
/// Returns a dict: `table` (column name → numpy array for numbers, integers and booleans —
/// missing values NaN — or a list for text; `pandas.DataFrame(result["table"])` makes the
/// table), `aggregate` (the dict of `aggregate.json`, or None for a shard), `files` (paths
/// written) and `wall_time_s`.
///
/// Raises `SweepError` for a study that cannot be read or is invalid (every problem listed),
/// an unfinished sweep in `out` without `resume`, or a file that cannot be written.
#[pyfunction]
#[pyo3(signature = (study, out, shard = None, resume = false))]
pub fn sweep<'py>(
    py: Python<'py>,
    study: PathBuf,
    out: PathBuf,
    shard: Option<String>,
    resume: bool,
) -> PyResult<Bound<'py, PyDict>> {
    let err = |e: aiauv_study::sweep::SweepError| SweepError::new_err(e.to_string());
    let shard = shard.map(|s| s.parse::<Shard>()).transpose().map_err(err)?;
    let study = Study::from_file(&study).map_err(err)?;
    let fin = py
        .detach(move || {
            let opts = Options {
                shard,
                resume,
                ..Options::default()
            };
            run_sweep(&study, &out, &opts)
        })
        .map_err(err)?;
    let table = PyDict::new(py);
    for (j, col) in fin.layout.columns.iter().enumerate() {
        let cells = fin.rows.iter().map(|r| &r.0[j]);
        match col.kind {
            Kind::Text => {
                let v: Vec<Option<String>> = cells
                    .map(|c| match c {
                        Cell::T(t) => t.clone(),
                        _ => None,
                    })
                    .collect();
                table.set_item(&col.name, v)?;
            }
            _ => {
                let v: Vec<f64> = cells
                    .map(|c| match c {
                        Cell::U(u) => *u as f64,
                        Cell::F(f) => f.unwrap_or(f64::NAN),
                        Cell::B(b) => b.map_or(f64::NAN, |b| f64::from(u8::from(b))),
                        Cell::T(_) => f64::NAN,
                    })
                    .collect();
                table.set_item(&col.name, PyArray1::from_vec(py, v))?;
            }
        }
    }
    let d = PyDict::new(py);
    d.set_item("table", table)?;
    let aggregate = match &fin.aggregate {
        Some(a) => json_to_py(
            py,
            &serde_json::to_value(a).map_err(|e| SweepError::new_err(e.to_string()))?,
        )?,
        None => py.None(),
    };
    d.set_item("aggregate", aggregate)?;
    let files: Vec<String> = fin.files.iter().map(|p| p.display().to_string()).collect();
    d.set_item("files", files)?;
    d.set_item("wall_time_s", fin.wall_s)?;
    Ok(d)
}
