//! `aiauv`: run the paper's scenarios and your own from the command line.

mod compare;
mod export;
mod figures;
mod import;
mod layout;
mod outdir;
mod output;
mod panels;
mod progress;
mod report;
mod slurm;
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
        #[arg(long, default_value_t = aiauv_sim::scenes::SceneFamily::Default)]
        family: aiauv_sim::scenes::SceneFamily,
        /// The method whose settings the scene gets.
        #[arg(long, default_value = "filter", value_parser = avoid_method())]
        method: aiauv_sim::compare::AvoidMethod,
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

#[derive(Subcommand)]
enum ImportKind {
    /// A scenario whose vehicle is read from a URDF (a chain of cylinders along x, revolute
    /// joints about y or z, thruster frames), the rest from a template scenario; prints its TOML.
    Urdf {
        /// The URDF file.
        file: PathBuf,
        /// The template for every section but the vehicle (built-in name or TOML file).
        #[arg(long, default_value = "paper-case2")]
        like: String,
        /// The thrust limit (N) of thruster frames that carry none.
        #[arg(long)]
        max_thrust: Option<f64>,
        /// Write to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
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
    /// The rigid part of the vehicle as MJCF for MuJoCo (free joint at the base, joint limits,
    /// barrier shapes as geoms, torque and thrust motors).
    Mjcf {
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
        /// One given state instead, as JSON: `{"quat": [w, x, y, z], "q": [...], "zeta": [...],
        /// "tau": [...]}` (each optional: upright, joints at zero, at rest, no force).
        #[arg(long)]
        at: Option<String>,
    },
}

fn export(what: ExportKind) -> Result<ExitCode> {
    match what {
        ExportKind::Urdf { scenario, out } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let text = aiauv_model::urdf::to_urdf_with(&p.vehicle, &s.name, &export::options(&p));
            match out {
                Some(path) => output::write_atomic(&path, text.as_bytes())?,
                None => emit(&text)?,
            }
        }
        ExportKind::Mjcf { scenario, out } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let text = aiauv_model::mjcf::to_mjcf(&p.vehicle, &s.name, &export::options(&p));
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
            at,
        } => {
            let s = load(&scenario)?;
            let p = aiauv_sim::prepare(&s)?;
            let samples = match at {
                Some(state) => vec![export::dynamics_at(p.vehicle, &state, rigid)?],
                None => export::dynamics_samples(p.vehicle, count, seed, rigid)?,
            };
            emit(&format!("{}\n", serde_json::to_string(&samples)?))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// `(flag, value)` pairs as command-line words: `--flag value …`.
pub(crate) fn flag_words<'a>(pairs: impl IntoIterator<Item = (&'a str, String)>) -> Vec<String> {
    pairs
        .into_iter()
        .flat_map(|(flag, v)| [flag.to_string(), v])
        .collect()
}

/// The safety filter of `compare`'s filtered methods (and of the scene `aiauv scene` prints).
#[derive(clap::Args, Debug, Clone)]
pub(crate) struct FilterArgs {
    /// The filter's α₁ = α₂ (1/s).
    #[arg(long, default_value_t = aiauv_control::FilterConfig::DEFAULT_ALPHA[0])]
    pub alpha: f64,
    /// The clearance (m) the filter keeps.
    #[arg(long, default_value_t = aiauv_control::FilterConfig::DEFAULT_CLEARANCE)]
    pub clearance: f64,
    /// The filter's bound w̄ on the model mismatch (rad/s², every joint).
    #[arg(long, default_value_t = 0.0)]
    pub w_bar: f64,
    /// The robust methods' range μ₋,μ₊ of the true inertia over the controller's estimate
    /// (the scenes' estimate M̂ = 0.5 M is μ = 2).
    #[arg(long, value_delimiter = ',', default_values_t = [1.5, 2.5])]
    pub inertia_range: Vec<f64>,
    /// The robust methods' range δ₋,δ₊ of the true drag over the estimate (D̂ = 0.5 D: δ = 2).
    #[arg(long, value_delimiter = ',', default_values_t = [1.5, 2.5])]
    pub drag_range: Vec<f64>,
    /// The robust methods' braking rows: the fraction of each row's braking capacity whose
    /// braking distance it keeps (0: none).
    #[arg(long, default_value_t = 0.5)]
    pub braking: f64,
    /// The observer method's gain K (1/s) of its disturbance observer (robust-observer-thrusters).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_OBSERVER_GAIN)]
    pub observer_gain: f64,
    /// The observer method's bound ρ on the rate of change of the acceleration error
    /// ((m/s², rad/s²) per s).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_OBSERVER_RATE)]
    pub observer_rate: f64,
    /// The potential-field method's gain η (rad/s² · m³).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_APF_GAIN)]
    pub apf_gain: f64,
    /// The potential-field method's influence distance ρ₀ (m, from the clearance kept).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_APF_RANGE)]
    pub apf_range: f64,
    /// The MPC method's horizon N (steps).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_MPC_HORIZON)]
    pub mpc_horizon: usize,
    /// The MPC method's step Δt (s).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_MPC_DT)]
    pub mpc_dt: f64,
    /// The MPC method's discount γ of later input changes (in (0, 1]).
    #[arg(long, default_value_t = aiauv_sim::compare::DEFAULT_MPC_DISCOUNT)]
    pub mpc_discount: f64,
    /// The MPC method's screening distance (m): obstacle rows below this nominal margin.
    #[arg(long, default_value_t = 0.2)]
    pub mpc_range: f64,
}

impl FilterArgs {
    /// The potential field these flags describe (checked when the scenes are prepared).
    pub(crate) fn potential(&self) -> aiauv_sim::PotentialSpec {
        aiauv_sim::PotentialSpec {
            gain: self.apf_gain,
            range: self.apf_range,
            clearance: 0.0,
        }
    }

    /// The MPC these flags describe (checked when the scenes are prepared).
    pub(crate) fn mpc(&self) -> aiauv_sim::MpcSpec {
        aiauv_sim::MpcSpec {
            discount: self.mpc_discount,
            range: self.mpc_range,
            ..aiauv_sim::MpcSpec::new(self.mpc_horizon, self.mpc_dt)
        }
    }

    /// These flags as command-line words that parse back to the same values (every flag given:
    /// the numbers in their shortest form that reads back to the same `f64`).
    pub(crate) fn words(&self) -> Vec<String> {
        let pair = |v: &[f64]| v.iter().map(f64::to_string).collect::<Vec<_>>().join(",");
        flag_words([
            ("--alpha", self.alpha.to_string()),
            ("--clearance", self.clearance.to_string()),
            ("--w-bar", self.w_bar.to_string()),
            ("--inertia-range", pair(&self.inertia_range)),
            ("--drag-range", pair(&self.drag_range)),
            ("--braking", self.braking.to_string()),
            ("--observer-gain", self.observer_gain.to_string()),
            ("--observer-rate", self.observer_rate.to_string()),
            ("--apf-gain", self.apf_gain.to_string()),
            ("--apf-range", self.apf_range.to_string()),
            ("--mpc-horizon", self.mpc_horizon.to_string()),
            ("--mpc-dt", self.mpc_dt.to_string()),
            ("--mpc-discount", self.mpc_discount.to_string()),
            ("--mpc-range", self.mpc_range.to_string()),
        ])
    }

    /// The filter these flags describe.
    ///
    /// # Errors
    /// A range that is not two numbers, naming the flag.
    pub(crate) fn spec(&self) -> Result<aiauv_sim::FilterSpec> {
        for (flag, v) in [
            ("--inertia-range", &self.inertia_range),
            ("--drag-range", &self.drag_range),
        ] {
            anyhow::ensure!(
                v.len() == 2,
                "{flag} takes two numbers, low and high, as in {flag} 1.5,2.5 (got {})",
                v.len()
            );
        }
        Ok(aiauv_sim::FilterSpec {
            alpha: [self.alpha, self.alpha],
            clearance: self.clearance,
            w_bar: aiauv_sim::PerJoint::Scalar(self.w_bar),
            uncertainty: aiauv_sim::UncertaintySpec {
                inertia: [self.inertia_range[0], self.inertia_range[1]],
                drag: [self.drag_range[0], self.drag_range[1]],
                thrust: 0.0,
            },
            braking: (self.braking > 0.0).then_some(self.braking),
            observer: Some(aiauv_sim::ObserverSpec {
                gain: self.observer_gain,
                rate_bound: self.observer_rate,
            }),
            ..aiauv_sim::FilterSpec::default()
        })
    }
}

/// A method of `compare` by its table name (`--method`, `--methods`): clap lists
/// [`AvoidMethod::ALL`](aiauv_sim::compare::AvoidMethod::ALL) in the help and in the error of a
/// name that is none of them.
pub(crate) fn avoid_method()
-> impl clap::builder::TypedValueParser<Value = aiauv_sim::compare::AvoidMethod> {
    use aiauv_sim::compare::AvoidMethod;
    use clap::builder::TypedValueParser as _;
    clap::builder::PossibleValuesParser::new(AvoidMethod::ALL.map(AvoidMethod::name))
        .try_map(|name| AvoidMethod::from_name(&name).ok_or(format!("no method {name:?}")))
}

fn scene(
    seed: u64,
    index: u64,
    family: aiauv_sim::scenes::SceneFamily,
    m: aiauv_sim::compare::AvoidMethod,
    filter: &FilterArgs,
) -> Result<ExitCode> {
    use aiauv_sim::compare::compare_template;
    let s = aiauv_sim::scenes::family_scene(&compare_template(), family, seed, index)?;
    emit(
        &m.apply_with(&s, &filter.spec()?, &filter.potential(), &filter.mpc())
            .to_toml(),
    )?;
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

/// `aiauv validate`: every problem of a scenario file, with line and column; exit 2 if any.
fn validate(name: &str) -> Result<ExitCode> {
    let (text, shown) = match Scenario::builtin(name) {
        Some(s) => (s.to_toml(), name.to_string()),
        None => {
            let path = Path::new(name);
            if !path.exists() {
                return Err(load(name).map(|_| ()).unwrap_err());
            }
            (read_scenario_file(path)?, path.display().to_string())
        }
    };
    match aiauv_sim::diagnose(&text) {
        Ok(s) => {
            emit(&format!("{shown}: valid ({})\n", s.name))?;
            Ok(ExitCode::SUCCESS)
        }
        Err(problems) => {
            for p in &problems {
                eprintln!("{shown}:{p}");
            }
            eprintln!("{shown}: {} problem(s); nothing was run", problems.len());
            Ok(ExitCode::from(2))
        }
    }
}

/// `aiauv import urdf`: the scenario's TOML on standard output or in `out`, the notes on stderr.
fn import_urdf(
    file: &Path,
    like: &str,
    max_thrust: Option<f64>,
    out: Option<&Path>,
) -> Result<ExitCode> {
    let text = read_scenario_file(file)?;
    let template = load(like)?;
    let shown = file.display().to_string();
    let (s, notes) = import::scenario_from_urdf(&text, &shown, &template, max_thrust)?;
    for n in &notes {
        eprintln!("{shown}: note: {n}");
    }
    let toml = aiauv_sim::commented(&s.to_toml());
    match out {
        Some(path) => output::write_atomic(path, toml.as_bytes())?,
        None => emit(&toml)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// Loads a built-in scenario or a TOML file.
fn load(name: &str) -> Result<Scenario> {
    if let Some(s) = Scenario::builtin(name) {
        return Ok(s);
    }
    let path = Path::new(name);
    if path.exists() {
        let text = read_scenario_file(path)?;
        return Scenario::from_toml(&text)
            .map_err(|e| match e {
                ScenarioError::Parse(m) => ScenarioError::Parse(format!("{}: {m}", path.display())),
                other => other,
            })
            .map_err(Into::into);
    }
    Err(ScenarioError::Unknown {
        name: name.into(),
        builtins: BUILTIN.join(", "),
    }
    .into())
}

/// The text of a scenario file; a directory or an unreadable file is an input error (exit 4).
fn read_scenario_file(path: &Path) -> Result<String> {
    if path.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            format!(
                "{} is a directory, not a scenario file: give a .toml file (`aiauv show paper-case1 > my.toml` \
                 writes one) or a built-in name ({})",
                path.display(),
                BUILTIN.join(", ")
            ),
        )
        .into());
    }
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// Writes the outputs of one run of `s` (prepared as `prep`) into `out`.
fn write_outputs(
    s: &Scenario,
    prep: &aiauv_sim::Prepared,
    result: &aiauv_sim::RunOutput,
    out: &Path,
    no_figures: bool,
) -> Result<()> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let scene = result
        .trajectory
        .with_scene(&prep.vehicle.chain(), &prep.world);
    output::write_trajectory_csv(&out.join("trajectory.csv"), &scene)?;
    let summary = aiauv_sim::summary_json(&result.summary);
    let json = serde_json::to_string_pretty(&summary)?;
    output::write_atomic(&out.join("summary.json"), json.as_bytes())?;
    report::write(
        out,
        &report::ReportData::new(s, prep, &scene, &summary, result.failure.as_ref()),
    )?;
    if !no_figures && result.trajectory.len() > 1 {
        let dir = out.join("figures");
        std::fs::create_dir_all(&dir)?;
        figures::case_figure(
            &dir,
            &figures::title(s, &result.summary),
            &scene,
            &s.goal.q_desired,
            &report::figure_marks(prep, &scene, result.failure.as_ref()),
        )?;
    }
    Ok(())
}

fn reproduce(target: &Path, force: bool) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let dir = outdir::OutputDir::prepare(target, outdir::Origin::new("reproduce", "paper"), force)?;
    let out = dir.path();
    let r = aiauv_sim::reproduce()?;
    for (s, res) in [
        (Scenario::paper_case1(), &r.case1),
        (Scenario::paper_case1_plant(), &r.case1_plant),
        (Scenario::paper_case2(), &r.case2),
        (Scenario::paper_case3(), &r.case3),
    ] {
        // The scene columns and the report need the prepared vehicle and world.
        let prep = aiauv_sim::prepare(&s)?;
        write_outputs(&s, &prep, res, &out.join(&s.name), false)?;
    }
    let md = aiauv_sim::claims_markdown(&r.claims);
    output::write_atomic(&out.join("claims.md"), md.as_bytes())?;
    report::write_index(out, &report_index(&r), &md)?;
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
    dir.commit()?;
    let held = r.claims.iter().filter(|c| c.holds).count();
    writeln!(
        so,
        "{held} of {} claims hold; details in {}",
        r.claims.len(),
        target.join("claims.md").display()
    )?;
    Ok(ExitCode::SUCCESS)
}

/// The lines of the index page of `reproduce`.
fn report_index(r: &aiauv_sim::Reproduction) -> Vec<report::IndexEntry> {
    [
        (Scenario::paper_case1(), &r.case1),
        (Scenario::paper_case1_plant(), &r.case1_plant),
        (Scenario::paper_case2(), &r.case2),
        (Scenario::paper_case3(), &r.case3),
    ]
    .into_iter()
    .map(|(s, res)| report::IndexEntry {
        name: s.name,
        description: s.description,
        status: res
            .failure
            .as_ref()
            .map_or("completed".into(), |f| format!("stopped: {f}")),
    })
    .collect()
}

fn run(
    scenario: &str,
    target: &Path,
    no_figures: bool,
    baseline: bool,
    force: bool,
    world: aiauv_sim::WorldPreset,
) -> Result<ExitCode> {
    let mut so = std::io::stdout().lock();
    let s = world.apply(&load(scenario)?);
    let s = if baseline { s.baseline() } else { s };
    let dir = outdir::OutputDir::prepare(target, outdir::Origin::new("run", &s.name), force)?;
    // Prepared once: the run, its outputs and the report all use this.
    let mut prep = aiauv_sim::prepare(&s).map_err(aiauv_sim::RunError::from)?;
    let e = prep.estimate;
    if e.output_mb > 50.0 {
        eprintln!(
            "note: {:.0} samples of {} columns: trajectory.csv will take about {:.0} MB",
            e.samples, e.columns, e.output_mb
        );
    }
    let result = match aiauv_sim::run_prepared(&mut prep) {
        Ok(r) => r,
        Err(e) => return failed_search(&s, &prep, &e, dir, no_figures),
    };
    write_outputs(&s, &prep, &result, dir.path(), no_figures)?;
    dir.commit()?;
    let out = target;
    let sm = &result.summary;
    writeln!(so, "scenario        {}", sm.scenario)?;
    writeln!(so, "status          {}", sm.status)?;
    // A run stopped before its first step has only its start: nothing to hold or settle.
    let no_step = sm.solver.stats.accepted == 0;
    if no_step {
        writeln!(
            so,
            "final |q~|      {:.3e} rad at t = {} s (the start: no step was taken)",
            sm.final_error_norm, sm.t_final
        )?;
    } else {
        writeln!(
            so,
            "final |q~|      {:.3e} rad at t = {} s",
            sm.final_error_norm, sm.t_final
        )?;
    }
    writeln!(
        so,
        "settle 1e-2     {}",
        sm.settle_time_1e_2
            .map_or("never".into(), |t| format!("{t:.2} s"))
    )?;
    let at_contact = |c: f64| {
        if sm.clearance_at_contact == Some(c) {
            " at the contact"
        } else {
            ""
        }
    };
    writeln!(
        so,
        "min clearance   {:.4} m (links {}, t = {:.2} s{})",
        sm.min_clearance,
        sm.min_clearance_pair,
        sm.min_clearance_time,
        at_contact(sm.min_clearance)
    )?;
    if no_step {
        writeln!(so, "HJI held        not assessed (no step was taken)")?;
    } else {
        writeln!(
            so,
            "HJI held        derived: {}, printed: {}",
            sm.hji_held, sm.hji_printed_held
        )?;
    }
    for (name, o) in &sm.obstacles {
        writeln!(
            so,
            "obstacle {name:<7}min clearance {:.4} m (link {}, t = {:.2} s{})",
            o.min_clearance,
            o.link,
            o.time,
            at_contact(o.min_clearance)
        )?;
    }
    if let Some(st) = &sm.station {
        writeln!(
            so,
            "base drift      max {:.4} m, {:.3}° (RMS {:.4} m, {:.3}°); thrust max {:.1} N",
            st.position_max,
            st.attitude_max_deg,
            st.position_rms,
            st.attitude_rms.to_degrees(),
            st.max_abs_thrust
        )?;
    }
    if let Some(tip) = &sm.tip {
        let within = tip
            .time_to_tolerance
            .map_or("never".to_string(), |t| format!("from {t:.2} s"));
        writeln!(
            so,
            "tip error       final {:.2e} m, RMS {:.4} m; within {} m {within}",
            tip.final_error, tip.rms_error, tip.tolerance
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
        if matches!(f, aiauv_sim::SimError::Interrupted { .. }) {
            eprintln!(
                "       the samples up to that moment are in {}",
                out.join("trajectory.csv").display()
            );
            return Ok(ExitCode::from(progress::INTERRUPTED));
        }
        eprintln!(
            "       the samples up to that moment are in {}",
            out.join("trajectory.csv").display()
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// A ξ(0) search that found no admissible point: the run from its best attempt is written,
/// marked as such (`status: search-failed`), unless the search was interrupted.
fn failed_search(
    s: &Scenario,
    prep: &aiauv_sim::Prepared,
    e: &aiauv_sim::SearchError,
    dir: outdir::OutputDir,
    no_figures: bool,
) -> Result<ExitCode> {
    eprintln!("error: {e}");
    if e.interrupted() {
        let text = serde_json::to_string_pretty(&serde_json::json!({
            "scenario": s.name, "status": aiauv_sim::outcome::RunStatus::Interrupted, "error": e.to_string(),
        }))?;
        output::write_atomic(&dir.path().join("summary.json"), text.as_bytes())?;
        let target = dir.target().to_path_buf();
        dir.commit()?;
        eprintln!(
            "       what the search found is in {}",
            target.join("summary.json").display()
        );
        return Ok(ExitCode::from(progress::INTERRUPTED));
    }
    let attempt = aiauv_sim::run_best_attempt_prepared(prep, e);
    write_outputs(s, prep, &attempt, dir.path(), no_figures)?;
    let target = dir.target().to_path_buf();
    dir.commit()?;
    eprintln!(
        "       the run from its best attempt (not a result: summary.json says status \"search-failed\") is in {}",
        target.display()
    );
    Ok(ExitCode::from(3))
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
        } => run(&scenario, &out, no_figures, baseline, force, world),
        Command::Export { what } => export(what),
        Command::Import {
            what:
                ImportKind::Urdf {
                    file,
                    like,
                    max_thrust,
                    out,
                },
        } => import_urdf(&file, &like, max_thrust, out.as_deref()),
        Command::Validate { scenario } => validate(&scenario),
        Command::Sweep(args) => sweep::run(args),
        Command::Scene {
            seed,
            index,
            family,
            method,
            filter,
        } => scene(seed, index, family, method, &filter),
        Command::Reproduce { out, force } => reproduce(&out, force),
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
