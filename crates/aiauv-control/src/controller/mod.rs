//! The controller component: measurements in, joint torques out, at a fixed rate.
//!
//! What it is built from and given at each call is in `config`, the construction in `build`, the
//! measurement taken in (its checks, the reference, the error state) in `measure`, the ξ step in
//! `xi_step`, the inputs ahead of (41) (station-keeping, the MPC, the safety filter) in `inputs`,
//! and what the last call computed, read back, in `telemetry`. This file holds the component and
//! one call: the law and the command, with the fallback when the game fails.

mod build;
mod config;
mod inputs;
mod measure;
mod telemetry;
mod xi_step;

pub use config::{
    ControllerConfig, Fallback, Measurement, ObstacleState, UpdateStatus, VehicleModel,
};
pub use xi_step::XiIntegrator;

use crate::filter::SafetyFilter;
use crate::margins::MarginLayout;
use crate::station::StationKeeping;
use crate::tip::TipTask;
use crate::{BarrierWeights, ControlError, Reference};
use aiauv_model::{Dynamics, FeedbackLinearisation};
use h2hinf::GameController;
use inputs::Workspace;
use telemetry::LastCall;
use xi_step::XiStep;

/// The last stage: torques through (41), or accelerations for a double integrator.
#[derive(Debug, Clone)]
enum Stage {
    Acceleration,
    Torque {
        model: Box<Dynamics>,
        fl: FeedbackLinearisation,
        thrust: Vec<f64>,
        zeta: Vec<f64>,
    },
}

/// The mixed H2/H∞ controller of the paper as a component a vehicle runs.
///
/// At every call of [`Controller::update`] (period `dt`): the reference `q_d(t)`, `q̇_d`, `q̈_d`;
/// the error state `x = [q - q_d; q̇ - q̇_d]`; the weights' world context (time, measured base
/// pose, obstacles now); the game's `u*`, `w*` (12) and `ξ̇` (11) at `(x, ξ)`; the virtual input
/// `v = u* + q̈_d`; the joint torques (41) with the estimates. Then ξ advances over `dt` by the
/// configured [`XiIntegrator`] on `ξ̇ = f(x_k, ξ)`, the measurement held (zero-order hold on `x`);
/// the continuous simulation integrates (11) with the plant instead ([`Controller::evaluate`]).
///
/// `update` allocates nothing and never panics on a measurement: a wrong length or a
/// non-finite value is a [`ControlError`].
#[derive(Debug, Clone)]
pub struct Controller {
    /// What it was built with and never changes.
    desc: Description,
    // Its parts, each built once with its settings and holding its own buffers: the game (its
    // weights carry the world context of the call), the last stage, and the safety filter,
    // station-keeping, the tip task, the potential field and the MPC, if any (see
    // [`ControllerConfig`]).
    game: GameController<BarrierWeights>,
    stage: Stage,
    filter: Option<SafetyFilter>,
    station: Option<StationKeeping>,
    tip: Option<TipTask>,
    potential: Option<crate::potential::PotentialField>,
    mpc: Option<crate::mpc::Mpc>,
    // State carried from call to call.
    xi: Vec<f64>,
    xi_step: XiStep,
    /// Time of the last [`Controller::update`] (−∞ before the first and after a reset).
    t_update: f64,
    mpc_failures: u64,
    /// What the last call computed (read back in `telemetry`).
    last: LastCall,
    /// The buffers of the inputs' models (the base's response, the torque map, the model error).
    ws: Workspace,
}

/// What a [`Controller`] was built with and never changes.
#[derive(Debug, Clone)]
struct Description {
    /// The reference `q_d(t)`.
    reference: Reference,
    /// The call period (s).
    dt: f64,
    /// Whether `w*` is injected into the applied input (case 1).
    inject: bool,
    /// Joints.
    n: usize,
    /// What a call does when the game fails.
    fallback: Option<Fallback>,
    /// The margins of the weights.
    layout: MarginLayout,
}

impl Controller {
    /// One control period: the command for the measurement `m` at time `t` (joint torques in
    /// N·m through (41), or joint accelerations for a double integrator), then ξ advanced by
    /// `dt` ([`XiIntegrator`]). Allocates nothing.
    ///
    /// # Errors
    /// [`ControlError`] on a measurement of the wrong size or with a non-finite value, a time
    /// that is not finite or before the last update's ([`ControlError::BadTime`]; [`Controller::set_xi`]
    /// resets it), when the game refuses (ξ, or a stage of its step, on a pole of the weights),
    /// when the model's mass matrix is not positive definite, or when ξ becomes non-finite. ξ is
    /// left unchanged then.
    pub fn update(&mut self, t: f64, m: &Measurement<'_>) -> Result<&[f64], ControlError> {
        // A control period starts where the last one did or later (ξ is advanced in time).
        if !(t >= self.t_update) {
            return Err(ControlError::BadTime {
                time: t,
                previous: self.t_update,
            });
        }
        self.last.xi_eval.copy_from_slice(&self.xi);
        self.last.status = UpdateStatus::Nominal;
        self.xi_step.tried = 0;
        // The observer's sample of the period that ends here (before this call's command).
        if self.filter.as_ref().is_some_and(|f| f.observer().is_some()) {
            self.check(m)?;
            if let Some(f) = &mut self.filter {
                f.sample(t, &m.base_twist, m.qdot);
            }
        }
        let Some(fallback) = self.desc.fallback else {
            self.law(t, m)?;
            self.advance_xi(t)?;
            self.t_update = t;
            return Ok(&self.last.command);
        };
        match self.law(t, m) {
            Ok(()) => {}
            Err(e) if recoverable(&e) => {
                self.braking_law(t, m, fallback)?;
                self.last.status = UpdateStatus::Fallback { in_xi_step: false };
                self.t_update = t;
                return Ok(&self.last.command);
            }
            Err(e) => return Err(e),
        }
        match self.advance_xi(t) {
            Ok(()) => {}
            Err(ControlError::XiStepBudget { reached, .. }) => {
                // ξ keeps what the budget reached (the step left it in xi_new).
                if self.xi_step.xi_new.iter().all(|v| v.is_finite()) {
                    self.xi.copy_from_slice(&self.xi_step.xi_new);
                }
                self.last.status = UpdateStatus::XiTruncated { reached };
            }
            Err(e) if recoverable(&e) => {
                // The command of the game stands; ξ is held.
                self.last.status = UpdateStatus::Fallback { in_xi_step: true };
            }
            Err(e) => return Err(e),
        }
        self.t_update = t;
        Ok(&self.last.command)
    }

    /// How the last [`Controller::update`] went.
    pub fn status(&self) -> UpdateStatus {
        self.last.status
    }

    /// ξ substeps the last [`Controller::update`] tried (accepted and rejected; 0 when it did
    /// not advance ξ): the ξ step's share of the call's work.
    pub fn xi_substeps(&self) -> usize {
        self.xi_step.tried
    }

    /// The braking nominal `u = −k q̇` in place of `u*` (`w* = 0`, `ξ̇ = 0`), then the filter
    /// and (41) as in [`Controller::law`].
    fn braking_law(
        &mut self,
        t: f64,
        m: &Measurement<'_>,
        fallback: Fallback,
    ) -> Result<(), ControlError> {
        self.take_in(t, m)?;
        for i in 0..self.desc.n {
            self.last.u_star[i] = -fallback.damping * m.qdot[i];
        }
        self.last.w_star.fill(0.0);
        self.last.xi_dot.fill(0.0);
        self.finish(m)
    }

    /// ξ over one period with `x` held; `ξ̇` at the start is that of the last evaluation.
    fn advance_xi(&mut self, t: f64) -> Result<(), ControlError> {
        self.xi_step.advance(
            &mut self.game,
            &self.last.x,
            &mut self.xi,
            &self.last.xi_dot,
            (t, self.desc.dt),
        )
    }

    /// The control law at the measurement `m` and a given extension `ξ`, without advancing the
    /// controller's own ξ: what a continuous-time simulation integrates, with ξ in its state.
    /// Allocates nothing.
    ///
    /// # Errors
    /// As [`Controller::update`].
    pub fn evaluate(
        &mut self,
        t: f64,
        m: &Measurement<'_>,
        xi: &[f64],
    ) -> Result<&[f64], ControlError> {
        self.check_xi_len(xi)?;
        self.last.xi_eval.copy_from_slice(xi);
        self.law(t, m)?;
        Ok(&self.last.command)
    }

    /// The game alone at the measurement `m` and a given extension `ξ`: the reference, the error
    /// state, the weights' world context and the game's evaluation (what
    /// [`Controller::certificate`] and [`Controller::margins`] read), without the model, the
    /// potential field, the MPC, the station-keeping or the filter. What a recorded row of a
    /// held command needs: the command, `u*`, `w*` and the state of the filter (its warm start,
    /// the inputs a call out of its QP budget holds, the observer's prediction), of the MPC and
    /// of the station-keeping stay as the last [`Controller::update`] left them. Allocates
    /// nothing.
    ///
    /// # Errors
    /// As [`Controller::evaluate`] (the game's errors; none of the model's or the filter's).
    pub fn evaluate_game(
        &mut self,
        t: f64,
        m: &Measurement<'_>,
        xi: &[f64],
    ) -> Result<(), ControlError> {
        self.check_xi_len(xi)?;
        self.last.xi_eval.copy_from_slice(xi);
        self.take_in(t, m)?;
        self.game.evaluate(&self.last.x, &self.last.xi_eval)?;
        Ok(())
    }

    fn law(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        self.take_in(t, m)?;
        self.game.evaluate(&self.last.x, &self.last.xi_eval)?;
        self.last.u_star.copy_from_slice(self.game.u());
        self.last.w_star.copy_from_slice(self.game.w());
        self.last.xi_dot.copy_from_slice(self.game.xi_dot());
        self.finish(m)
    }

    /// From `u*`, `w*` of the call: the model at the measurement, the filter, the command (41).
    fn finish(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let n = self.desc.n;
        if let Stage::Torque { model, zeta, .. } = &mut self.stage {
            self.last.quat = aiauv_model::quaternion::normalised(&m.base_orientation);
            zeta[..6].copy_from_slice(&m.base_twist);
            zeta[6..].copy_from_slice(m.qdot);
            model.evaluate(&self.last.quat, m.q, zeta);
            model.factorize()?;
        }
        for i in 0..n {
            self.last.offset[i] = if self.desc.inject {
                self.last.w_star[i]
            } else {
                0.0
            } + self.last.qdd_d[i];
        }
        self.last.u_applied.copy_from_slice(&self.last.u_star);
        if let Some(p) = &mut self.potential {
            p.repulsion(self.game.weights(), m.q, &mut self.last.repulsion);
            for (u, r) in self.last.u_applied.iter_mut().zip(&self.last.repulsion) {
                *u += r;
            }
        }
        if self.mpc.is_some() {
            self.mpc_input(m)?;
        }
        self.station_thrust(m)?;
        if self.filter.is_some() {
            self.filter_input(m)?;
            if self.station.is_some() && self.last.u_applied != self.last.u_star {
                // The filter changed the joint acceleration the arm's reaction comes from:
                // station-keeping again for it, and the filter's rows with that nominal thrust.
                self.station_thrust(m)?;
                self.filter_input(m)?;
            }
        }
        let (u, w) = (&self.last.u_applied, &self.last.w_star);
        for i in 0..n {
            let wi = if self.desc.inject { w[i] } else { 0.0 };
            self.last.v[i] = u[i] + wi + self.last.qdd_d[i];
        }
        match &mut self.stage {
            Stage::Acceleration => self.last.command.copy_from_slice(&self.last.v),
            Stage::Torque { model, fl, .. } => fl.torques(
                model,
                &self.last.v,
                &self.last.thrust_cmd,
                &mut self.last.command,
            ),
        }
        Ok(())
    }
}

/// Whether a failure of the game or of the ξ step leaves a braking command possible.
fn recoverable(e: &ControlError) -> bool {
    matches!(
        e,
        ControlError::Game(_)
            | ControlError::XiNonFinite { .. }
            | ControlError::XiStepBudget { .. }
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixtures;

    /// The adaptive ξ step grows its substep again within a period: a trial carried in from a
    /// sliver (what rounding leaves at the end of a period, once rejections made the substeps
    /// uneven: noisy measurements do) costs a few substeps, not the whole budget. Before, the
    /// substep only ever shrank within a period, and a carried 2e-12 s would have needed 1e9
    /// of them (the "ξ too stiff" of a noisy case 2 at 500 Hz, 100 000 substeps spent, far
    /// from any pole). The result is that of a fresh controller within the tolerance.
    #[test]
    fn a_sliver_carried_into_a_period_does_not_exhaust_the_budget() {
        let (q, qdot, xi) = fixtures::near_goal();
        let m = Measurement::joints(&q, &qdot);
        let mut fresh = Controller::new(fixtures::paper_case2(2e-3), &[]).unwrap();
        fresh.set_xi(&xi).unwrap();
        fresh.update(0.0, &m).unwrap();
        let mut c = Controller::new(fixtures::paper_case2(2e-3), &[]).unwrap();
        c.set_xi(&xi).unwrap();
        c.xi_step.h = 2e-12;
        c.update(0.0, &m).unwrap();
        assert_eq!(c.status(), UpdateStatus::Nominal);
        let d = c
            .xi()
            .iter()
            .zip(fresh.xi())
            .map(|(a, b)| (a - b).abs() / (1.0 + b.abs()))
            .fold(0.0, f64::max);
        // Each of ~40 substeps meets 1e-6 relative; the fresh one takes one.
        assert!(d < 1e-6, "{d:e}");
        assert!(
            c.xi_step.h > 1e-4,
            "the trial grew back to {:e}",
            c.xi_step.h
        );
    }
}
