//! The inputs ahead of (41): station-keeping's nominal thrust, the MPC's input change and the
//! safety filter's input, with the buffers of the models they are given (the base's response
//! to the joints and thrusters, the affine torque map of (41), the model-error terms).

use super::{Controller, Measurement, Stage};
use crate::BarrierWeights;
use crate::ControlError;
use crate::filter::{BaseMotion, ErrorTerms, FilterState, SafetyFilter, TorqueMap};
use nalgebra::Vector3;

/// The buffers of the inputs' models, sized once.
#[derive(Debug, Clone)]
pub(super) struct Workspace {
    /// `S` (n × n) and `τ₀` of the affine map of (41), `τ = S v + τ₀ (+ T δ)`.
    s_map: Vec<f64>,
    tau0: Vec<f64>,
    /// `A` (6 × n): the base's acceleration per unit joint acceleration.
    acc_map: Vec<f64>,
    /// The link poses at the measured joints.
    filter_pose: aiauv_model::ChainPose,
    /// `B(q)` of the thrusters.
    thrust_matrix: Vec<f64>,
    /// `E` (6 × m) and `T` (n × m) of the filter's thruster inputs (empty without them).
    thrust_e: Vec<f64>,
    thrust_t: Vec<f64>,
    obstacle_velocity: Vec<Vector3<f64>>,
    obstacle_velocity_error: Vec<f64>,
    /// The model-error terms of the filter's rows: `M̂⁻¹Ĉζ`, `M̂⁻¹D̂ζ`, `M̂⁻¹B` (empty where the
    /// model is exact or there is no model), a dof column, and each thruster's force bound.
    error_c: Vec<f64>,
    error_d: Vec<f64>,
    error_gain: Vec<f64>,
    error_column: Vec<f64>,
    thrust_bound: Vec<f64>,
}

impl Workspace {
    /// The buffers for `n` joints, the stage, the filter (if any) and the obstacles of `weights`.
    pub(super) fn new(
        n: usize,
        stage: &Stage,
        filter: Option<&SafetyFilter>,
        weights: &BarrierWeights,
    ) -> Self {
        let (dof, m) = match stage {
            Stage::Torque { model, .. } => (model.dof(), model.vehicle().thrusters.len()),
            Stage::Acceleration => (0, 0),
        };
        let steer = filter.is_some_and(|f| f.config().thrusters.is_some());
        let (thrust_e, thrust_t) = if steer {
            (vec![0.0; 6 * m], vec![0.0; n * m])
        } else {
            (Vec::new(), Vec::new())
        };
        let (error_c, error_d, error_gain, error_column, thrust_bound) =
            error_buffers(stage, filter);
        let obstacles = weights.model.obstacles.count();
        Self {
            s_map: vec![0.0; n * n],
            tau0: vec![0.0; n],
            acc_map: vec![0.0; 6 * n],
            filter_pose: weights.model.chain.new_pose(),
            thrust_matrix: vec![0.0; dof * m],
            thrust_e,
            thrust_t,
            obstacle_velocity: vec![Vector3::zeros(); obstacles],
            obstacle_velocity_error: vec![0.0; obstacles],
            error_c,
            error_d,
            error_gain,
            error_column,
            thrust_bound,
        }
    }

    /// The obstacles' velocities of `m` and the base's acceleration bias `a_b` (zero on a double
    /// integrator), with `A` and `E` into the buffers.
    fn base_bias(
        &mut self,
        stage: &mut Stage,
        m: &Measurement<'_>,
    ) -> Result<[f64; 6], ControlError> {
        for (k, o) in m.obstacles.iter().enumerate() {
            self.obstacle_velocity[k] = o.velocity;
            self.obstacle_velocity_error[k] = o.velocity_error;
        }
        Ok(match stage {
            Stage::Torque { model, thrust, .. } => crate::filter::base_acceleration(
                model,
                thrust,
                &mut self.thrust_matrix,
                &mut self.acc_map,
                &mut self.thrust_e,
            )?,
            Stage::Acceleration => [0.0; 6],
        })
    }

    /// The affine torque map of (41) `S`, `τ₀` and, with thruster inputs, `T` (from the base's
    /// response when it was just computed, else from the model).
    fn torque_map(
        &mut self,
        stage: &mut Stage,
        n: usize,
        with_base: bool,
    ) -> Result<(), ControlError> {
        let Stage::Torque {
            model, fl, thrust, ..
        } = stage
        else {
            return Ok(());
        };
        fl.affine_map(model, thrust, &mut self.s_map, &mut self.tau0)?;
        let steer = !self.thrust_e.is_empty();
        if steer && with_base {
            // T from the base's response A and the thruster matrix, both at hand.
            crate::filter::thrust_torque_map(
                &self.thrust_matrix,
                &self.acc_map,
                n,
                &mut self.thrust_t,
            );
        } else if steer {
            fl.thrust_map(model, &mut self.thrust_t);
        }
        Ok(())
    }

    /// The model-error terms of the rows at the model's last evaluation (nothing where there are
    /// none to compute).
    fn error_terms(&mut self, stage: &mut Stage) {
        if self.error_c.is_empty() {
            return;
        }
        let Stage::Torque { model, thrust, .. } = stage else {
            return;
        };
        crate::filter::model_error_terms(
            model,
            &mut self.thrust_matrix,
            &mut self.error_c,
            &mut self.error_d,
            &mut self.error_gain,
            &mut self.error_column,
        );
        if self.thrust_e.is_empty() {
            for (b, f) in self.thrust_bound.iter_mut().zip(thrust.iter()) {
                *b = f.abs();
            }
        }
    }
}

impl Controller {
    /// Station-keeping (if configured): the nominal thrust for the joint acceleration
    /// `u_applied + q̈_d (+ w*)` that (41) imposes, replacing the stage's nominal thrust.
    pub(super) fn station_thrust(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let (Some(sk), Stage::Torque { model, thrust, .. }) = (&mut self.station, &mut self.stage)
        else {
            return Ok(());
        };
        for i in 0..self.desc.n {
            self.last.v[i] = self.last.u_applied[i] + self.last.offset[i];
        }
        sk.thrust(
            model,
            (&m.base_position, &self.last.quat),
            &m.base_twist,
            &self.last.v,
            thrust,
        )?;
        self.last.thrust_cmd.copy_from_slice(thrust);
        Ok(())
    }

    /// The MPC's first input change `δ_0`, added to `u_applied`. A program without a solution
    /// (its torque rows cannot hold, or the solver's budget ran out) leaves `u_applied` as it
    /// is, counted in [`Controller::mpc_failures`].
    pub(super) fn mpc_input(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let Some(mpc) = &mut self.mpc else {
            return Ok(());
        };
        for (v, o) in self.ws.obstacle_velocity.iter_mut().zip(m.obstacles) {
            *v = o.velocity;
        }
        let bias = match &mut self.stage {
            Stage::Torque { model, thrust, .. } => Some(crate::filter::base_acceleration(
                model,
                thrust,
                &mut self.ws.thrust_matrix,
                &mut self.ws.acc_map,
                &mut [],
            )?),
            Stage::Acceleration => None,
        };
        let torque_map = match &mut self.stage {
            Stage::Torque {
                model, fl, thrust, ..
            } if mpc.config().torque_limit.is_some() => {
                fl.affine_map(model, thrust, &mut self.ws.s_map, &mut self.ws.tau0)?;
                Some((&self.ws.s_map[..], &self.ws.tau0[..]))
            }
            _ => None,
        };
        let input = crate::mpc::MpcInput {
            q: m.q,
            qdot: m.qdot,
            u_star: &self.last.u_star,
            offset: &self.last.offset,
            base_twist: m.base_twist,
            base_acceleration: bias.map(|b| (&self.ws.acc_map[..], b)),
            obstacle_velocity: &self.ws.obstacle_velocity,
            torque_map,
        };
        let w = self.game.weights();
        match mpc.solve(w, &input) {
            Ok(d) => self.last.mpc_change.copy_from_slice(d),
            Err(_) => {
                self.last.mpc_change.fill(0.0);
                self.mpc_failures += 1;
            }
        }
        for (u, d) in self.last.u_applied.iter_mut().zip(&self.last.mpc_change) {
            *u += d;
        }
        Ok(())
    }

    /// The safety filter between `u*` and (41): `u_applied` nearest `u*` meeting every barrier
    /// row (and the torque limits, through the affine map of (41)).
    pub(super) fn filter_input(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let Some(filter) = &mut self.filter else {
            return Ok(());
        };
        let w = self.game.weights();
        w.model.chain.pose_into(m.q, &mut self.ws.filter_pose);
        let acc_bias = if w.model.obstacles.count() > 0 {
            Some(self.ws.base_bias(&mut self.stage, m)?)
        } else {
            None
        };
        let limited =
            filter.config().torque_limit.is_some() && matches!(self.stage, Stage::Torque { .. });
        if limited {
            self.ws
                .torque_map(&mut self.stage, self.desc.n, acc_bias.is_some())?;
        }
        self.ws.error_terms(&mut self.stage);
        let ws = &self.ws;
        let base = acc_bias.map(|acc_bias| BaseMotion {
            twist: m.base_twist,
            acc_map: &ws.acc_map,
            acc_bias,
            thrust_map: &ws.thrust_e,
            obstacle_velocity: &ws.obstacle_velocity,
            obstacle_velocity_error: &ws.obstacle_velocity_error,
        });
        let torques = limited.then_some(TorqueMap {
            s: &ws.s_map,
            tau0: &ws.tau0,
            thrust: &ws.thrust_t,
        });
        let error = (!ws.error_c.is_empty()).then_some(ErrorTerms {
            c: &ws.error_c,
            d: &ws.error_d,
            thrust_gain: &ws.error_gain,
            thrust_force: &ws.thrust_bound,
        });
        let nominal = match &self.stage {
            Stage::Torque { thrust, .. } => &thrust[..],
            Stage::Acceleration => &[],
        };
        let st = FilterState {
            time: self.last.t,
            q: m.q,
            qdot: m.qdot,
            offset: &self.last.offset,
            pose: &ws.filter_pose,
            base,
            thrust: nominal,
            error,
        };
        let u = filter
            .apply(w, &self.last.u_star, &st, torques)
            .map_err(ControlError::Filter)?;
        self.last.u_applied.copy_from_slice(u);
        if !ws.thrust_e.is_empty() {
            for (k, d) in filter.thrust_change().iter().enumerate() {
                self.last.thrust_cmd[k] = nominal[k] + d;
            }
        }
        Ok(())
    }
}

/// Buffers of the model-error terms: empty without a filter, a model, or any model error.
#[allow(clippy::type_complexity)]
fn error_buffers(
    stage: &Stage,
    filter: Option<&SafetyFilter>,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let (Some(f), Stage::Torque { model, thrust, .. }) = (filter, stage) else {
        return Default::default();
    };
    let unc = &f.config().uncertainty;
    if unc.is_exact() && unc.thrust == 0.0 {
        return Default::default();
    }
    let (dof, m) = (model.dof(), thrust.len());
    let gain = if unc.thrust > 0.0 {
        vec![0.0; dof * m]
    } else {
        Vec::new()
    };
    let bound = match &f.config().thrusters {
        Some(t) => t.max_force.clone(),
        None => thrust.iter().map(|v| v.abs()).collect(),
    };
    (vec![0.0; dof], vec![0.0; dof], gain, vec![0.0; dof], bound)
}
