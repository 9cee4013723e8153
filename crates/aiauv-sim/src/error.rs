//! Error types of the simulator.

use crate::LoopError;
use crate::outcome::{SearchStop, StopKind};
use aiauv_control::MarginId;
pub use aiauv_scenario::{FieldProblem, ScenarioError};

/// The ξ(0) search found no admissible point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SearchError {
    /// The best point found violates constraints.
    #[error(
        "the search for xi(0){} found no admissible point in {evaluations} evaluations: the closest attempt, \
         at distance {distance:.4} from xi_0, misses {}{}; try another xi.search_from, a larger budget, or fix xi.initial",
        .stopped.as_ref().map(|w| format!(" stopped ({w}) and")).unwrap_or_default(),
        .violated.first().map_or("nothing", String::as_str),
        match .violated.len() { 0 | 1 => String::new(), k => format!(" (and {} more: {})", k - 1, .violated[1..].join(", ")) }
    )]
    Infeasible {
        /// Distance of the best point from ξ_0.
        distance: f64,
        /// Violated constraints with their values, the furthest from holding first.
        violated: Vec<String>,
        /// Objective evaluations used.
        evaluations: usize,
        /// The best attempt.
        xi: Vec<f64>,
        /// Why the search stopped before its solver finished (time budget, interrupted).
        stopped: Option<SearchStop>,
    },
}

/// What stopped a simulation before its final time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A barrier pole was crossed between two steps (a collision, a joint-limit violation, or the
    /// ξ configuration passing a pole of its weights).
    #[error("{what} at t = {time:.6} s (the barrier changed sign between two integration steps)")]
    BarrierCrossed {
        /// Time of the crossing (located by bisection on the dense output).
        time: f64,
        /// What crossed, e.g. "links 3 and 7 collided".
        what: String,
        /// Which margin.
        margin: MarginId,
        /// The robot's configuration (`true`) or the ξ configuration of the weights (`false`).
        robot: bool,
    },
    /// A state component became NaN or infinite.
    #[error("the state became non-finite (component {component}) at t = {time:.6} s")]
    NonFinite {
        /// Time.
        time: f64,
        /// The first non-finite component.
        component: String,
    },
    /// A state component exceeded the divergence limit.
    #[error(
        "the simulation diverged at t = {time:.6} s: |{component}| = {value:e} exceeds simulation.divergence_limit = {limit:e}"
    )]
    Diverged {
        /// Time.
        time: f64,
        /// Which component.
        component: String,
        /// Its value.
        value: f64,
        /// The limit.
        limit: f64,
    },
    /// The sampled-data loop lost stability: the state grew without bound or became non-finite.
    #[error(
        "the sampled-data loop is unstable at controller_rate = {rate} Hz: {component} reached {value:e} at t = {time:.6} s; call the controller faster"
    )]
    UnstableRate {
        /// Time.
        time: f64,
        /// The controller rate (Hz).
        rate: f64,
        /// Which component.
        component: String,
        /// Its value.
        value: f64,
    },
    /// The adaptive step size collapsed.
    #[error("the step size fell to {h:e} s at t = {time:.6} s{}", cause.as_ref().map(|c| format!(" ({c})")).unwrap_or_default())]
    StepSizeTooSmall {
        /// Time.
        time: f64,
        /// Step size.
        h: f64,
        /// The complaint that forced the reductions, or the nearest pole of the weights.
        cause: Option<String>,
    },
    /// The controller or the plant refused to evaluate.
    #[error("the closed loop failed at t = {time:.6} s: {error}")]
    Loop {
        /// Time.
        time: f64,
        /// What refused.
        error: LoopError,
    },
    /// The step budget ran out.
    #[error("simulation.max_steps = {steps} accepted steps were used up at t = {time:.6} s")]
    MaxSteps {
        /// Time reached.
        time: f64,
        /// The budget.
        steps: usize,
    },
    /// A stop was requested from outside ([`crate::interrupt::request`], Ctrl-C).
    #[error("interrupted at t = {time:.6} s")]
    Interrupted {
        /// Time reached.
        time: f64,
    },
    /// A predicted run of the ξ(0) search passed the search's time budget
    /// (`xi.search_max_seconds`).
    #[error("stopped at t = {time:.6} s: the xi(0) search's time budget ran out")]
    OverBudget {
        /// Time reached.
        time: f64,
    },
}

impl SimError {
    /// When the run stopped.
    pub fn time(&self) -> f64 {
        match self {
            SimError::BarrierCrossed { time, .. }
            | SimError::NonFinite { time, .. }
            | SimError::Diverged { time, .. }
            | SimError::UnstableRate { time, .. }
            | SimError::StepSizeTooSmall { time, .. }
            | SimError::Loop { time, .. }
            | SimError::MaxSteps { time, .. }
            | SimError::Interrupted { time }
            | SimError::OverBudget { time } => *time,
        }
    }

    /// A short tag of the kind of stop, for tables (`contact`, `joint-limit`, `xi-pole`, `diverged`, ...).
    pub fn kind(&self) -> StopKind {
        match self {
            SimError::BarrierCrossed {
                robot: true,
                margin,
                ..
            } if margin.is_joint_limit() => StopKind::JointLimit,
            SimError::BarrierCrossed { robot: true, .. } => StopKind::Contact,
            SimError::BarrierCrossed { robot: false, .. } => StopKind::XiPole,
            SimError::NonFinite { .. } => StopKind::NonFinite,
            SimError::Diverged { .. } => StopKind::Diverged,
            SimError::UnstableRate { .. } => StopKind::UnstableRate,
            SimError::StepSizeTooSmall { .. } => StopKind::StepSize,
            SimError::Loop { .. } => StopKind::LoopError,
            SimError::MaxSteps { .. } => StopKind::MaxSteps,
            SimError::Interrupted { .. } => StopKind::Interrupted,
            SimError::OverBudget { .. } => StopKind::TimeBudget,
        }
    }
}

/// Any failure of a run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The ξ(0) search failed.
    #[error(transparent)]
    Search(#[from] SearchError),
}

impl SearchError {
    /// Whether the search was stopped by a request ([`crate::interrupt::request`], Ctrl-C).
    pub fn interrupted(&self) -> bool {
        match self {
            SearchError::Infeasible { stopped, .. } => {
                matches!(stopped, Some(SearchStop::Interrupted))
            }
        }
    }
}
