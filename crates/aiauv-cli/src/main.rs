//! `aiauv`: run the paper's scenarios and your own from the command line.

mod compare;
mod export;
mod figures;
mod output;
mod sweep;

use aiauv_sim::{BUILTIN, Scenario, ScenarioError};
use anyhow::{Context, Result};
use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Robust, collision-avoiding control of articulated underwater robots (mixed H2/H∞ game).
#[derive(Parser)]
#[command(
    name = "aiauv",
    version,
    about = "Robust, collision-avoiding control of articulated underwater robots (mixed H2/H∞ differential game)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in scenarios.
    List,
    /// Print the complete TOML of a scenario (which `run` accepts back unchanged).
    Show {
        /// Built-in name or path of a TOML file.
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
    },
    /// Run the paper's three cases and hold every claim of Sec. IV against the results:
    /// writes DIR/CASE/… for each case, DIR/claims.md and DIR/claims.json.
    Reproduce {
        /// Output directory (created if missing).
        #[arg(long, default_value = "out/reproduce")]
        out: PathBuf,
    },
    /// Every obstacle-avoidance method on the same random scenes: DIR/table.md, table.json,
    /// runs.csv and clearances.png.
    Compare {
        /// Number of random scenes.
        #[arg(long, default_value_t = 20)]
        scenes: u64,
        /// Seed of the scenes.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Run the (slow) predicted-run search on the first K scenes only.
        #[arg(long, default_value_t = 0)]
        predicted: u64,
        /// The filter's α₁ = α₂ (1/s).
        #[arg(long, default_value_t = 5.0)]
        alpha: f64,
        /// The clearance (m) the filter keeps.
        #[arg(long, default_value_t = 0.02)]
        clearance: f64,
        /// The filter's bound w̄ on the model mismatch (rad/s², every joint).
        #[arg(long, default_value_t = 0.0)]
        w_bar: f64,
        /// Output directory (created if missing).
        #[arg(long, default_value = "out/compare")]
        out: PathBuf,
    },
    /// Print the TOML of random scene K of `aiauv compare` (the method's settings applied), to
    /// run it on its own.
    Scene {
        /// Seed of the scenes.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Scene index.
        #[arg(long, default_value_t = 0)]
        index: u64,
        /// Method: baseline, paper, predicted, filter or filter-baseline.
        #[arg(long, default_value = "filter")]
        method: String,
    },
    /// Monte Carlo sweeps of a study file: `sweep STUDY --out DIR` (optionally one
    /// `--shard i/N`), `sweep merge DIR`, `sweep slurm STUDY --shards N`.
    Sweep(sweep::SweepArgs),
    /// Export the vehicle of a scenario for other tools.
    Export {
        #[command(subcommand)]
        what: ExportKind,
    },
}

#[derive(Subcommand)]
enum ExportKind {
    /// The rigid part of the vehicle as URDF (load it with a free-flyer root joint).
    Urdf {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Our mass matrix and forward dynamics at random states, as JSON (for cross-checks).
    DynamicsSamples {
        /// Built-in name or path of a TOML file.
        scenario: String,
        /// Number of states.
        #[arg(long, default_value_t = 50)]
        count: usize,
        /// Seed of the states.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Rigid limit: no added mass, drag or restoring forces.
        #[arg(long)]
        rigid: bool,
    },
}

fn export(what: ExportKind) -> Result<ExitCode> {
    match what {
        ExportKind::Urdf { scenario, out } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let text = aiauv_model::urdf::to_urdf(&p.vehicle, &s.name);
            match out {
                Some(path) => output::write_atomic(&path, text.as_bytes())?,
                None => emit(&text)?,
            }
        }
        ExportKind::DynamicsSamples {
            scenario,
            count,
            seed,
            rigid,
        } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let samples = export::dynamics_samples(p.vehicle, count, seed, rigid)?;
            emit(&format!("{}\n", serde_json::to_string(&samples)?))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn scene(seed: u64, index: u64, method: &str) -> Result<ExitCode> {
    use aiauv_sim::compare::{AvoidMethod, compare_template};
    let m = AvoidMethod::ALL
        .into_iter()
        .find(|m| m.name() == method)
        .with_context(|| {
            format!(
                "no method {method:?}; methods: baseline, paper, predicted, filter, filter-baseline"
            )
        })?;
    let s = aiauv_sim::scenes::random_scene(&compare_template(), seed, index)?;
    emit(&m.apply(&s, &aiauv_sim::FilterSpec::default()).to_toml())?;
    Ok(ExitCode::SUCCESS)
}

/// Writes `text` to standard output (a closed pipe is reported as an I/O error, which `main`
/// ends quietly).
fn emit(text: &str) -> Result<()> {
    let mut so = std::io::stdout().lock();
    so.write_all(text.as_bytes())?;
    so.flush()?;
    Ok(())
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

/// Loads a built-in scenario or a TOML file.
fn load(name: &str) -> Result<Scenario, ScenarioError> {
    if let Some(s) = Scenario::builtin(name) {
        return Ok(s);
    }
    let path = Path::new(name);
    if path.is_file() {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ScenarioError::Parse(format!("cannot read {}: {e}", path.display())))?;
        return Scenario::from_toml(&text).map_err(|e| match e {
            ScenarioError::Parse(m) => ScenarioError::Parse(format!("{}: {m}", path.display())),
            other => other,
        });
    }
    Err(ScenarioError::Unknown {
        name: name.into(),
        builtins: BUILTIN.join(", "),
    })
}

/// Writes the outputs of one run into `out`.
fn write_outputs(
    s: &Scenario,
    result: &aiauv_sim::RunOutput,
    out: &Path,
    no_figures: bool,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    output::write_atomic(
        &out.join("trajectory.csv"),
        output::trajectory_csv(&result.trajectory).as_bytes(),
    )?;
    let json = serde_json::to_string_pretty(&result.summary)?;
    output::write_atomic(&out.join("summary.json"), json.as_bytes())?;
    if !no_figures && result.trajectory.len() > 1 {
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir)?;
        figures::case_figure(
            &dir,
            &format!("{} — {}", s.name, s.description),
            &result.trajectory,
            &s.goal.q_desired,
        )?;
    }
    Ok(())
}

fn reproduce(out: &Path) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let r = aiauv_sim::reproduce()?;
    for (s, res) in [
        (Scenario::paper_case1(), &r.case1),
        (Scenario::paper_case1_plant(), &r.case1_plant),
        (Scenario::paper_case2(), &r.case2),
        (Scenario::paper_case3(), &r.case3),
    ] {
        write_outputs(&s, res, &out.join(&s.name), false)?;
    }
    let md = aiauv_sim::claims_markdown(&r.claims);
    output::write_atomic(&out.join("claims.md"), md.as_bytes())?;
    output::write_atomic(
        &out.join("claims.json"),
        serde_json::to_string_pretty(&r.claims)?.as_bytes(),
    )?;
    for c in &r.claims {
        writeln!(
            so,
            "{:<28} {:<4} {}",
            c.id,
            if c.holds { "yes" } else { "NO" },
            c.measured
        )?;
    }
    let held = r.claims.iter().filter(|c| c.holds).count();
    writeln!(
        so,
        "{held} of {} claims hold; details in {}",
        r.claims.len(),
        out.join("claims.md").display()
    )?;
    Ok(ExitCode::SUCCESS)
}

fn run(scenario: &str, out: &Path, no_figures: bool, baseline: bool) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let s = load(scenario)?;
    let s = if baseline { s.baseline() } else { s };
    let result = aiauv_sim::run(&s)?;
    write_outputs(&s, &result, out, no_figures)?;
    let sm = &result.summary;
    writeln!(so, "scenario        {}", sm.scenario)?;
    writeln!(so, "status          {}", sm.status)?;
    writeln!(
        so,
        "final |q~|      {:.3e} rad at t = {} s",
        sm.final_error_norm, sm.t_final
    )?;
    writeln!(
        so,
        "settle 1e-2     {}",
        sm.settle_time_1e_2
            .map_or("never".into(), |t| format!("{t:.2} s"))
    )?;
    writeln!(
        so,
        "min clearance   {:.4} m (links {}, t = {:.2} s)",
        sm.min_clearance, sm.min_clearance_pair, sm.min_clearance_time
    )?;
    writeln!(
        so,
        "HJI held        derived: {}, printed: {}",
        sm.hji_held, sm.hji_printed_held
    )?;
    for (name, o) in &sm.obstacles {
        writeln!(
            so,
            "obstacle {name:<7}min clearance {:.4} m (link {}, t = {:.2} s)",
            o.min_clearance, o.link, o.time
        )?;
    }
    writeln!(so, "xi(0) distance  {:.4}", sm.xi_search_distance)?;
    if let Some(se) = sm.xi_search.as_ref().filter(|se| !se.predicted.is_empty()) {
        let tightest = se
            .predicted
            .iter()
            .min_by(|a, b| (a.margin - a.required).total_cmp(&(b.margin - b.required)))
            .expect("not empty");
        writeln!(
            so,
            "xi(0) search    {} predicted runs; tightest: {} = {:.4} (required {})",
            se.predictions, tightest.name, tightest.margin, tightest.required
        )?;
    }
    writeln!(
        so,
        "steps           {} accepted, {} rejected",
        sm.solver.stats.accepted, sm.solver.stats.rejected
    )?;
    writeln!(so, "wall time       {:.1} ms", 1e3 * sm.wall_time_s)?;
    writeln!(so, "outputs         {}", out.display())?;
    if let Some(f) = &result.failure {
        eprintln!("error: the run stopped early: {f}");
        eprintln!(
            "       the samples up to that moment are in {}",
            out.join("trajectory.csv").display()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::List => {
            let mut text = String::new();
            for (name, make) in aiauv_sim::BUILTINS {
                text.push_str(&format!("{name:<27} {}\n", make().description));
            }
            emit(&text).map(|()| ExitCode::SUCCESS)
        }
        Command::Show { scenario } => load(&scenario)
            .map_err(anyhow::Error::from)
            .and_then(|s| emit(&s.to_toml()))
            .map(|()| ExitCode::SUCCESS),
        Command::Run {
            scenario,
            out,
            no_figures,
            baseline,
        } => run(&scenario, &out, no_figures, baseline),
        Command::Export { what } => export(what),
        Command::Sweep(args) => sweep::run(args),
        Command::Scene {
            seed,
            index,
            method,
        } => scene(seed, index, &method),
        Command::Reproduce { out } => reproduce(&out),
        Command::Compare {
            scenes,
            seed,
            predicted,
            alpha,
            clearance,
            w_bar,
            out,
        } => {
            let filter = aiauv_sim::FilterSpec {
                alpha: [alpha, alpha],
                clearance,
                w_bar: aiauv_sim::PerJoint::Scalar(w_bar),
                ..aiauv_sim::FilterSpec::default()
            };
            compare::run(&filter, scenes, seed, predicted, &out).map(|()| ExitCode::SUCCESS)
        }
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
