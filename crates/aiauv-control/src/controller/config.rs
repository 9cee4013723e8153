//! What a [`Controller`] is built from and what it is given at each call.

use super::XiIntegrator;
use crate::filter::FilterConfig;
use crate::station::StationConfig;
use crate::tip::TipTaskConfig;
use crate::{BarrierWeights, Reference};
use aiauv_model::Vehicle;
use aiauv_model::geometry::Shape;
use h2hinf::Design;
use nalgebra::Vector3;

#[cfg(doc)]
use super::Controller;

/// What the controller knows of the vehicle: the estimates of (41) and the thruster forces.
#[derive(Debug, Clone, PartialEq)]
pub struct VehicleModel {
    /// The vehicle (links, hydrodynamics, thrusters).
    pub vehicle: Vehicle,
    /// `s_M` of `M̂ = s_M M` (hence `Ĉ = s_M C`).
    pub inertia_estimate: f64,
    /// `s_D` of `D̂ = s_D D`.
    pub drag_estimate: f64,
    /// Thruster forces (N), one per thruster, held constant (empty: none).
    pub thrust: Vec<f64>,
}

/// Everything the controller is built from.
#[derive(Debug, Clone)]
pub struct ControllerConfig {
    /// Design constants of the game (γ, b1, b2, κ, R1, R2).
    pub design: Design,
    /// Performance weights (46) with their barriers.
    pub weights: BarrierWeights,
    /// The joint reference.
    pub reference: Reference,
    /// The vehicle model for the feedback linearisation (41); `None`: the joints are double
    /// integrators (13) and the command is the joint acceleration.
    pub vehicle: Option<VehicleModel>,
    /// Call period `dt` (s) of [`Controller::update`].
    pub dt: f64,
    /// ξ(0).
    pub xi0: Vec<f64>,
    /// Adds the game's worst-case disturbance `w*` to the virtual input (the paper's case 1, a
    /// simulation study; never on a vehicle).
    pub inject_worst_case: bool,
    /// How `update` advances ξ.
    pub xi_integrator: XiIntegrator,
    /// The safety filter between `u*` and (41), if any.
    pub filter: Option<FilterConfig>,
    /// Station-keeping of the base: its allocated thrust replaces the constant
    /// [`VehicleModel::thrust`] as the nominal thrust of every call (AIAUV with thrusters;
    /// `None`: the constant thrust).
    pub station: Option<StationConfig>,
    /// A tip task: the joint reference from the inverse kinematics of a tip path instead of
    /// `reference` (`None`: `reference`).
    pub tip: Option<TipTaskConfig>,
    /// What [`Controller::update`] does when the game cannot be evaluated (ξ on a pole of the
    /// weights, a non-finite ξ) or the ξ step runs out of substeps: `None`, return the error
    /// (no command); `Some`, always return a command ([`UpdateStatus`]).
    pub fallback: Option<Fallback>,
    /// An artificial potential field ([`crate::potential`]): its repulsive command added to
    /// `u*` before the filter (`None`: none).
    pub potential: Option<crate::potential::PotentialConfig>,
    /// A model-predictive controller with obstacle constraints ([`crate::mpc`]): its first
    /// input change added to `u*` before the filter (`None`: none).
    pub mpc: Option<crate::mpc::MpcConfig>,
}

/// A command in every call: when the game fails, the braking nominal `u = −k q̇` (joint rates
/// brought to rest at the rate `k`), through the safety filter if there is one and (41); when
/// the ξ step runs out of substeps, ξ advanced as far as it got.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fallback {
    /// `k` (1/s) of the braking nominal.
    pub damping: f64,
}

impl Default for Fallback {
    /// `k` = 2 1/s.
    fn default() -> Self {
        Self { damping: 2.0 }
    }
}

/// How the last [`Controller::update`] went (with [`ControllerConfig::fallback`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum UpdateStatus {
    /// The game's command; ξ advanced over the whole period.
    #[default]
    Nominal,
    /// The game's command; the ξ step ran out of substeps and ξ advanced over `reached` s of
    /// the period only.
    XiTruncated {
        /// Seconds of the period ξ advanced (< `dt`).
        reached: f64,
    },
    /// The game could not give a command (or ξ could not be advanced): the braking nominal was
    /// filtered and applied, ξ held where it was.
    Fallback {
        /// What failed, the game's evaluation or the ξ step.
        in_xi_step: bool,
    },
}

/// An obstacle as a sensor gives it at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObstacleState {
    /// Its shape, in the world, now.
    pub shape: Shape,
    /// Its velocity (m/s), now.
    pub velocity: Vector3<f64>,
    /// A bound `δ̄` (m/s) on the error of `velocity`: the safety filter's obstacle rows hold
    /// for every true velocity within `δ̄` of it in the turning term of `ḧ` (the tangential part
    /// of the error; `margins/obstacle.rs`). The normal part, which lowers `ḣ`, is the shape's to
    /// cover (a tracked obstacle's radius grows by `T_v δ̄`). 0: the velocity is exact.
    pub velocity_error: f64,
}

/// What the vehicle measures at one instant.
#[derive(Debug, Clone, Copy)]
pub struct Measurement<'a> {
    /// Joint angles (rad).
    pub q: &'a [f64],
    /// Joint rates (rad/s).
    pub qdot: &'a [f64],
    /// Base position in the world (m).
    pub base_position: [f64; 3],
    /// Base attitude, unit quaternion `[w, x, y, z]` (normalised here).
    pub base_orientation: [f64; 4],
    /// Base twist `(v, ω)` in base coordinates at the base origin (m/s, rad/s).
    pub base_twist: [f64; 6],
    /// Every obstacle of the weights, in their order.
    pub obstacles: &'a [ObstacleState],
}

impl<'a> Measurement<'a> {
    /// Joints only (a fixed or level base at the origin, at rest, no obstacles).
    pub fn joints(q: &'a [f64], qdot: &'a [f64]) -> Self {
        Self {
            q,
            qdot,
            base_position: [0.0; 3],
            base_orientation: [1.0, 0.0, 0.0, 0.0],
            base_twist: [0.0; 6],
            obstacles: &[],
        }
    }
}
