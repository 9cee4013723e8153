//! What the last call computed, read back: the command and its parts, ξ, the reference, the
//! certificate and the barrier margins, and the component's parts.

use super::{Controller, Stage, UpdateStatus};
use crate::filter::SafetyFilter;
use crate::margins::{MarginLayout, MarginValues};
use crate::station::StationKeeping;
use crate::tip::TipTask;
use crate::{BarrierWeights, ControlError, Reference};
use h2hinf::{Certificate, GameController};

/// What the controller's calls computed last ([`Controller::update`], [`Controller::evaluate`],
/// [`Controller::evaluate_game`]; the margins by [`Controller::margins`]), read back by the
/// accessors below.
#[derive(Debug, Clone)]
pub(super) struct LastCall {
    pub(super) t: f64,
    pub(super) status: UpdateStatus,
    pub(super) xi_eval: Vec<f64>,
    /// The game's evaluation at `(x, ξ_eval)`: `u*`, `w*`, `ξ̇`.
    pub(super) u_star: Vec<f64>,
    pub(super) w_star: Vec<f64>,
    pub(super) xi_dot: Vec<f64>,
    pub(super) x: Vec<f64>,
    pub(super) q_d: Vec<f64>,
    pub(super) qd_d: Vec<f64>,
    pub(super) qdd_d: Vec<f64>,
    /// The potential field's `u_rep` and the MPC's first input change `δ_0`.
    pub(super) repulsion: Vec<f64>,
    pub(super) mpc_change: Vec<f64>,
    pub(super) u_applied: Vec<f64>,
    /// `w*` (where injected) + `q̈_d`: what (41) adds to the applied input.
    pub(super) offset: Vec<f64>,
    pub(super) v: Vec<f64>,
    pub(super) quat: [f64; 4],
    /// The thruster forces of the command (N): the nominal ones, plus the filter's `δ` when the
    /// thrusters are its inputs.
    pub(super) thrust_cmd: Vec<f64>,
    pub(super) command: Vec<f64>,
    pub(super) margins: MarginValues,
}

impl Controller {
    /// The thruster forces of the last command (N, one per thruster; empty on a double
    /// integrator): the nominal ones, or with [`crate::filter::ThrusterInputs`] those the filter
    /// chose. The torques of the command are those of (41) under these forces.
    pub fn thrust(&self) -> &[f64] {
        &self.last.thrust_cmd
    }

    /// The command of the last call (N·m, or rad/s² for a double integrator).
    pub fn command(&self) -> &[f64] {
        &self.last.command
    }

    /// The potential field's repulsive command `u_rep` of the last call (zeros without one).
    pub fn repulsion(&self) -> &[f64] {
        &self.last.repulsion
    }

    /// The MPC's first input change `δ_0` of the last call (zeros without one).
    pub fn mpc_change(&self) -> &[f64] {
        &self.last.mpc_change
    }

    /// Calls whose MPC program had no solution (the command was then `u*` plus any field).
    pub fn mpc_failures(&self) -> u64 {
        self.mpc_failures
    }

    /// What the MPC did in the last call (`None` without one).
    pub fn mpc_report(&self) -> Option<crate::mpc::MpcReport> {
        self.mpc.as_ref().map(crate::mpc::Mpc::report)
    }

    /// The game's `u*` of the last call (12).
    pub fn u_star(&self) -> &[f64] {
        &self.last.u_star
    }

    /// The game's worst-case disturbance `w*` of the last call (12).
    pub fn w_star(&self) -> &[f64] {
        &self.last.w_star
    }

    /// The input applied: `u*` filtered by the safety filter (`u*` itself without one).
    pub fn u_applied(&self) -> &[f64] {
        &self.last.u_applied
    }

    /// The safety filter, if any (its report, rows and multipliers of the last call).
    pub fn filter(&self) -> Option<&SafetyFilter> {
        self.filter.as_ref()
    }

    /// The safety filter, to set how it solves ([`SafetyFilter::set_screening`],
    /// [`SafetyFilter::set_warm_start`]).
    pub fn filter_mut(&mut self) -> Option<&mut SafetyFilter> {
        self.filter.as_mut()
    }

    /// The virtual input `v = u (+ w*) + q̈_d` of the last call (`u` the applied input).
    pub fn virtual_input(&self) -> &[f64] {
        &self.last.v
    }

    /// `ξ̇` (11) of the last call.
    pub fn xi_dot(&self) -> &[f64] {
        &self.last.xi_dot
    }

    /// The controller's ξ (after the last [`Controller::update`]).
    pub fn xi(&self) -> &[f64] {
        &self.xi
    }

    /// Replaces the controller's ξ (a reset).
    ///
    /// # Errors
    /// [`ControlError::WrongLength`] unless `xi` has 2n entries.
    pub fn set_xi(&mut self, xi: &[f64]) -> Result<(), ControlError> {
        self.check_xi_len(xi)?;
        self.xi.copy_from_slice(xi);
        self.t_update = f64::NEG_INFINITY;
        Ok(())
    }

    /// The ξ at which the last call was evaluated.
    pub fn xi_evaluated(&self) -> &[f64] {
        &self.last.xi_eval
    }

    /// The error state `x = [q - q_d; q̇ - q̇_d]` of the last call.
    pub fn error_state(&self) -> &[f64] {
        &self.last.x
    }

    /// The reference `q_d` of the last call.
    pub fn q_desired(&self) -> &[f64] {
        &self.last.q_d
    }

    /// The reference `q̇_d` of the last call.
    pub fn qd_desired(&self) -> &[f64] {
        &self.last.qd_d
    }

    /// The reference `q̈_d` of the last call.
    pub fn qdd_desired(&self) -> &[f64] {
        &self.last.qdd_d
    }

    /// Station-keeping, if configured (its wrench, pose error and allocation of the last call).
    pub fn station(&self) -> Option<&StationKeeping> {
        self.station.as_ref()
    }

    /// The tip task, if configured (its target and inverse-kinematics residual of the last call).
    pub fn tip_task(&self) -> Option<&TipTask> {
        self.tip.as_ref()
    }

    /// Time of the last call.
    pub fn time(&self) -> f64 {
        self.last.t
    }

    /// The call period `dt` (s).
    pub fn dt(&self) -> f64 {
        self.desc.dt
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.desc.n
    }

    /// The HJI certificate (10) at the state and ξ of the last call. Allocates nothing.
    ///
    /// # Errors
    /// As [`GameController::certify`].
    pub fn certificate(&mut self) -> Result<Certificate, ControlError> {
        Ok(self.game.certify(&self.last.x, &self.last.xi_eval)?)
    }

    /// The barrier margins at the measured configuration of the last call. Allocates nothing.
    /// After [`Controller::certificate`] at that call the kinematics of the certificate's weights
    /// at x are reused.
    pub fn margins(&mut self) -> &MarginValues {
        let n = self.desc.n;
        self.last.margins.compute_reusing(
            self.game.weights(),
            &self.last.x[..n],
            self.game.cache_at_x(),
        );
        &self.last.margins
    }

    /// The margins of the last [`Controller::margins`].
    pub fn last_margins(&self) -> &MarginValues {
        &self.last.margins
    }

    /// Which margins there are.
    pub fn margin_layout(&self) -> &MarginLayout {
        &self.desc.layout
    }

    /// The game controller (design, weights, P̄).
    pub fn game(&self) -> &GameController<BarrierWeights> {
        &self.game
    }

    /// The weights.
    pub fn weights(&self) -> &BarrierWeights {
        self.game.weights()
    }

    /// The joint reference.
    pub fn reference(&self) -> &Reference {
        &self.desc.reference
    }

    /// Whether the command is a torque through (41) (else a joint acceleration).
    pub fn drives_torques(&self) -> bool {
        matches!(self.stage, Stage::Torque { .. })
    }
}
