//! The contract every scenario text (and every study file) must meet, whatever it holds: shared
//! by the fuzz targets (`fuzz/fuzz_targets/scenario.rs`, `study.rs`; `cargo fuzz`), the property
//! tests of the suite (`tests/fuzz_scenarios.rs`, `tests/fuzz_studies.rs`) and the long-session
//! driver (`examples/fuzz_scenarios.rs`).
//!
//! The contract: no panic; a rejection names a field (a parse error its line and the field at
//! it, an invalid scenario every bad field by its path); an accepted scenario ends, within a time
//! bound, in a result or a typed stop reason. The run is shortened first (to
//! [`RUN_SECONDS`] simulated seconds, a small search budget), so that a fuzzer tries many inputs.
//!
//! ```
//! use aiauv_study::fuzzing::{Outcome, check_scenario_text};
//! let text = aiauv_sim::Scenario::paper_case1().to_toml();
//! assert_eq!(check_scenario_text(&text), Ok(Outcome::Ran));
//! assert_eq!(check_scenario_text("name = 3"), Ok(Outcome::Unreadable));
//! ```

use aiauv_sim::{RunError, Scenario, ScenarioError};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// Simulated time of a checked run (s).
pub const RUN_SECONDS: f64 = 0.1;

/// Wall-clock budget of a checked run's simulation (s):
/// [`SimulationSpec::max_wall_seconds`](aiauv_sim::SimulationSpec::max_wall_seconds).
pub const RUN_WALL_SECONDS: f64 = 15.0;

/// Wall-clock bound of one check (s).
pub const TIME_BOUND_S: f64 = 60.0;

/// How a scenario text ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// Not a scenario (syntax, unknown key, wrong type).
    Unreadable,
    /// Read, but some fields are invalid.
    Invalid,
    /// The ξ(0) search found nothing.
    SearchFailed,
    /// Ran to its (shortened) end.
    Ran,
    /// Ran and stopped early with a typed reason.
    Stopped,
}

/// Whether `head` is a top-level key of a scenario file: the first segment of a path of the
/// scenario reference ([`FIELDS`](aiauv_sim::FIELDS)), which a test holds to every field a scenario
/// can hold, so that a new section is known here without a second list.
fn is_section(head: &str) -> bool {
    aiauv_sim::FIELDS
        .iter()
        .any(|d| d.path.split('.').next() == Some(head))
}

/// Shortens the run of an accepted scenario (simulated time, steps, search, controller rate).
fn shorten(s: &mut Scenario) {
    let sim = &mut s.simulation;
    if sim.t_end > RUN_SECONDS {
        sim.t_end = RUN_SECONDS;
    }
    if sim.dt_out > sim.t_end && sim.t_end > 0.0 {
        sim.dt_out = sim.t_end;
    }
    sim.max_steps = sim.max_steps.min(20_000);
    // The run's own budget, well inside the check's bound: a mutation that makes every step
    // slow (a relaxed program at every evaluation, say) ends in a typed stop, not in a check
    // that outlasts its bound on a loaded machine.
    sim.max_wall_seconds = Some(sim.max_wall_seconds.map_or(RUN_WALL_SECONDS, |w| {
        if w > 0.0 { w.min(RUN_WALL_SECONDS) } else { w }
    }));
    if let Some(r) = sim.controller_rate.as_mut() {
        *r = r.min(2_000.0);
    }
    if let Some(k) = sim.xi_substeps.as_mut() {
        *k = (*k).min(1_000);
    }
    s.xi.search_max_evaluations = s.xi.search_max_evaluations.min(5);
    s.xi.search_max_seconds = s.xi.search_max_seconds.min(5.0);
    if let Some(h) = s.xi.predict_horizon.as_mut() {
        *h = h.min(RUN_SECONDS);
    }
}

/// Checks the contract on `text`.
///
/// # Errors
/// What broke the contract: a panic (with its message), a rejection that names no field, a run
/// past the time bound, a summary that disagrees with its trajectory.
pub fn check_scenario_text(text: &str) -> Result<Outcome, String> {
    guarded(|| check(text))
}

/// Checks the contract on a study file's `text`: no panic; a rejection names its field (a parse
/// error its line, an invalid study every problem by its field); an accepted study holds at most
/// [`MAX_RUNS`](crate::sweep::MAX_RUNS) runs, and its first and last runs' scenarios keep the
/// scenario contract (built, shortened and run). The base must be a built-in: no file is read.
///
/// ```
/// use aiauv_study::fuzzing::{Outcome, check_study_text};
/// let study = "name = \"s\"\nbase = \"paper-case2\"\nseed = 1\n\
///              [[param]]\npath = \"plant.inertia_estimate\"\nuniform = [0.3, 1.7]\n";
/// assert_eq!(check_study_text(study), Ok(Outcome::Ran));
/// assert_eq!(check_study_text("name = 3"), Ok(Outcome::Unreadable));
/// let bad = study.replace("0.3", "-0.3");
/// assert_eq!(check_study_text(&bad), Ok(Outcome::Invalid));
/// ```
///
/// # Errors
/// As [`check_scenario_text`].
pub fn check_study_text(text: &str) -> Result<Outcome, String> {
    guarded(|| check_study(text))
}

fn check_study(text: &str) -> Result<Outcome, String> {
    use crate::sweep::{MAX_RUNS, Study, StudyProblem, SweepError};
    let load = |name: &str| {
        Scenario::builtin(name).ok_or_else(|| StudyProblem {
            field: "base".into(),
            message: format!("{name:?} is not a built-in"),
        })
    };
    let study = match Study::from_text(text, "study.toml", load) {
        Ok(s) => s,
        Err(SweepError::Parse { message, .. }) if message.contains("line ") => {
            return Ok(Outcome::Unreadable);
        }
        Err(SweepError::Invalid(problems)) => {
            if problems.is_empty() {
                return Err("an invalid study with no problem listed".into());
            }
            if let Some(p) = problems
                .iter()
                .find(|p| p.field.trim().is_empty() || p.message.trim().is_empty())
            {
                return Err(format!("a problem that names no field: {p:?}"));
            }
            return Ok(Outcome::Invalid);
        }
        Err(e) => return Err(format!("an unexpected rejection: {e}")),
    };
    let runs = study.runs();
    if runs == 0 || runs > MAX_RUNS {
        return Err(format!("an accepted study of {runs} runs"));
    }
    let mut worst = Outcome::Ran;
    for run in [0, runs - 1] {
        let sample = match study.sample(run) {
            Ok(s) => s,
            Err(p) if p.field == format!("run {run}") && !p.message.is_empty() => {
                return Ok(Outcome::Invalid);
            }
            Err(p) => return Err(format!("run {run} refused without naming it: {p:?}")),
        };
        match check(&sample.scenario.to_toml())? {
            Outcome::Ran => {}
            Outcome::Unreadable => {
                return Err(format!("run {run}'s scenario does not read back"));
            }
            o => worst = o,
        }
    }
    Ok(worst)
}

fn guarded(f: impl FnOnce() -> Result<Outcome, String>) -> Result<Outcome, String> {
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(f));
    let out = r.map_err(|p| {
        let what = p
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        format!("panic: {what}")
    })?;
    let took = start.elapsed().as_secs_f64();
    if took > TIME_BOUND_S {
        return Err(format!(
            "took {took:.1} s, past the bound of {TIME_BOUND_S} s"
        ));
    }
    out
}

fn check(text: &str) -> Result<Outcome, String> {
    let mut s = match Scenario::from_toml(text) {
        Ok(s) => s,
        Err(ScenarioError::Parse(m)) if m.contains("line ") || m.starts_with('`') => {
            return Ok(Outcome::Unreadable);
        }
        Err(e) => return Err(format!("a parse error without a line or a field: {e}")),
    };
    shorten(&mut s);
    match aiauv_sim::run(&s) {
        Err(RunError::Scenario(ScenarioError::Invalid(problems))) => {
            if problems.is_empty() {
                return Err("an invalid scenario with no problem listed".into());
            }
            for p in &problems {
                let head = p.field.split(['.', '[', ',']).next().unwrap_or("");
                if !is_section(head) || p.message.trim().is_empty() {
                    return Err(format!("a problem that names no field: {p:?}"));
                }
            }
            Ok(Outcome::Invalid)
        }
        Err(RunError::Scenario(e)) => Err(format!("an unexpected rejection: {e}")),
        Err(RunError::Search(_)) => Ok(Outcome::SearchFailed),
        Err(e) => Err(format!(
            "an error of a kind the contract does not know: {e}"
        )),
        Ok(out) => {
            if out.summary.samples != out.trajectory.len() {
                return Err("the summary disagrees with the trajectory".into());
            }
            match out.failure {
                None => Ok(Outcome::Ran),
                Some(f) if f.time().is_finite() && f.time() >= 0.0 => Ok(Outcome::Stopped),
                Some(f) => Err(format!("a stop reason without its time: {f}")),
            }
        }
    }
}
