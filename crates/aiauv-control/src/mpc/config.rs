//! The MPC's settings and their checks.

use crate::ControlError;

/// The longest horizon accepted (steps).
pub const MAX_HORIZON: usize = 50;

/// The MPC's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct MpcConfig {
    /// `N`: steps of the horizon, 1 ..= [`MAX_HORIZON`].
    pub horizon: usize,
    /// `Δt` (s): the step, in (0, 1].
    pub dt: f64,
    /// `γ`: the weight of step `k`'s input change is `γ^k`, in (0, 1].
    pub discount: f64,
    /// `ρ_s` (> 0): the exact penalty of a step's slack.
    pub slack_weight: f64,
    /// Obstacle rows are screened in below this nominal margin (m, > 0).
    pub range: f64,
    /// Joint-limit rows are screened in below this nominal margin (rad, > 0).
    pub limit_range: f64,
    /// `d_safe` (m, ≥ 0): the clearance every (obstacle, link) pair keeps.
    pub clearance: f64,
    /// Physical joint limits `L_i` (rad, > 0), `|q_i| ≤ L_i` (empty: none).
    pub joint_limit: Vec<f64>,
    /// Joint torque limits (N·m, > 0) through the affine map of (41) (`None`: none).
    pub torque_limit: Option<Vec<f64>>,
}

fn bad(field: &'static str, value: f64, valid: &'static str) -> ControlError {
    ControlError::BadSetting {
        field,
        value,
        valid,
    }
}

impl MpcConfig {
    /// Checks every setting for `n` joints.
    ///
    /// # Errors
    /// [`ControlError::BadSetting`] naming the field and value, [`ControlError::WrongLength`] for
    /// a list of the wrong length.
    pub fn validate(&self, n: usize) -> Result<(), ControlError> {
        let positive = |v: f64| v > 0.0 && v.is_finite();
        let scalars = [
            (
                "mpc.horizon",
                self.horizon as f64,
                (1..=MAX_HORIZON).contains(&self.horizon),
                "the horizon N must be a whole number of steps in 1..=50",
            ),
            (
                "mpc.dt",
                self.dt,
                self.dt > 0.0 && self.dt <= 1.0,
                "the step Δt must be a number of seconds in (0, 1]",
            ),
            (
                "mpc.discount",
                self.discount,
                self.discount > 0.0 && self.discount <= 1.0,
                "the discount γ must be a number in (0, 1]",
            ),
            (
                "mpc.slack_weight",
                self.slack_weight,
                positive(self.slack_weight),
                "the slack penalty ρ_s must be a finite number > 0",
            ),
            (
                "mpc.range",
                self.range,
                positive(self.range),
                "the screening distance must be a finite number of metres > 0",
            ),
            (
                "mpc.limit_range",
                self.limit_range,
                positive(self.limit_range),
                "the joint screening margin must be a finite number of radians > 0",
            ),
            (
                "mpc.clearance",
                self.clearance,
                self.clearance >= 0.0 && self.clearance.is_finite(),
                "the clearance kept must be a finite number of metres ≥ 0",
            ),
        ];
        if let Some(&(field, value, _, valid)) = scalars.iter().find(|c| !c.2) {
            return Err(bad(field, value, valid));
        }
        self.validate_limits(n)
    }

    /// The joint and torque limits: one per joint (or none), each finite and > 0.
    fn validate_limits(&self, n: usize) -> Result<(), ControlError> {
        if !self.joint_limit.is_empty() && self.joint_limit.len() != n {
            return Err(ControlError::WrongLength {
                what: "mpc.joint_limit",
                expected: n,
                found: self.joint_limit.len(),
            });
        }
        if let Some(v) = self
            .joint_limit
            .iter()
            .find(|v| !(**v > 0.0 && v.is_finite()))
        {
            return Err(bad(
                "mpc.joint_limit",
                *v,
                "a joint limit must be a finite number of radians > 0",
            ));
        }
        if let Some(t) = &self.torque_limit {
            if t.len() != n {
                return Err(ControlError::WrongLength {
                    what: "mpc.torque_limit",
                    expected: n,
                    found: t.len(),
                });
            }
            if let Some(v) = t.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
                return Err(bad(
                    "mpc.torque_limit",
                    *v,
                    "a torque limit must be a finite number of N·m > 0",
                ));
            }
        }
        Ok(())
    }
}
