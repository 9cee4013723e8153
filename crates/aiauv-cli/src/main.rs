//! `aiauv`: run the paper's scenarios and your own from the command line.

mod compare;
mod export;
mod figures;
mod filter_args;
mod import;
mod layout;
mod outdir;
mod output;
mod panels;
mod progress;
mod report;
mod reproduce;
mod run;
mod scenario_file;
mod scene;
mod slurm;
mod sweep;
mod validate;

use clap::{Parser, Subcommand};
use export::ExportKind;
use filter_args::{FilterArgs, avoid_method};
use import::ImportKind;
use scenario_file::{emit, load};
use std::path::PathBuf;
use std::process::ExitCode;

/// Robust, collision-avoiding control of articulated underwater robots (mixed H2/H∞ game).
#[derive(Parser)]
#[command(
    name = "aiauv",
    version,
    about = "Robust, collision-avoiding control of articulated underwater robots (mixed H2/H∞ differential game)"
)]
struct Cli {
    /// No progress on stderr (it is shown only when stderr is a terminal).
    #[arg(long, short, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

// Parsed once from the command line: the size of a variant does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Subcommand)]
enum Command {
    /// List the built-in scenarios.
    List,
    /// Print the complete TOML of a scenario, each field commented with its meaning, unit and
    /// valid values (`run` accepts it back unchanged).
    Show {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Without the comments.
        #[arg(long)]
        plain: bool,
    },
    /// Print the scenario reference (every field, unit, default, valid range) as Markdown.
    Reference,
    /// Check a scenario file: every problem at once, with line and column (nothing is run).
    Validate {
        /// Path of a TOML file (or a built-in name).
        scenario: String,
    },
    /// Run a scenario and write trajectory.csv, summary.json and figures/ into DIR.
    Run {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Output directory (created if missing).
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Skip the figures.
        #[arg(long)]
        no_figures: bool,
        /// Switch every barrier weight off (β^l = β^c = β^o = 0) to see what the barriers prevent.
        #[arg(long)]
        baseline: bool,
        /// Replace DIR whole even when it holds something other than an earlier output of this
        /// scenario.
        #[arg(long)]
        force: bool,
        /// The world: still (the scenario as written), ocean (current, sensors, delay, actuator
        /// lags, obstacles seen through a tracker, 200 Hz; docs/world.md) or ocean-told (the
        /// ocean with the obstacles' truth handed over). The scenario's own sections win.
        #[arg(long, default_value_t = aiauv_sim::WorldPreset::Still)]
        world: aiauv_sim::WorldPreset,
        /// What each sample records: all (every column; each sample evaluates the closed loop
        /// once more) or state (t, q, q̇, ξ and the base pose, read off the integrator at no
        /// evaluation: the fast run; the summary's clearances, inequalities, w energy and
        /// torques are then null, and the figures show the state). Default: the scenario's
        /// `simulation.columns` (all).
        #[arg(long)]
        columns: Option<aiauv_sim::ColumnSet>,
    },
    /// Run the paper's three cases and hold every claim of Sec. IV against the results:
    /// writes DIR/CASE/… for each case, DIR/claims.md and DIR/claims.json.
    Reproduce {
        /// Output directory (created if missing).
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
        /// Replace DIR whole even when it holds something else.
        #[arg(long)]
        force: bool,
    },
    /// Every obstacle-avoidance method on the same random scenes: DIR/table.md, table.json,
    /// runs.csv and clearances.png (optionally one `--shard i/N`), `compare merge DIR`,
    /// `compare slurm --shards N`.
    Compare(compare::CompareArgs),
    /// Print the TOML of random scene K of `aiauv compare` (the method's settings applied), to
    /// run it on its own.
    Scene {
        /// Seed of the scenes.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scene index.
        #[arg(long, default_value_t = 0)]
        index: u64,
        /// The family of the scene (as `compare --family`).
        #[arg(long, default_value_t = aiauv_study::scenes::SceneFamily::Default)]
        family: aiauv_study::scenes::SceneFamily,
        /// The method whose settings the scene gets.
        #[arg(long, default_value = "filter", value_parser = avoid_method())]
        method: aiauv_study::compare::AvoidMethod,
        #[command(flatten)]
        filter: FilterArgs,
    },
    /// Monte Carlo sweeps of a study file: `sweep STUDY --out DIR` (optionally one
    /// `--shard i/N`), `sweep merge DIR`, `sweep slurm STUDY --shards N`.
    Sweep(sweep::SweepArgs),
    /// Export the vehicle of a scenario for other tools.
    Export {
        #[command(subcommand)]
        what: ExportKind,
    },
    /// Make a scenario of a vehicle from another tool.
    Import {
        #[command(subcommand)]
        what: ImportKind,
    },
}

fn broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The exit code of a failure: 2 an invalid scenario or command, 3 a ξ(0) search that found
/// nothing, 4 an input or output error (0 done and 1 a run stopped early are returned directly).
fn exit_code(e: &anyhow::Error) -> u8 {
    for c in e.chain() {
        if let Some(r) = c.downcast_ref::<aiauv_sim::RunError>() {
            return match r {
                aiauv_sim::RunError::Search(_) => 3,
                _ => 2,
            };
        }
        if c.downcast_ref::<aiauv_sim::SearchError>().is_some() {
            return 3;
        }
        if c.downcast_ref::<std::io::Error>().is_some() {
            return 4;
        }
    }
    2
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let _progress = progress::start(cli.quiet);
    let result = match cli.command {
        Command::List => {
            let mut text = String::new();
            for (name, make) in aiauv_sim::BUILTINS {
                text.push_str(&format!("{name:<27} {}\n", make().description));
            }
            emit(&text).map(|()| ExitCode::SUCCESS)
        }
        Command::Show { scenario, plain } => load(&scenario)
            .and_then(|s| {
                let text = s.to_toml();
                emit(&if plain {
                    text
                } else {
                    aiauv_sim::commented(&text)
                })
            })
            .map(|()| ExitCode::SUCCESS),
        Command::Reference => emit(&aiauv_sim::reference_markdown()).map(|()| ExitCode::SUCCESS),
        Command::Run {
            scenario,
            out,
            no_figures,
            baseline,
            force,
            world,
            columns,
        } => run::run(
            &scenario,
            &out,
            no_figures,
            baseline,
            force,
            (world, columns),
        ),
        Command::Export { what } => export::command(what),
        Command::Import {
            what:
                ImportKind::Urdf {
                    file,
                    like,
                    max_thrust,
                    out,
                },
        } => import::urdf_command(&file, &like, max_thrust, out.as_deref()),
        Command::Validate { scenario } => validate::validate(&scenario),
        Command::Sweep(args) => sweep::run(args),
        Command::Scene {
            seed,
            index,
            family,
            method,
            filter,
        } => scene::scene(seed, index, family, method, &filter),
        Command::Reproduce { out, force } => reproduce::reproduce(&out, force),
        Command::Compare(args) => compare::command(args),
    };
    match result {
        Ok(code) => code,
        // A reader that closed the pipe early (`aiauv show … | head`) is not an error.
        Err(e) if broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code(&e))
        }
    }
}
