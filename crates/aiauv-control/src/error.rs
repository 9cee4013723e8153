//! The error type of the crate.

use aiauv_model::ModelError;
use h2hinf::H2HinfError;

/// Why the controller could not be built or could not compute a command.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A measurement or setting has the wrong number of entries.
    #[error("{what} has {found} entries where {expected} are needed")]
    WrongLength {
        /// What was given.
        what: &'static str,
        /// Entries needed.
        expected: usize,
        /// Entries given.
        found: usize,
    },
    /// A measurement is NaN or infinite.
    #[error("the measured {what}[{index}] = {value} is not a finite number")]
    NonFiniteMeasurement {
        /// Which measurement.
        what: &'static str,
        /// Entry.
        index: usize,
        /// The value.
        value: f64,
    },
    /// An obstacle's velocity error bound is negative, NaN or infinite.
    #[error(
        "obstacle {index}'s velocity_error = {value} m/s is not a bound: a finite number ≥ 0 is needed (0: the velocity is exact)"
    )]
    BadVelocityError {
        /// The obstacle.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The measured base orientation is not a usable quaternion.
    #[error(
        "the measured base orientation has norm {norm:e}; a unit quaternion [w, x, y, z] is needed"
    )]
    BadQuaternion {
        /// Its norm.
        norm: f64,
    },
    /// A setting is out of range.
    #[error("{field} = {value} is invalid: {valid}")]
    BadSetting {
        /// The setting.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What would be valid.
        valid: &'static str,
    },
    /// The joint reference is malformed.
    #[error("the joint reference is invalid: {0}")]
    BadReference(String),
    /// The game controller refused (the extension ξ on a pole of the weights, say).
    #[error(transparent)]
    Game(#[from] H2HinfError),
    /// The vehicle model refused (a mass matrix that lost definiteness, say).
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The adaptive ξ step used up its substeps within one period.
    #[error(
        "the ξ step at t = {time} s used its {substeps} substeps and covered only {reached:e} s of the period: ξ is too stiff here (next to a pole of the weights); raise the substep budget or call the controller faster"
    )]
    XiStepBudget {
        /// Time of the call.
        time: f64,
        /// The budget.
        substeps: usize,
        /// How far into the period it got (s).
        reached: f64,
    },
    /// The safety filter's program could not be solved (sizes; never infeasible with slacks).
    #[error("the safety filter failed: {0}")]
    Filter(crate::qp::QpError),
    /// The thrust allocation's program could not be solved (sizes; never infeasible).
    #[error("the thrust allocation failed: {0}")]
    Allocation(crate::qp::QpError),
    /// A tip target the chain cannot reach.
    #[error(
        "the tip target {target:?} (world, m) is out of reach by {short:.4} m: the nearest tip the joints (within their limits) reach is {nearest:?}"
    )]
    TipOutOfReach {
        /// The target.
        target: [f64; 3],
        /// The nearest reachable tip position.
        nearest: [f64; 3],
        /// The distance between them (m).
        short: f64,
    },
    /// The time of a call is not finite, or before the last update's (time runs forward).
    #[error("{}", bad_time(*time, *previous))]
    BadTime {
        /// The time given (s).
        time: f64,
        /// The last update's (s; −inf before the first).
        previous: f64,
    },
    /// ξ became non-finite.
    #[error("the extension state ξ[{index}] became non-finite at t = {time} s")]
    XiNonFinite {
        /// Entry.
        index: usize,
        /// Time of the call.
        time: f64,
    },
}

fn bad_time(time: f64, previous: f64) -> String {
    if previous.is_finite() {
        format!(
            "t = {time} s is invalid: a finite time at or after the last update's ({previous} s) is needed (time runs forward; set_xi resets the controller)"
        )
    } else {
        format!("t = {time} s is invalid: a finite time is needed")
    }
}
