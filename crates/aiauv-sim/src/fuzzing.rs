//! The contract every scenario text must meet, whatever it holds: shared by the fuzz target
//! (`fuzz/fuzz_targets/scenario.rs`, `cargo fuzz`), the property test of the suite
//! (`tests/fuzz_scenarios.rs`) and the long-session driver (`examples/fuzz_scenarios.rs`).
//!
//! The contract: no panic; a rejection names a field (a parse error its line and the field at
//! it, an invalid scenario every bad field by its path); an accepted scenario ends, within a time
//! bound, in a result or a typed stop reason. The run is shortened first (to
//! [`RUN_SECONDS`] simulated seconds, a small search budget), so that a fuzzer tries many inputs.
//!
//! ```
//! use aiauv_sim::fuzzing::{Outcome, check_scenario_text};
//! let text = aiauv_sim::Scenario::paper_case1().to_toml();
//! assert_eq!(check_scenario_text(&text), Ok(Outcome::Ran));
//! assert_eq!(check_scenario_text("name = 3"), Ok(Outcome::Unreadable));
//! ```

use crate::{RunError, Scenario, ScenarioError};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::time::Instant;

/// Simulated time of a checked run (s).
pub const RUN_SECONDS: f64 = 0.1;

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

const SECTIONS: [&str; 12] = [
    "name",
    "description",
    "vehicle",
    "plant",
    "goal",
    "barriers",
    "weights",
    "controller",
    "xi",
    "obstacles",
    "filter",
    "simulation",
];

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
    let start = Instant::now();
    let r = catch_unwind(AssertUnwindSafe(|| check(text)));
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
    match crate::run(&s) {
        Err(RunError::Scenario(ScenarioError::Invalid(problems))) => {
            if problems.is_empty() {
                return Err("an invalid scenario with no problem listed".into());
            }
            for p in &problems {
                let head = p.field.split(['.', '[', ',']).next().unwrap_or("");
                if !SECTIONS.contains(&head) || p.message.trim().is_empty() {
                    return Err(format!("a problem that names no field: {p:?}"));
                }
            }
            Ok(Outcome::Invalid)
        }
        Err(RunError::Scenario(e)) => Err(format!("an unexpected rejection: {e}")),
        Err(RunError::Search(_)) => Ok(Outcome::SearchFailed),
        Ok(out) => {
            if out.summary.samples != out.trajectory.len() {
                return Err("the summary disagrees with the trajectory".into());
            }
            match out.failure {
                None => Ok(Outcome::Ran),
                Some(f) if f.to_string().contains("t = ") => Ok(Outcome::Stopped),
                Some(f) => Err(format!("a stop reason without its time: {f}")),
            }
        }
    }
}
