//! The 1,000-run benchmark: case 2 on the AIAUV with the inertia estimate drawn uniformly from
//! [0.3, 1.7] (`studies/case2-inertia.toml`), every core, the table and aggregate written.
//!
//! `cargo bench -p aiauv-study --features parquet --bench sweep [-- STUDY [OUT]]`: another study
//! file in place of the default one, and a directory to keep its outputs in.
//!
//! Log (2-core CI-like machine, shared):
//! see the README's "Sweeps" section for the measured figures.

use aiauv_study::sweep::{Options, Study, run_sweep};
use std::path::PathBuf;
use std::time::Instant;

fn main() {
    let default = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../studies/case2-inertia.toml"
    );
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let path = PathBuf::from(args.first().map_or(default, String::as_str));
    let study = Study::from_file(&path).expect("the study is valid");
    // A second argument keeps the outputs there.
    let keep = args.get(1).map(PathBuf::from);
    let dir = keep.clone().unwrap_or_else(|| {
        std::env::temp_dir().join(format!("aiauv-sweep-bench-{}", std::process::id()))
    });
    let _ = std::fs::remove_dir_all(&dir);
    let threads = rayon::current_num_threads();
    let start = Instant::now();
    let f = run_sweep(&study, &dir, &Options::default()).expect("the sweep runs");
    let wall = start.elapsed().as_secs_f64();
    let a = f.aggregate.expect("a complete sweep has an aggregate");
    let run_s: f64 = f
        .rows
        .iter()
        .filter_map(|r| r.0[f.layout.outcome(aiauv_study::sweep::at::WALL)].number())
        .sum();
    println!(
        "{}: {} runs on {threads} threads in {wall:.2} s wall ({:.1} runs/s, {:.1} runs/s/core; {:.1} ms per run inside the runs)",
        study.spec.name,
        f.rows.len(),
        f.rows.len() as f64 / wall,
        f.rows.len() as f64 / wall / threads as f64,
        1e3 * run_s / f.rows.len() as f64
    );
    println!(
        "converged {:.1} %, HJI held {:.1} %, completed {:.1} %",
        100.0 * a.rates.converged,
        100.0 * a.rates.hji_held,
        100.0 * a.rates.completed
    );
    if keep.is_none() {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
