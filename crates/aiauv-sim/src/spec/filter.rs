//! `[filter]`: the safety filter's settings.

use super::{PerJoint, zero};
use serde::{Deserialize, Serialize};

/// `[filter]`: the safety filter (second-order control barrier functions for the joint limits
/// and the self-collision pairs, the torque limits of `plant.torque_limit`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FilterSpec {
    /// `α₁, α₂` (1/s) of `ḧ + (α₁ + α₂) ḣ + α₁α₂ h ≥ |a_h|ᵀ w̄`.
    #[serde(default = "default_alpha")]
    pub alpha: [f64; 2],
    /// Clearance (m) every collision pair keeps.
    #[serde(default = "default_filter_clearance")]
    pub clearance: f64,
    /// Bound `w̄` (rad/s²) on the model mismatch the rows are robust to: one or per joint.
    #[serde(default = "zero")]
    pub w_bar: PerJoint,
    /// Exact-penalty weights of the slacks: contacts, joint limits, torques.
    #[serde(default = "default_slack_weights")]
    pub slack_weights: [f64; 3],
    /// The thrusters as inputs of the filter too: their forces may leave `plant.thrust`, within
    /// each thruster's `max_force`, where the joints alone cannot keep a row (AIAUV).
    #[serde(default)]
    pub thrusters: bool,
    /// Weight of `‖δ‖²` (the thrust change, N) beside `‖u − u*‖²` ((rad/s²)²/N²).
    #[serde(default = "default_thrust_weight")]
    pub thrust_weight: f64,
}

fn default_alpha() -> [f64; 2] {
    [5.0, 5.0]
}

fn default_filter_clearance() -> f64 {
    0.02
}

fn default_slack_weights() -> [f64; 3] {
    [1e6, 1e4, 1e2]
}

fn default_thrust_weight() -> f64 {
    0.01
}

impl Default for FilterSpec {
    fn default() -> Self {
        Self {
            alpha: default_alpha(),
            clearance: default_filter_clearance(),
            w_bar: zero(),
            slack_weights: default_slack_weights(),
            thrusters: false,
            thrust_weight: default_thrust_weight(),
        }
    }
}
