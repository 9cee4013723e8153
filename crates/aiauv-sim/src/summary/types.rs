//! The types of `summary.json`.

use crate::ode::Stats;
use crate::outcome::RunStatus;
use crate::xi::XiSearch;
use serde::Serialize;
use std::collections::BTreeMap;

/// Summary of a run (`summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// How the run ended: `completed`, `stopped` (early: see `error`) or `search-failed`.
    pub status: RunStatus,
    /// Why the run stopped early.
    pub error: Option<String>,
    /// Last time simulated.
    pub t_final: f64,
    /// `‖q̃(t_final)‖` (rad).
    pub final_error_norm: f64,
    /// `‖q̇(t_final)‖` (rad/s).
    pub final_velocity_norm: f64,
    /// First time after which ‖q̃‖ stays below 1e-2 rad.
    #[serde(rename = "settle_time_1e-2")]
    pub settle_time_1e_2: Option<f64>,
    /// First time after which ‖q̃‖ stays below 1e-3 rad.
    #[serde(rename = "settle_time_1e-3")]
    pub settle_time_1e_3: Option<f64>,
    /// Smallest clearance between link spheres (m) over the samples.
    pub min_clearance: f64,
    /// The pair of links where it occurs, e.g. `3-7`.
    pub min_clearance_pair: String,
    /// When it occurs.
    pub min_clearance_time: f64,
    /// Smallest clearance of every pair.
    pub min_clearance_per_pair: BTreeMap<String, f64>,
    /// Per obstacle: smallest clearance (m), when, and the link.
    pub obstacles: BTreeMap<String, ObstacleClearance>,
    /// Smallest clearance of the ξ configuration (m).
    pub xi_min_clearance: f64,
    /// Largest `|q_i|` (rad).
    pub max_abs_q: f64,
    /// Joint of the largest `|q_i|`.
    pub max_abs_q_joint: usize,
    /// Whether every `|q_i|` stayed within the physical limit.
    pub physical_limits_respected: bool,
    /// Smallest HJI1 (derived form of 10a).
    pub hji1_min: f64,
    /// Largest HJI2 (derived form of 10b).
    pub hji2_max: f64,
    /// Both derived inequalities at every sample.
    pub hji_held: bool,
    /// Smallest printed HJI1.
    pub hji1_printed_min: f64,
    /// Largest printed HJI2.
    pub hji2_printed_max: f64,
    /// Both printed inequalities at every sample.
    pub hji_printed_held: bool,
    /// `∫ ‖u‖² dt`.
    pub control_effort: f64,
    /// `∫ ‖w‖² dt` of the injected disturbance.
    #[serde(rename = "w_injected_energy")]
    pub disturbance_energy: f64,
    /// `∫ ‖z1‖² dt = ∫ (xᵀQ1x + ‖u‖²) dt` (trapezoid over the samples).
    pub z1_energy: f64,
    /// `∫ ‖w‖² dt` of the disturbance the double integrator sees, `w = q̈ - u*` (trapezoid).
    #[serde(rename = "w_seen_energy")]
    pub w_energy: f64,
    /// `√(∫‖z1‖² / ∫‖w‖²)`: the attenuation achieved (the game bounds it by γ where (10) holds).
    pub l2_gain_estimate: f64,
    /// The γ of the design: the bound of the L2 gain from `w` to `z1` from a zero initial state.
    pub gamma: f64,
    /// `∫ ‖x‖² dt = ∫ (‖q̃‖² + ‖q̇‖²) dt` (trapezoid).
    pub x_energy: f64,
    /// `√(∫‖x‖² / ∫‖w‖²)`: attenuation from the disturbance to the state, independent of `Q1`.
    pub state_gain_estimate: f64,
    /// Largest joint torque (N·m), on the AIAUV.
    pub max_abs_tau: Option<f64>,
    /// Largest torque of each joint (N·m), on the AIAUV.
    pub max_abs_tau_per_joint: Option<Vec<f64>>,
    /// Time (s) each joint's torque spent at its limit (`plant.torque_limit`), over the samples.
    pub torque_saturated_time: Option<Vec<f64>>,
    /// Time (s) over the samples at which the plant clipped a command beyond its limit (a joint
    /// torque or a thruster force), on the AIAUV. A command *on* its bound is not clipped.
    pub command_clipped_time: Option<f64>,
    /// Largest excess of a torque command over its limit (N·m), and of a thrust command (N), on
    /// the AIAUV (0: never clipped).
    pub max_command_excess: Option<[f64; 2]>,
    /// The surface clearance (m, ≤ 0) at the contact that stopped the run, located where the
    /// barrier's margin crossed zero; `min_clearance` and the obstacles' `min_clearance` include
    /// it. `None` when no contact stopped the run.
    pub clearance_at_contact: Option<f64>,
    /// What the safety filter did, if there is one.
    pub filter: Option<FilterSummary>,
    /// Station-keeping: the base's drift from the hold pose and the thrust used, if configured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub station: Option<StationSummary>,
    /// The tip task: its error, if configured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip: Option<TipSummary>,
    /// Final base roll, pitch, yaw (rad), on the AIAUV.
    pub final_rpy: Option<[f64; 3]>,
    /// The plant model.
    pub plant: String,
    /// ξ(0) used.
    pub xi_initial: Vec<f64>,
    /// `‖ξ(0) - ξ_0‖` (0 when ξ(0) was fixed).
    pub xi_search_distance: f64,
    /// Details of the search, if one ran.
    pub xi_search: Option<XiSearch>,
    /// Integrator and its counters.
    pub solver: SolverSummary,
    /// `continuous`, or `sampled-data` with the controller rate.
    pub loop_mode: String,
    /// Controller calls of a sampled-data run (0 for the continuous loop).
    pub controller_calls: usize,
    /// The calls of a sampled-data run whose command was not the full one: the ξ step
    /// truncated, the game's braking fall-back, the filter's held inputs (continuous loop: none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub degraded_calls: Option<crate::simulate::DegradedCalls>,
    /// What the obstacle perception did (`[perception]` runs only).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub perception: Option<PerceptionSummary>,
    /// Largest `‖q - q_d(t)‖` over the last quarter of the run (rad): the tracking error once
    /// the transient has passed (equal to the final error for a setpoint that has settled).
    pub tracking_error_late: f64,
    /// Number of samples written.
    pub samples: usize,
    /// What each sample recorded (`simulation.columns`; written only when it is `state`, whose
    /// summary leaves null what the state alone cannot give: the clearances — a located contact
    /// apart —, the inequalities (10), the energy of w and the L2 gain, the torques and the
    /// clipping).
    #[serde(skip_serializing_if = "crate::spec::is_all_columns")]
    pub columns: crate::spec::ColumnSet,
    /// Wall-clock time of the run (s), search included.
    pub wall_time_s: f64,
}

/// What the obstacle perception did over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PerceptionSummary {
    /// Detections fused by the tracker.
    pub detections: usize,
    /// (call, obstacle) pairs whose radius inflation was capped at `perception.max_inflation`
    /// (there the `k`-σ guarantee does not hold).
    pub capped: usize,
    /// The last call at which an inflation was capped (s).
    pub last_capped_time: Option<f64>,
    /// The largest inflation the covariance asked for (m).
    pub largest_inflation_wanted: f64,
    /// The largest inflation used (m).
    pub largest_inflation_used: f64,
}

/// What the safety filter did over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FilterSummary {
    /// Time (s) with at least one row active (the interval ending at each such sample).
    pub active_time_s: f64,
    /// Largest `‖u_applied − u*‖` (rad/s²).
    pub max_change: f64,
    /// When it occurred (s).
    pub max_change_time: f64,
    /// Largest slack of each class: contacts (m/s²), joint limits (rad/s²), torques (N·m).
    pub max_slack: [f64; aiauv_control::SLACK_CLASSES],
    /// Largest thruster force applied (N), when the filter steers the thrusters.
    pub max_abs_thrust: Option<f64>,
}

/// The closest approach to one obstacle.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObstacleClearance {
    /// Smallest clearance over the samples (m).
    pub min_clearance: f64,
    /// When.
    pub time: f64,
    /// Which link (1-based).
    pub link: usize,
}

/// Integrator settings and counters.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolverSummary {
    /// `dopri5` or `rk4`.
    pub method: String,
    /// Relative tolerance (dopri5).
    pub rtol: Option<f64>,
    /// Absolute tolerance (dopri5).
    pub atol: Option<f64>,
    /// Step (rk4).
    pub step: Option<f64>,
    /// Counters.
    #[serde(flatten)]
    pub stats: Stats,
}

/// The base's drift from a hold pose over a run, and the thrust used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StationSummary {
    /// `qp` or `pseudo-inverse`.
    pub allocation: String,
    /// Largest `‖p − p_h‖` (m).
    pub position_max: f64,
    /// RMS over time of `‖p − p_h‖` (m).
    pub position_rms: f64,
    /// Largest attitude error, the angle of `Q_h⁻¹ Q` (rad).
    pub attitude_max: f64,
    /// RMS over time of the attitude error (rad).
    pub attitude_rms: f64,
    /// `attitude_max` in degrees.
    pub attitude_max_deg: f64,
    /// Largest thruster force applied (N).
    pub max_abs_thrust: f64,
    /// Whether every force stayed within its thruster's `max_force`.
    pub thrust_within_limits: bool,
    /// `∫ Σ_k |f_k| dt` (N·s): the thrust used.
    pub thrust_impulse: f64,
}

/// The tip task's error over a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TipSummary {
    /// The goal (the last waypoint, world, m).
    pub goal: [f64; 3],
    /// `‖tip − goal‖` at the last sample (m).
    pub final_error: f64,
    /// RMS over time of `‖tip − target(t)‖` (m): the tracking error along the path.
    pub rms_error: f64,
    /// Largest `‖tip − target(t)‖` (m).
    pub max_error: f64,
    /// The tolerance of `time_to_tolerance` (m).
    pub tolerance: f64,
    /// First time after which `‖tip − goal‖` stays within the tolerance (s); null: never.
    pub time_to_tolerance: Option<f64>,
}
