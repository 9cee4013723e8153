//! `aiauv sweep`: Monte Carlo studies on one machine (`sweep STUDY`), sharded (`--shard i/N`),
//! merged (`sweep merge DIR`) and as a Slurm job array (`sweep slurm STUDY --shards N`).

use crate::figures::register_font;
use crate::output::temp_path;
use crate::slurm::SlurmArgs;
use aiauv_study::sweep::{
    Finished, Kind, Options, Row, Shard, SlurmWork, Study, SweepError, at, merge, run_sweep,
};
use anyhow::{Context, Result, anyhow};
use clap::{Args, Subcommand};
use plotters::prelude::*;
use std::io::{IsTerminal as _, Write as _};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// `aiauv sweep STUDY --out DIR`, or one of its subcommands.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    action: Option<SweepAction>,
    /// The study file (TOML).
    #[arg(required = true)]
    study: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out/sweep")]
    out: PathBuf,
    /// Run only shard i of N (0 ≤ i < N): writes DIR/shard-i-of-N.parquet.
    #[arg(long)]
    shard: Option<String>,
    /// Continue the interrupted sweep in DIR.
    #[arg(long)]
    resume: bool,
    /// Worker threads (default: every core, or RAYON_NUM_THREADS).
    #[arg(long)]
    threads: Option<usize>,
    /// Skip the figures.
    #[arg(long)]
    no_figures: bool,
}

// Parsed once from the command line: the size of a variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum SweepAction {
    /// Merge DIR/shard-i-of-N.parquet into the table and aggregate of an unsharded sweep.
    Merge {
        /// The directory of the shards.
        dir: PathBuf,
        /// Skip the figures.
        #[arg(long)]
        no_figures: bool,
    },
    /// Write a Slurm job-array batch script: one shard per array task, the merge after them.
    Slurm {
        /// The study file (TOML).
        study: PathBuf,
        /// Output directory of the sweep (shared by the nodes).
        #[arg(long, default_value = "out/sweep")]
        out: PathBuf,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
}

/// Runs `aiauv sweep …`.
pub fn run(a: SweepArgs) -> Result<ExitCode> {
    match a.action {
        Some(SweepAction::Merge { dir, no_figures }) => {
            let f = merge(&dir)?;
            report(&dir, &f, no_figures, "merged")
        }
        Some(SweepAction::Slurm { study, out, slurm }) => {
            // The study is checked here, so that the cluster never queues an invalid one.
            let s = Study::from_file(&study)?;
            s.samples(|_| false)?;
            slurm.write(SlurmWork::Sweep { study }, &out, &s.spec.name, s.runs())?;
            Ok(ExitCode::SUCCESS)
        }
        None => {
            let path = a.study.expect("clap requires the study");
            let shard: Option<Shard> = a.shard.as_deref().map(str::parse).transpose()?;
            let study = Study::from_file(&path)?;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(a.threads.unwrap_or(0))
                .build()
                .context("cannot start the worker threads")?;
            let bar = progress_bar(study.runs(), shard);
            let tick = |done: usize, total: usize| {
                bar.set_length(total as u64);
                bar.set_position(done as u64);
            };
            let opts = Options {
                shard,
                resume: a.resume,
                cancel: None,
                progress: Some(&tick),
            };
            let f = pool.install(|| run_sweep(&study, &a.out, &opts));
            bar.finish_and_clear();
            let f = match f {
                Err(e @ SweepError::Interrupted { .. }) => {
                    // Nothing is reported as a result: the finished runs wait in the journal.
                    eprintln!("error: {e}");
                    eprintln!(
                        "       the finished runs are kept in {}; no table or aggregate was written",
                        a.out.display()
                    );
                    return Ok(ExitCode::from(crate::progress::INTERRUPTED));
                }
                f => f?,
            };
            let what = match shard {
                Some(s) => format!("shard {}/{}", s.index, s.count),
                None => "complete".into(),
            };
            report(&a.out, &f, a.no_figures || shard.is_some(), &what)
        }
    }
}

/// A progress bar on standard error when it is a terminal; nothing otherwise.
fn progress_bar(runs: u64, shard: Option<Shard>) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(runs);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{prefix} [{bar:40}] {pos}/{len} runs, {elapsed} elapsed, ~{eta} left",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(shard.map_or("sweep".into(), |s| format!("shard {}/{}", s.index, s.count)));
    bar
}

fn report(dir: &Path, f: &Finished, no_figures: bool, what: &str) -> Result<ExitCode> {
    let mut files = f.files.clone();
    if let (Some(agg), false) = (&f.aggregate, no_figures) {
        files.extend(figures(dir, f, &agg.study)?);
    }
    let mut so = std::io::stdout().lock();
    if let Some(agg) = &f.aggregate {
        so.write_all(agg.markdown().as_bytes())?;
        writeln!(so)?;
    }
    let runs: f64 = f
        .rows
        .iter()
        .filter_map(|r| r.0[f.layout.outcome(at::WALL)].number())
        .sum();
    writeln!(
        so,
        "{what}: {} runs ({} from an earlier attempt) in {:.1} s wall, {:.1} s of runs",
        f.rows.len(),
        f.resumed,
        f.wall_s,
        runs
    )?;
    for p in files {
        writeln!(so, "wrote {}", p.display())?;
    }
    Ok(ExitCode::SUCCESS)
}

/// The finite numbers of column `j`.
fn column(rows: &[Row], j: usize) -> Vec<f64> {
    rows.iter()
        .filter_map(|r| r.0[j].number())
        .filter(|v| v.is_finite())
        .collect()
}

/// `figures/settle-time.png`, `figures/min-clearance.png`, and one scatter of the report's
/// outcome against each numeric parameter.
fn figures(dir: &Path, f: &Finished, study: &str) -> Result<Vec<PathBuf>> {
    register_font();
    let fig = dir.join("figures");
    std::fs::create_dir_all(&fig).with_context(|| format!("cannot create {}", fig.display()))?;
    let l = &f.layout;
    let mut out = Vec::new();
    let settle = fig.join("settle-time.png");
    histogram(
        &settle,
        &format!("{study}: settle time to 1e-2 rad (runs that settled)"),
        "settle time [s]",
        &column(&f.rows, l.outcome(at::SETTLE)),
    )?;
    out.push(settle);
    let mut clear = column(&f.rows, l.outcome(at::MIN_CLEARANCE));
    let obst = column(&f.rows, l.outcome(at::MIN_OBSTACLE));
    let label = if obst.is_empty() {
        "smallest link–link clearance [m]"
    } else {
        // The smaller of the two per run, where both exist.
        clear = f
            .rows
            .iter()
            .filter_map(|r| {
                let a = r.0[l.outcome(at::MIN_CLEARANCE)].number()?;
                Some(
                    r.0[l.outcome(at::MIN_OBSTACLE)]
                        .number()
                        .map_or(a, |b| a.min(b)),
                )
            })
            .filter(|v| v.is_finite())
            .collect();
        "smallest clearance, links and obstacles [m]"
    };
    let mc = fig.join("min-clearance.png");
    histogram(&mc, &format!("{study}: minimum clearance"), label, &clear)?;
    out.push(mc);
    if let Some((name, j)) = report_outcome(f) {
        for k in 0..l.n_params {
            let pj = l.params + k;
            if l.columns[pj].kind != Kind::F64 {
                continue;
            }
            let pname = &l.columns[pj].name;
            let file: String = pname
                .chars()
                .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
                .collect();
            let path = fig.join(format!("{name}-vs-{file}.png"));
            scatter(&path, study, f, pj, j, &name)?;
            out.push(path);
        }
    }
    Ok(out)
}

/// The report's outcome column (the study's `[report] outcome`).
fn report_outcome(f: &Finished) -> Option<(String, usize)> {
    let name = f.aggregate.as_ref()?.report_outcome.clone();
    f.layout.index(&name).map(|j| (name, j))
}

fn err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("{e:?}")
}

fn histogram(path: &Path, title: &str, xlabel: &str, v: &[f64]) -> Result<()> {
    let tmp = temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (1000, 600)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        let (lo, hi) = if v.is_empty() {
            (0.0, 1.0)
        } else if hi - lo < 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        };
        let bins = 30usize;
        let w = (hi - lo) / bins as f64;
        let mut counts = vec![0usize; bins];
        for x in v {
            counts[(((x - lo) / w) as usize).min(bins - 1)] += 1;
        }
        let top = counts.iter().copied().max().unwrap_or(0).max(1) as f64 * 1.08;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 24))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(lo..hi, 0.0..top)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(xlabel)
            .y_desc("runs")
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(err)?;
        chart
            .draw_series(counts.iter().enumerate().map(|(k, c)| {
                let x0 = lo + k as f64 * w;
                Rectangle::new(
                    [(x0, 0.0), (x0 + w, *c as f64)],
                    RGBColor(60, 110, 200).filled(),
                )
            }))
            .map_err(err)?;
        if v.is_empty() {
            root.draw_text(
                "no run has this value",
                &("sans-serif", 22).into_text_style(&root),
                (380, 300),
            )
            .map_err(err)?;
        }
        root.present().map_err(err)?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
}

/// The range of `values` padded by 4 % on each side (a unit range about a single value,
/// `[0, 1]` without any).
fn padded_span(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (a, b) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
        (a.min(x), b.max(x))
    });
    if !a.is_finite() {
        (0.0, 1.0)
    } else if b - a < 1e-12 {
        (a - 0.5, b + 0.5)
    } else {
        let pad = 0.04 * (b - a);
        (a - pad, b + pad)
    }
}

/// `outcome` against parameter column `pj`: blue where the HJI certificate held, red where it
/// did not, grey crosses at the bottom for runs without the outcome (not settled, failed).
fn scatter(path: &Path, study: &str, f: &Finished, pj: usize, oj: usize, name: &str) -> Result<()> {
    let l = &f.layout;
    let pts: Vec<(f64, Option<f64>, bool)> = f
        .rows
        .iter()
        .filter_map(|r| {
            let x = r.0[pj].number()?;
            let y = r.0[oj].number().filter(|y| y.is_finite());
            Some((x, y, r.0[l.outcome(at::HJI)].flag() == Some(true)))
        })
        .collect();
    let (x0, x1) = padded_span(pts.iter().map(|p| p.0));
    let (y0, y1) = padded_span(pts.iter().filter_map(|p| p.1));
    let tmp = temp_path(path);
    {
        let root = BitMapBackend::new(&tmp, (1000, 650)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!("{study}: {name} against {}", l.columns[pj].name),
                ("sans-serif", 24),
            )
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(l.columns[pj].name.as_str())
            .y_desc(name)
            .label_style(("sans-serif", 16))
            .axis_desc_style(("sans-serif", 18))
            .draw()
            .map_err(err)?;
        let held = RGBColor(40, 90, 200);
        let lost = RGBColor(210, 40, 40);
        chart
            .draw_series(pts.iter().filter_map(|(x, y, h)| {
                y.map(|y| Circle::new((*x, y), 3, if *h { held } else { lost }.filled()))
            }))
            .map_err(err)?
            .label("HJI held")
            .legend(move |(x, y)| Circle::new((x, y), 4, held.filled()));
        chart
            .draw_series(std::iter::empty::<Circle<(f64, f64), i32>>())
            .map_err(err)?
            .label("HJI not held")
            .legend(move |(x, y)| Circle::new((x, y), 4, lost.filled()));
        chart
            .draw_series(
                pts.iter()
                    .filter(|p| p.1.is_none())
                    .map(|(x, _, _)| Cross::new((*x, y0), 4, RGBColor(120, 120, 120))),
            )
            .map_err(err)?
            .label("no value (not settled or failed)")
            .legend(|(x, y)| Cross::new((x, y), 4, RGBColor(120, 120, 120)));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 16))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    std::fs::rename(&tmp, path)
        .with_context(|| format!("cannot move {} into place", path.display()))
}
