//! Monte Carlo sweeps: a study file varies fields of a base scenario (uniform, normal,
//! log-uniform, choice, full-factorial grids; random obstacle scenes), and every run becomes a
//! row of one table.
//!
//! ```text
//! study (spec, paths, dist) ─► samples (checked, one ChaCha8 stream per run)
//!        │                              │
//!        ▼                              ▼
//!  slurm (batch script)     runner (rayon, journal, --shard i/N) ─► table (CSV, Parquet)
//!                                       │                              ▲
//!                                       ▼                              │
//!                                 aggregate ◄──────────────────── merge (shards)
//! ```
//!
//! Run `r` draws its values from ChaCha8 seeded with the study's seed, stream `r`: its row does
//! not depend on the threads, the order or the sharding. Only `wall_time_s` (the last column)
//! differs between two runs of a study.

mod aggregate;
mod dist;
mod error;
mod merge;
mod path;
mod row;
mod runner;
mod slurm;
mod spec;
mod study;
mod table;

pub use aggregate::{Aggregate, AtValue, ParamReport, Quantiles, Rates, Stretch, quantiles};
pub use dist::{Dist, GridSpec, NormalSpec, RangeSpec};
pub use error::{StudyProblem, SweepError};
pub use merge::merge;
pub use path::{FieldPath, Segment};
pub use row::{Cell, Column, Kind, Layout, OUTCOMES, Row, at};
pub use runner::{Finished, Options, Shard, read_table, run_sweep};
pub use slurm::{SlurmJob, SlurmWork, batch_script, shell_quote};
pub use spec::{ParamSpec, ReportSpec, ScenesSpec, StudySpec};
pub use study::{MAX_RUNS, Param, Sample, Study, load_base};
pub use table::{PARQUET, ReadTable, csv_bytes};
