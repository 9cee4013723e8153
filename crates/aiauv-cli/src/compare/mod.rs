//! `aiauv compare`: every avoidance method on the same random scenes — table and figure.
//!
//! The size is estimated and bounded before anything runs; every finished run goes to a journal
//! in the output directory, so that Ctrl-C leaves the runs done (exit 130, no table) and
//! `--resume` continues to the result an uninterrupted comparison gives.

mod figure;
mod page;
mod table;

use crate::filter_args::{FilterArgs, flag_words};
use crate::outdir::{Origin, OutputDir};
use crate::output::write_atomic;
use crate::slurm::SlurmArgs;
use aiauv_study::compare::{
    AvoidMethod, CompareBatch, CompareError, CompareRun, CompareSpec, Journal, MARGIN_TOLERANCE,
    aggregate, compare_runs, compare_template, merge_shards, read_journal, read_named, runs_csv,
    shard_file,
};
use aiauv_study::scenes::SceneFamily;
use aiauv_study::sweep::{Shard, SlurmWork};
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use figure::figure;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// The journal of a comparison in its output directory.
pub const JOURNAL: &str = ".compare-journal.csv";

/// `aiauv compare [OPTIONS]`, one shard of it, or one of its subcommands.
#[derive(Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct CompareArgs {
    #[command(subcommand)]
    action: Option<CompareAction>,
    #[command(flatten)]
    options: ComparisonOptions,
    /// Output directory (created if missing).
    #[arg(long, default_value = "out/compare")]
    out: PathBuf,
    /// Replace DIR whole even when it holds something else (or an interrupted comparison);
    /// with --shard, run the shard again.
    #[arg(long)]
    force: bool,
    /// Continue the comparison interrupted in DIR (the same options) to the result an
    /// uninterrupted one gives; with --shard, continue the shard (or start it if nothing of it
    /// is there, as a job array's first attempt does).
    #[arg(long, conflicts_with = "force")]
    resume: bool,
    /// Run only shard i of N: the scenes k with k mod N = i (0 ≤ i < N). Writes
    /// DIR/shard-i-of-N.csv; `compare merge DIR` makes the table of all N.
    #[arg(long)]
    shard: Option<String>,
}

// Parsed once from the command line: the size of a variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum CompareAction {
    /// Merge DIR/shard-i-of-N.csv into the table, figure and runs of the unsharded comparison.
    Merge {
        /// The directory of the shards.
        dir: PathBuf,
    },
    /// Write a Slurm job-array batch script: one shard of the comparison per array task, the
    /// merge after them.
    Slurm {
        #[command(flatten)]
        options: ComparisonOptions,
        /// Output directory of the comparison (shared by the nodes).
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
        #[command(flatten)]
        slurm: SlurmArgs,
    },
}

/// What is compared: the scenes, the methods and their settings, and the bounds.
#[derive(Args, Clone)]
pub struct ComparisonOptions {
    /// Number of random scenes.
    #[arg(long, default_value_t = 20)]
    scenes: u64,
    /// Seed of the scenes.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The family the scenes are drawn from: default, fast, close, squeeze, seabed,
    /// accelerating or clutter (see docs/SCENES.md).
    #[arg(long, default_value_t = SceneFamily::Default)]
    family: SceneFamily,
    /// Run the (slow) predicted-run search on the first K scenes only.
    #[arg(long, default_value_t = 0)]
    predicted: u64,
    #[command(flatten)]
    filter: FilterArgs,
    /// The most scenes to run (a bound against typing one zero too many).
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_MAX_SCENES)]
    max_scenes: u64,
    /// The most memory (MB) the comparison may take, estimated before it starts.
    #[arg(long, default_value_t = aiauv_study::compare::DEFAULT_MAX_MEMORY_MB)]
    max_memory_mb: f64,
    /// Run only these methods (comma-separated names; default: every one).
    #[arg(long, value_delimiter = ',', value_parser = crate::filter_args::avoid_method())]
    methods: Vec<AvoidMethod>,
    /// The world the scenes run in (as `run --world`), its seeds drawn per scene.
    #[arg(long, default_value_t = aiauv_sim::WorldPreset::Still)]
    world: aiauv_sim::WorldPreset,
}

impl ComparisonOptions {
    /// The comparison these options describe (of `shard` only, when given).
    ///
    /// # Errors
    /// A range that is not two numbers (naming the flag).
    fn spec(&self, shard: Option<Shard>) -> Result<CompareSpec> {
        Ok(CompareSpec {
            template: compare_template(),
            filter: self.filter.spec()?,
            scenes: self.scenes,
            seed: self.seed,
            predicted: self.predicted.min(self.scenes),
            family: self.family,
            potential: self.filter.potential(),
            mpc: self.filter.mpc(),
            only: self.methods.clone(),
            world: self.world,
            shard,
        })
    }

    /// These options as command-line words that parse back to the same comparison (for the
    /// array tasks of `compare slurm`).
    fn words(&self) -> Vec<String> {
        let mut w = flag_words([
            ("--scenes", self.scenes.to_string()),
            ("--seed", self.seed.to_string()),
            ("--family", self.family.to_string()),
            ("--predicted", self.predicted.to_string()),
        ]);
        w.extend(self.filter.words());
        w.extend(flag_words([
            ("--max-scenes", self.max_scenes.to_string()),
            ("--max-memory-mb", self.max_memory_mb.to_string()),
            ("--world", self.world.to_string()),
        ]));
        if !self.methods.is_empty() {
            let names: Vec<_> = self.methods.iter().map(|m| m.name()).collect();
            w.extend(["--methods".to_string(), names.join(",")]);
        }
        w
    }
}

/// Runs `aiauv compare …`.
pub fn command(a: CompareArgs) -> Result<ExitCode> {
    match a.action {
        Some(CompareAction::Merge { dir }) => merge(&dir),
        Some(CompareAction::Slurm {
            options,
            out,
            slurm,
        }) => {
            // The comparison is checked here, so that the cluster never queues an invalid one.
            let spec = options.spec(None)?;
            spec.check_size(
                slurm.cpus_per_task as usize,
                options.max_scenes,
                options.max_memory_mb,
            )?;
            let name = format!("compare-{}-seed-{}", spec.family, spec.seed);
            let work = SlurmWork::Compare {
                options: options.words(),
            };
            slurm.write(work, &out, &name, spec.runs())?;
            Ok(ExitCode::SUCCESS)
        }
        None => {
            let shard: Option<Shard> = a.shard.as_deref().map(str::parse).transpose()?;
            let spec = a.options.spec(shard)?;
            let bounds = (a.options.max_scenes, a.options.max_memory_mb);
            match shard {
                Some(s) => run_shard(&spec, s, &a.out, a.force, a.resume, bounds),
                None => run(&spec, &a.out, a.force, a.resume, bounds),
            }
        }
    }
}

/// Checks the size of `spec` against `(max_scenes, max_memory_mb)` and says what it will take.
fn announce(spec: &CompareSpec, (max_scenes, max_memory_mb): (u64, f64)) -> Result<()> {
    let threads = rayon::current_num_threads();
    let e = spec.check_size(threads, max_scenes, max_memory_mb)?;
    let of = spec.shard.map_or(String::new(), |s| {
        format!(" (shard {}/{})", s.index, s.count)
    });
    eprintln!(
        "compare: {} runs on {} scenes{of}, about {:.0} MB in memory and {:.1} MB of outputs",
        e.runs, spec.scenes, e.memory_mb, e.output_mb
    );
    Ok(())
}

/// Runs the comparison and writes `DIR/table.md`, `table.json`, `runs.csv`, `clearances.png`.
fn run(
    spec: &CompareSpec,
    target: &Path,
    force: bool,
    resume: bool,
    bounds: (u64, f64),
) -> Result<ExitCode> {
    announce(spec, bounds)?;
    let name = spec.identity();
    let resume = Resume {
        resume,
        force,
        what: "an interrupted comparison",
        shown: target,
        missing: Some(format!(
            "--resume: {} holds no interrupted comparison (no {JOURNAL})",
            target.display()
        )),
    };
    let done = resume.earlier_runs(&target.join(JOURNAL), &name)?;
    let subject = format!("seed {}, family {}", spec.seed, spec.family);
    let dir = OutputDir::prepare(target, Origin::new("compare", &subject), force)?;
    let out = dir.path();
    let journal = Journal::create(&out.join(JOURNAL), &name, &done)?;
    let batch = compare_runs(spec, &done, &|r| journal.append(r))?;
    if !batch.complete() {
        // Nothing is reported as a result: the finished runs wait in the journal.
        drop(journal);
        dir.commit()?;
        return Ok(interrupted(&batch, &target.join(JOURNAL)));
    }
    let md = write_outputs(spec, &batch.runs, out)?;
    drop(journal);
    std::fs::remove_file(out.join(JOURNAL)).context("cannot remove the journal")?;
    dir.commit()?;
    crate::scenario_file::emit(&md)?;
    Ok(ExitCode::SUCCESS)
}

/// How a comparison (or a shard) treats the journal an earlier attempt left.
struct Resume<'a> {
    /// `--resume`: continue from it.
    resume: bool,
    /// `--force`: start over.
    force: bool,
    /// What the journal holds, in words (`an interrupted comparison`).
    what: &'a str,
    /// What the refusal names (the directory, or the journal).
    shown: &'a Path,
    /// The refusal of `--resume` without a journal (`None`: it starts afresh).
    missing: Option<String>,
}

impl Resume<'_> {
    /// The runs of the journal at `path` (of the comparison `name`) to continue from: its runs
    /// with `--resume`, none with `--force` or without a journal; a journal is refused
    /// otherwise, naming both ways on.
    fn earlier_runs(self, path: &Path, name: &str) -> Result<Vec<CompareRun>> {
        if !path.is_file() {
            return match (self.resume, self.missing) {
                (true, Some(refusal)) => Err(anyhow::anyhow!(refusal)),
                _ => Ok(Vec::new()),
            };
        }
        if self.resume {
            return Ok(read_journal(path, name)?);
        }
        if self.force {
            return Ok(Vec::new());
        }
        let n = read_journal(path, name).map_or(0, |r| r.len());
        anyhow::bail!(
            "{} holds {} ({n} runs done); continue it with --resume, or start over with --force",
            self.shown.display(),
            self.what
        )
    }
}

/// An interrupted batch: says where its runs are kept; exit 130.
fn interrupted(batch: &CompareBatch, journal: &Path) -> ExitCode {
    let e = CompareError::Interrupted {
        done: batch.runs.len(),
        total: batch.total,
    };
    eprintln!("error: {e}");
    eprintln!(
        "       the finished runs are kept in {}; no table was written",
        journal.display()
    );
    ExitCode::from(crate::progress::INTERRUPTED)
}

/// Runs shard `shard` of the comparison into `DIR/shard-i-of-N.csv` (its journal while it
/// runs, `DIR/.shard-i-of-N.journal.csv`). The shards of one comparison share `DIR`.
fn run_shard(
    spec: &CompareSpec,
    shard: Shard,
    target: &Path,
    force: bool,
    resume: bool,
    bounds: (u64, f64),
) -> Result<ExitCode> {
    announce(spec, bounds)?;
    std::fs::create_dir_all(target)
        .with_context(|| format!("cannot create {}", target.display()))?;
    let name = spec.identity();
    let file = shard_file(target, shard);
    let what = format!("shard {}/{}", shard.index, shard.count);
    if file.is_file() && !force {
        if !resume {
            let n = read_named(&file).map_or(0, |(_, r)| r.len());
            anyhow::bail!(
                "{} holds {what} already ({n} runs); --resume leaves it as it is, --force runs it again",
                file.display(),
            );
        }
        let runs = read_journal(&file, &name)?;
        crate::scenario_file::emit(&format!(
            "{what}: done already ({} runs in {})\n",
            runs.len(),
            file.display()
        ))?;
        return Ok(ExitCode::SUCCESS);
    }
    let journal_path = target.join(format!(".{}.journal.csv", shard.stem()));
    // A job array's first attempt resumes too: with nothing there, the shard starts.
    let done = Resume {
        resume,
        force,
        what: &format!("an interrupted {what}"),
        shown: &journal_path,
        missing: None,
    }
    .earlier_runs(&journal_path, &name)?;
    let journal = Journal::create(&journal_path, &name, &done)?;
    let batch = compare_runs(spec, &done, &|r| journal.append(r))?;
    drop(journal);
    if !batch.complete() {
        return Ok(interrupted(&batch, &journal_path));
    }
    // The shard's file: its journal's form, the runs in (scene, method) order.
    let text = format!("# {name}\n{}", runs_csv(&batch.runs));
    write_atomic(&file, text.as_bytes())?;
    std::fs::remove_file(&journal_path).context("cannot remove the shard's journal")?;
    crate::scenario_file::emit(&format!(
        "{what}: {} runs ({} from an earlier attempt) in {}\n",
        batch.runs.len(),
        done.len(),
        file.display()
    ))?;
    Ok(ExitCode::SUCCESS)
}

/// `compare merge DIR`: the shards' runs into the outputs of the unsharded comparison.
fn merge(dir: &Path) -> Result<ExitCode> {
    let (spec, runs) = merge_shards(dir)?;
    let md = write_outputs(&spec, &runs, dir)?;
    crate::scenario_file::emit(&md)?;
    Ok(ExitCode::SUCCESS)
}

/// `table.md`, `table.json`, `runs.csv`, `clearances.png` and `benchmark.html` (with the
/// reports of the worst runs in `worst/`) of the finished comparison into `out`; the Markdown
/// table is returned.
fn write_outputs(spec: &CompareSpec, runs: &[CompareRun], out: &Path) -> Result<String> {
    let rows = aggregate(runs);
    let md = table::markdown(spec, &rows, runs);
    write_atomic(&out.join("table.md"), md.as_bytes())?;
    let json = serde_json::to_string_pretty(&serde_json::json!({
        "scenes": spec.scenes, "seed": spec.seed, "family": spec.family, "world": spec.world,
        "predicted_scenes": spec.predicted, "filter": spec.filter, "d_safe": spec.filter.clearance,
        "margin_tolerance": MARGIN_TOLERANCE, "interval": "Wilson score, 95 %",
        "methods": rows,
        "paired": aiauv_study::compare::PAIRS.map(|(a, b)| aiauv_study::compare::paired(runs, a, b)),
        "runs": runs,
    }))?;
    write_atomic(&out.join("table.json"), json.as_bytes())?;
    write_atomic(&out.join("runs.csv"), runs_csv(runs).as_bytes())?;
    figure(
        runs,
        spec.filter.clearance,
        &format!("{} scenes, seed {}", spec.family, spec.seed),
        &out.join("clearances.png"),
    )?;
    page::write(spec, runs, &md, out)?;
    Ok(md)
}
