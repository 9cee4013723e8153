//! `[mpc]`: a linear model-predictive controller with obstacle constraints, the field's
//! optimisation-based avoidance baseline.

use serde::{Deserialize, Serialize};

/// `[mpc]`: the input changes over a horizon of `horizon` steps of `dt` nearest `u*` whose
/// predicted (obstacle, link) clearances, linearised along the nominal trajectory, keep
/// `clearance`, within the joint and torque limits ([`aiauv_control::mpc`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MpcSpec {
    /// `N`: steps of the horizon.
    pub horizon: usize,
    /// `Δt` (s): the step.
    pub dt: f64,
    /// `γ`: step `k`'s input change weighs `γ^k`.
    #[serde(default = "one")]
    pub discount: f64,
    /// `ρ_s`: the exact penalty of a step's slack.
    #[serde(default = "slack_weight")]
    pub slack_weight: f64,
    /// Obstacle rows are screened in below this nominal margin (m).
    #[serde(default = "range")]
    pub range: f64,
    /// Joint-limit rows are screened in below this nominal margin (rad).
    #[serde(default = "limit_range")]
    pub limit_range: f64,
    /// `d_safe` (m): the clearance kept.
    #[serde(default)]
    pub clearance: f64,
}

fn one() -> f64 {
    1.0
}

fn slack_weight() -> f64 {
    1e3
}

fn range() -> f64 {
    0.2
}

fn limit_range() -> f64 {
    0.2
}

impl MpcSpec {
    /// The section with `horizon` steps of `dt` and every other setting at its default.
    pub fn new(horizon: usize, dt: f64) -> Self {
        Self {
            horizon,
            dt,
            discount: one(),
            slack_weight: slack_weight(),
            range: range(),
            limit_range: limit_range(),
            clearance: 0.0,
        }
    }
}
