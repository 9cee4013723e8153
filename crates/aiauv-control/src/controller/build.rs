//! Building a [`Controller`] from its [`ControllerConfig`]: every size and setting checked, the
//! model of (41) built with the estimates, the parts (filter, station-keeping, tip task,
//! potential field, MPC) and the buffers sized once.

use super::inputs::Workspace;
use super::telemetry::LastCall;
use super::xi_step::{XiIntegrator, XiStep};
use super::{Controller, ControllerConfig, Description, Stage, UpdateStatus, VehicleModel};
use crate::ControlError;
use crate::filter::{FilterConfig, SafetyFilter};
use crate::margins::{MarginLayout, MarginValues};
use crate::station::{StationConfig, StationKeeping};
use crate::tip::TipTask;
use aiauv_model::{Dynamics, FeedbackLinearisation};
use h2hinf::GameController;

/// `expected == found`, or the error naming `what`.
fn same_length(what: &'static str, expected: usize, found: usize) -> Result<(), ControlError> {
    if expected == found {
        Ok(())
    } else {
        Err(ControlError::WrongLength {
            what,
            expected,
            found,
        })
    }
}

/// The sizes and settings of `c` for `n` joints, before anything is built.
fn check_settings(c: &ControllerConfig, n: usize) -> Result<(), ControlError> {
    same_length("xi0", 2 * n, c.xi0.len())?;
    same_length("weights (joints)", n, c.weights.q_d.len())?;
    c.reference.validate(n)?;
    if let XiIntegrator::Adaptive { tol, .. } = c.xi_integrator
        && !(tol > 0.0 && tol.is_finite())
    {
        return Err(ControlError::BadSetting {
            field: "xi_integrator.tol",
            value: tol,
            valid: "a finite tolerance > 0",
        });
    }
    if c.xi_integrator.substeps() == 0 {
        return Err(ControlError::BadSetting {
            field: "xi_integrator.substeps",
            value: 0.0,
            valid: "at least one step per period",
        });
    }
    if !(c.dt > 0.0 && c.dt.is_finite()) {
        return Err(ControlError::BadSetting {
            field: "dt",
            value: c.dt,
            valid: "the call period must be a finite number of seconds > 0",
        });
    }
    Ok(())
}

impl Stage {
    /// (41) with the estimates of `vehicle`, or the double integrator without one.
    fn new(vehicle: Option<VehicleModel>, n: usize) -> Result<Self, ControlError> {
        let Some(v) = vehicle else {
            return Ok(Stage::Acceleration);
        };
        same_length("vehicle joints", n, v.vehicle.joints())?;
        let m = v.vehicle.thrusters.len();
        let thrust = if v.thrust.is_empty() {
            vec![0.0; m]
        } else {
            v.thrust
        };
        same_length("thrust", m, thrust.len())?;
        let model = Dynamics::with_scales(v.vehicle, v.inertia_estimate, v.drag_estimate)?;
        let fl = FeedbackLinearisation::new(&model);
        Ok(Stage::Torque {
            zeta: vec![0.0; model.dof()],
            model: Box::new(model),
            fl,
            thrust,
        })
    }

    /// Thrusters of the vehicle model (0 on a double integrator).
    fn thrusters(&self) -> usize {
        match self {
            Stage::Torque { model, .. } => model.vehicle().thrusters.len(),
            Stage::Acceleration => 0,
        }
    }

    /// The nominal thruster forces (empty on a double integrator).
    fn thrust(&self) -> Vec<f64> {
        match self {
            Stage::Torque { thrust, .. } => thrust.clone(),
            Stage::Acceleration => Vec::new(),
        }
    }
}

/// The filter's thruster inputs, if any, name one force bound per thruster of the vehicle.
fn check_filter_thrusters(
    filter: Option<&FilterConfig>,
    stage: &Stage,
) -> Result<(), ControlError> {
    if let Some(t) = filter.and_then(|f| f.thrusters.as_ref()) {
        let m = stage.thrusters();
        if m == 0 || t.max_force.len() != m {
            return Err(ControlError::WrongLength {
                what: "filter thrusters (max_force, one per thruster of the vehicle)",
                expected: m,
                found: t.max_force.len(),
            });
        }
    }
    Ok(())
}

/// Station-keeping, which needs a vehicle model with thrusters.
fn station(
    config: Option<StationConfig>,
    stage: &Stage,
) -> Result<Option<StationKeeping>, ControlError> {
    match (config, stage) {
        (None, _) => Ok(None),
        (Some(sc), Stage::Torque { model, .. }) => Ok(Some(StationKeeping::new(
            sc,
            model.vehicle().thrusters.len(),
            model.dof(),
        )?)),
        (Some(_), Stage::Acceleration) => Err(ControlError::WrongLength {
            what: "station-keeping thrusters (a vehicle model with thrusters is needed)",
            expected: 1,
            found: 0,
        }),
    }
}

impl Controller {
    /// Builds the component.
    ///
    /// # Errors
    /// [`ControlError`] for sizes that do not match, a `dt` that is not positive, a malformed
    /// reference, or a vehicle the model refuses.
    pub fn new(c: ControllerConfig, obstacle_names: &[String]) -> Result<Self, ControlError> {
        let n = c.design.n();
        check_settings(&c, n)?;
        let stage = Stage::new(c.vehicle, n)?;
        check_filter_thrusters(c.filter.as_ref(), &stage)?;
        let station = station(c.station, &stage)?;
        let tip = c
            .tip
            .map(|t| TipTask::new(t, &c.weights.model.chain))
            .transpose()?;
        let filter = c.filter.map(|f| SafetyFilter::new(f, &c.weights));
        let layout = MarginLayout::new(&c.weights, obstacle_names);
        let margins = MarginValues::new(&c.weights);
        let ws = Workspace::new(n, &stage, filter.as_ref(), &c.weights);
        let potential = c
            .potential
            .map(|p| crate::potential::PotentialField::new(p, &c.weights))
            .transpose()?;
        let mpc = c
            .mpc
            .map(|p| crate::mpc::Mpc::new(p, &c.weights))
            .transpose()?;
        let game = GameController::new(c.design, c.weights)?;
        let zeros = vec![0.0; n];
        Ok(Self {
            desc: Description {
                reference: c.reference,
                dt: c.dt,
                inject: c.inject_worst_case,
                n,
                fallback: c.fallback,
                layout,
            },
            game,
            filter,
            station,
            tip,
            potential,
            mpc,
            xi_step: XiStep::new(c.xi_integrator, 2 * n, c.dt),
            t_update: f64::NEG_INFINITY,
            mpc_failures: 0,
            last: LastCall {
                t: 0.0,
                status: UpdateStatus::Nominal,
                xi_eval: c.xi0.clone(),
                u_star: zeros.clone(),
                w_star: zeros.clone(),
                xi_dot: vec![0.0; 2 * n],
                x: vec![0.0; 2 * n],
                q_d: zeros.clone(),
                qd_d: zeros.clone(),
                qdd_d: zeros.clone(),
                repulsion: zeros.clone(),
                mpc_change: zeros.clone(),
                u_applied: zeros.clone(),
                offset: zeros.clone(),
                v: zeros.clone(),
                quat: [1.0, 0.0, 0.0, 0.0],
                thrust_cmd: stage.thrust(),
                command: zeros,
                margins,
            },
            stage,
            xi: c.xi0,
            ws,
        })
    }
}
