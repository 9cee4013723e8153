//! `run()`: prepare → ξ(0) → simulate → summarize.

use crate::summary::{Summary, summarize};
use crate::xi::predict::predictor_until;
use crate::xi::{SearchBudget, XiSearch, search_xi0_within};
use crate::{Prepared, RunError, Scenario, SearchError, SimError, Trajectory, XiMode, prepare};
use crate::{simulate, simulate_sampled};
use std::time::Instant;

/// Everything a run produced. `failure` is set when the run stopped early; the trajectory then
/// holds the samples up to that moment.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// Samples.
    pub trajectory: Trajectory,
    /// Summary.
    pub summary: Summary,
    /// Why the run stopped early.
    pub failure: Option<SimError>,
}

/// ξ(0) of a prepared scenario: as given, or searched (at t = 0, or on the predicted run).
///
/// # Errors
/// [`SearchError`] when the search finds no admissible point.
pub fn initial_xi(prep: &mut Prepared) -> Result<(Vec<f64>, Option<XiSearch>), SearchError> {
    let x0 = prep.x0();
    match prep.xi.clone() {
        XiMode::Fixed(v) => Ok((v, None)),
        XiMode::Search {
            from,
            max_evaluations,
            max_seconds,
            predict,
        } => {
            // The predicted runs stop at the search's time budget (a run of a stiff scenario
            // can take far longer than the budget by itself).
            let deadline = std::time::Duration::try_from_secs_f64(max_seconds)
                .ok()
                .and_then(|d| std::time::Instant::now().checked_add(d));
            let predicted = predict.and_then(|p| predictor_until(prep, p, deadline));
            let phys = prep.physical_limit.clone();
            let budget = SearchBudget {
                evaluations: max_evaluations,
                seconds: max_seconds,
            };
            let r = search_xi0_within(&mut prep.game, &x0, &from, &phys, budget, predicted)?;
            Ok((r.xi0.clone(), Some(r)))
        }
    }
}

/// Runs a scenario: validation, ξ(0) search, simulation (continuous, or sampled-data when
/// `simulation.controller_rate` is set), summary.
///
/// # Errors
/// [`RunError`] when the scenario is invalid or the ξ(0) search finds nothing. A simulation that
/// stops early is not an error here: [`RunOutput::failure`] says why, and the output keeps what
/// was computed.
pub fn run(s: &Scenario) -> Result<RunOutput, RunError> {
    let mut prep = prepare(s)?;
    Ok(run_prepared(&mut prep)?)
}

/// [`run`] of a scenario prepared already (a caller that needs the [`Prepared`] for its own
/// outputs prepares once). The search of ξ(0) evaluates `prep`'s game controller.
///
/// # Errors
/// [`SearchError`] when the ξ(0) search finds nothing.
pub fn run_prepared(prep: &mut Prepared) -> Result<RunOutput, SearchError> {
    let start = Instant::now();
    let (xi0, search) = initial_xi(prep)?;
    let prep = &*prep;
    let out = match prep.sim.controller_rate {
        None => simulate(prep, &xi0),
        Some(rate) => simulate_sampled(prep, &xi0, rate),
    };
    let summary = summarize(prep, &out, xi0, search, start.elapsed().as_secs_f64());
    Ok(RunOutput {
        trajectory: out.trajectory,
        summary,
        failure: out.failure,
    })
}

/// The run from the best attempt of a ξ(0) search that failed, marked as such: its summary's
/// `status` is `search-failed` and its `error` says why the search failed (what was closest and
/// which constraint was short). For looking at what went wrong, never as a result.
///
/// # Errors
/// [`RunError::Scenario`] when the scenario is invalid.
pub fn run_best_attempt(s: &Scenario, failed: &SearchError) -> Result<RunOutput, RunError> {
    Ok(run_best_attempt_prepared(&prepare(s)?, failed))
}

/// [`run_best_attempt`] of a scenario prepared already.
pub fn run_best_attempt_prepared(prep: &Prepared, failed: &SearchError) -> RunOutput {
    let start = Instant::now();
    let SearchError::Infeasible { xi, .. } = failed;
    let out = match prep.sim.controller_rate {
        None => simulate(prep, xi),
        Some(rate) => simulate_sampled(prep, xi, rate),
    };
    let mut summary = summarize(prep, &out, xi.clone(), None, start.elapsed().as_secs_f64());
    summary.status = crate::outcome::RunStatus::SearchFailed;
    let run = out.failure.as_ref().map_or(String::new(), |f| {
        format!("; this run then stopped early: {f}")
    });
    summary.error = Some(format!(
        "not a result: the run from the best attempt of a failed search ({failed}){run}"
    ));
    RunOutput {
        trajectory: out.trajectory,
        summary,
        failure: out.failure,
    }
}

/// Whether a run's result is only that it was interrupted (a stop requested during its
/// simulation or its ξ(0) search): not a result, for batches to leave to a resume.
pub fn cut_short(r: &Result<RunOutput, crate::RunError>) -> bool {
    match r {
        Ok(out) => matches!(out.failure, Some(crate::SimError::Interrupted { .. })),
        Err(crate::RunError::Search(e)) => e.interrupted(),
        Err(_) => false,
    }
}
