//! `[goal]`: where the arm starts and where it goes.

use super::{PerJoint, zero};
use serde::{Deserialize, Serialize};

/// Initial state and setpoint or trajectory (absolute joint angles, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// `q(0)`.
    pub q_initial: Vec<f64>,
    /// `q̇(0)`.
    pub qdot_initial: PerJoint,
    /// `q_d`: the setpoint, or the centre of a `sinusoid` trajectory.
    pub q_desired: Vec<f64>,
    /// A joint trajectory `q_d(t)` to track instead of the setpoint (none: the paper's setpoint).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<TrajectorySpec>,
}

/// A joint trajectory `q_d(t)` (tracking; the paper's future work).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum TrajectorySpec {
    /// Rest-to-rest minimum-jerk segments through `points` (rad) reached at `times` (s); held at
    /// the first point before the first time and at the last after the last.
    Waypoints {
        /// Strictly increasing times (s).
        times: Vec<f64>,
        /// One configuration per time (rad).
        points: Vec<Vec<f64>>,
    },
    /// `q_d(t) = q_desired + amplitude ∘ sin(2π t / period + phase)`.
    Sinusoid {
        /// Amplitude (rad): one for every joint, or per joint.
        amplitude: PerJoint,
        /// Period (s).
        period: f64,
        /// Phase (rad): one for every joint, or per joint.
        #[serde(default = "zero")]
        phase: PerJoint,
    },
}
