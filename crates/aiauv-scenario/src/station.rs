//! `[station]`: station-keeping of the base through the thrusters.

use serde::{Deserialize, Serialize};

/// How the base wrench becomes thruster forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum AllocationSpec {
    /// The bounded program: the wrench exactly when the limits allow, else the bounded
    /// least-squares optimum.
    #[default]
    Qp,
    /// The weighted pseudo-inverse, each force clipped at its limit (the baseline).
    PseudoInverse,
}

/// `[station]`: a PD law on the base pose with the arm's reaction fed forward, its wrench
/// produced by the thrusters (AIAUV with thrusters).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StationSpec {
    /// Hold position of the base (world, m); default: the initial one (the origin).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_position: Option<[f64; 3]>,
    /// Hold attitude `[w, x, y, z]`; default: the initial one (level, `[1, 0, 0, 0]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hold_orientation: Option<[f64; 4]>,
    /// `k_p` of the position (1/s²).
    #[serde(default = "four")]
    pub kp_position: f64,
    /// `k_d` of the position (1/s).
    #[serde(default = "four")]
    pub kd_position: f64,
    /// `k_R` of the attitude (1/s²).
    #[serde(default = "four")]
    pub kp_attitude: f64,
    /// `k_ω` of the attitude (1/s).
    #[serde(default = "four")]
    pub kd_attitude: f64,
    /// Whether the arm's reaction and the base's bias terms are fed forward through the model.
    #[serde(default = "yes")]
    pub feed_forward: bool,
    /// `qp` or `pseudo-inverse`.
    #[serde(default)]
    pub allocation: AllocationSpec,
}

fn four() -> f64 {
    4.0
}

fn yes() -> bool {
    true
}

impl Default for StationSpec {
    fn default() -> Self {
        Self {
            hold_position: None,
            hold_orientation: None,
            kp_position: four(),
            kd_position: four(),
            kp_attitude: four(),
            kd_attitude: four(),
            feed_forward: true,
            allocation: AllocationSpec::Qp,
        }
    }
}
