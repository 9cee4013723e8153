//! `[filter]`: the safety filter's settings.

use super::{PerJoint, zero};
use aiauv_control::FilterConfig;
use serde::{Deserialize, Serialize};

/// `[filter]`: the safety filter (second-order control barrier functions for the joint limits
/// and the self-collision pairs, the torque limits of `plant.torque_limit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// `α₁, α₂` (1/s) of `ḧ + (α₁ + α₂) ḣ + α₁α₂ h ≥ |a_h|ᵀ w̄`.
    #[serde(default = "default_alpha")]
    pub alpha: [f64; 2],
    /// `α₁, α₂` (1/s) of the joint-limit rows (default: `alpha`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub limit_alpha: Option<[f64; 2]>,
    /// The largest `α₁` (1/s) a row may be given at the start so that `ψ₁(0) = ḣ + α₁h ≥ 0`.
    #[serde(default = "default_max_alpha")]
    pub max_alpha: f64,
    /// Clearance (m) every collision pair keeps.
    #[serde(default = "default_filter_clearance")]
    pub clearance: f64,
    /// Bound `w̄` (rad/s²) on the model mismatch the rows are robust to: one or per joint.
    #[serde(default = "zero")]
    pub w_bar: PerJoint,
    /// The model error the rows hold for: `[filter.uncertainty]`.
    #[serde(default)]
    pub uncertainty: UncertaintySpec,
    /// A disturbance observer beside the worst case: `[filter.observer]` (none: the worst case
    /// alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub observer: Option<ObserverSpec>,
    /// Braking rows: each closing row also keeps its braking distance at this fraction (0, 1] of
    /// the deceleration its inputs can give within the limits (none: the exponential condition
    /// alone).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub braking: Option<f64>,
    /// Torque limits as hard rows (what the plant can apply); `false`: relaxed last.
    #[serde(default = "hard_torque")]
    pub hard_torque: bool,
    /// Exact-penalty weights of a row's slack by class: contacts, joint limits, torques (the
    /// last only with `hard_torque = false`).
    #[serde(default = "default_slack_weights")]
    pub slack_weights: [f64; aiauv_control::SLACK_CLASSES],
    /// The thrusters as inputs of the filter too: their forces may leave `plant.thrust`, within
    /// each thruster's `max_force`, where the joints alone cannot keep a row (AIAUV).
    #[serde(default)]
    pub thrusters: bool,
    /// Weight of `‖δ‖²` (the thrust change, N) beside `‖u − u*‖²` ((rad/s²)²/N²).
    #[serde(default = "default_thrust_weight")]
    pub thrust_weight: f64,
    /// The most QP iterations one call may spend (all its solves together); a call that would
    /// need more holds the last call's inputs, and the run counts it (none: unbounded).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_qp_iterations: Option<usize>,
}

/// `[filter.uncertainty]`: the plants the rows must hold for, relative to the controller's
/// estimates (`plant.inertia_estimate`, `plant.drag_estimate`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintySpec {
    /// `[μ₋, μ₊]`: the true inertia over the estimated one (`M = μ M̂`). Case 2's
    /// `inertia_estimate = 0.5` is `μ = 2`.
    #[serde(default = "unit_range")]
    pub inertia: [f64; 2],
    /// `[δ₋, δ₊]`: the true drag over the estimated one (`D = δ D̂`).
    #[serde(default = "unit_range")]
    pub drag: [f64; 2],
    /// Each thruster's force may be off its command by this fraction.
    #[serde(default)]
    pub thrust: f64,
}

/// `[filter.observer]`: the generalised-momentum observer of the realised acceleration error
/// (`aiauv_control::filter::DisturbanceObserver`): each row keeps the weaker of its worst-case
/// form and the form with the observed error within its bound
/// `E e^{−K t} + ρ/K + 2ρT̄ + ρ(t − t_k)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObserverSpec {
    /// `K` (1/s): the observer's gain (its lag is `1/K`).
    pub gain: f64,
    /// `ρ`: the bound on the rate of change of the acceleration error ((m/s², rad/s²) per s).
    pub rate_bound: f64,
}

impl Default for UncertaintySpec {
    fn default() -> Self {
        Self {
            inertia: unit_range(),
            drag: unit_range(),
            thrust: 0.0,
        }
    }
}

fn unit_range() -> [f64; 2] {
    [1.0, 1.0]
}

fn hard_torque() -> bool {
    FilterConfig::DEFAULT_HARD_TORQUE
}

fn default_max_alpha() -> f64 {
    FilterConfig::DEFAULT_MAX_ALPHA
}

fn default_alpha() -> [f64; 2] {
    FilterConfig::DEFAULT_ALPHA
}

fn default_filter_clearance() -> f64 {
    FilterConfig::DEFAULT_CLEARANCE
}

fn default_slack_weights() -> [f64; aiauv_control::SLACK_CLASSES] {
    FilterConfig::DEFAULT_SLACK_WEIGHTS
}

fn default_thrust_weight() -> f64 {
    aiauv_control::filter::ThrusterInputs::DEFAULT_WEIGHT
}

impl Default for FilterSpec {
    fn default() -> Self {
        Self {
            alpha: default_alpha(),
            limit_alpha: None,
            max_alpha: default_max_alpha(),
            clearance: default_filter_clearance(),
            w_bar: zero(),
            uncertainty: UncertaintySpec::default(),
            observer: None,
            braking: None,
            hard_torque: FilterConfig::DEFAULT_HARD_TORQUE,
            slack_weights: default_slack_weights(),
            thrusters: false,
            thrust_weight: default_thrust_weight(),
            max_qp_iterations: None,
        }
    }
}
