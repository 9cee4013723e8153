//! `[tip]`: a task for the front end in the world, turned into the joint reference by inverse
//! kinematics.

use serde::{Deserialize, Serialize};

/// `[tip]`: the tip of the last link moved from where it starts through `waypoints` (world, m),
/// one quintic rest-to-rest segment of `segment_time` each; the joint reference from the
/// inverse kinematics at the measured base pose (replacing `goal.q_desired` as the goal, which
/// becomes the configuration the redundancy is resolved towards).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TipSpec {
    /// Points the tip passes, the last its goal (world, m).
    pub waypoints: Vec<[f64; 3]>,
    /// Duration of each segment (s).
    #[serde(default = "ten")]
    pub segment_time: f64,
    /// Tolerance (m) of the summary's time to within the goal.
    #[serde(default = "five_mm")]
    pub tolerance: f64,
    /// `λ` (m) of the damped least squares.
    #[serde(default = "damping")]
    pub damping: f64,
}

fn ten() -> f64 {
    10.0
}

fn five_mm() -> f64 {
    0.005
}

fn damping() -> f64 {
    0.05
}
