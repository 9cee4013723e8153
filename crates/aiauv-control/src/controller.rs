//! The controller component: measurements in, joint torques out, at a fixed rate.

use crate::filter::{BaseMotion, ErrorTerms, FilterConfig, FilterState, SafetyFilter, TorqueMap};
use crate::margins::{MarginLayout, MarginValues};
use crate::station::{StationConfig, StationKeeping};
use crate::tip::{TipTask, TipTaskConfig};
use crate::{BarrierWeights, ControlError, Reference};
use aiauv_model::dynamics::quat_to_matrix;
use aiauv_model::geometry::Shape;
use aiauv_model::{Dynamics, FeedbackLinearisation, Vehicle};
use h2hinf::{Certificate, Design, GameController};
use nalgebra::Vector3;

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

/// How [`Controller::update`] advances ξ of (11) over one period `dt`, with the measurement held
/// (zero-order hold on `x`): `substeps` steps of `dt / substeps` of a Runge–Kutta method on
/// `ξ̇ = f(x_k, ξ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum XiIntegrator {
    /// Explicit Euler, `ξ ← ξ + h f(x_k, ξ)`: first order, one evaluation of the game a step.
    Euler {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Heun (explicit trapezoid): second order, two evaluations a step.
    Heun {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Classical Runge–Kutta: fourth order, four evaluations a step.
    Rk4 {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Heun with an embedded Euler error estimate and adaptive substeps within the period:
    /// accepted while `max_i |h/2 (k2 - k1)_i| / (tol (1 + |ξ_i|)) ≤ 1`, the next trial
    /// `h · clamp(0.9 / √err, 0.2, 5)` (within the period and from call to call). Near a pole of the
    /// weights ξ̇ is stiff (hundreds of rad/s at t = 0 in the paper's cases) and a fixed step
    /// carries ξ across the pole; this one shortens its steps there and takes one step a period
    /// elsewhere. `max_substeps` bounds the work of one call.
    Adaptive {
        /// Relative tolerance per step.
        tol: f64,
        /// Most substeps in one period.
        max_substeps: usize,
    },
}

impl XiIntegrator {
    fn substeps(self) -> usize {
        match self {
            Self::Euler { substeps } | Self::Heun { substeps } | Self::Rk4 { substeps } => substeps,
            Self::Adaptive { max_substeps, .. } => max_substeps,
        }
    }
}

impl Default for XiIntegrator {
    /// Adaptive Heun–Euler, tolerance 1e-6, at most 100 000 substeps a period (the first calls
    /// of the paper's cases, with ξ(0) next to the joint-limit poles, need thousands).
    fn default() -> Self {
        Self::Adaptive {
            tol: 1e-6,
            max_substeps: 100_000,
        }
    }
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
    /// of the error; module `filter::rows`). The normal part, which lowers `ḣ`, is the shape's to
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
    game: GameController<BarrierWeights>,
    reference: Reference,
    stage: Stage,
    dt: f64,
    inject: bool,
    n: usize,
    xi: Vec<f64>,
    xi_eval: Vec<f64>,
    xi_method: XiIntegrator,
    /// Telemetry of the last evaluation at `(x, ξ_eval)`: `u*`, `w*`, `ξ̇`.
    u_star: Vec<f64>,
    w_star: Vec<f64>,
    xi_dot: Vec<f64>,
    /// Stages of the ξ step.
    stages: [Vec<f64>; 4],
    xi_new: Vec<f64>,
    xi_stage: Vec<f64>,
    /// The adaptive ξ step carried from call to call.
    h_xi: f64,
    /// ξ substeps tried by the last [`Controller::update`] (accepted and rejected).
    xi_tried: usize,
    x: Vec<f64>,
    v: Vec<f64>,
    q_d: Vec<f64>,
    qd_d: Vec<f64>,
    qdd_d: Vec<f64>,
    command: Vec<f64>,
    quat: [f64; 4],
    /// The safety filter, if any, and its buffers.
    filter: Option<SafetyFilter>,
    u_applied: Vec<f64>,
    offset: Vec<f64>,
    s_map: Vec<f64>,
    tau0: Vec<f64>,
    acc_map: Vec<f64>,
    filter_pose: aiauv_model::ChainPose,
    thrust_matrix: Vec<f64>,
    /// The thruster forces of the command (N): the nominal ones, plus the filter's `δ` when the
    /// thrusters are its inputs.
    thrust_cmd: Vec<f64>,
    /// `E` (6 × m) and `T` (n × m) of the filter's thruster inputs (empty without them).
    thrust_e: Vec<f64>,
    thrust_t: Vec<f64>,
    obstacle_velocity: Vec<Vector3<f64>>,
    obstacle_velocity_error: Vec<f64>,
    fallback: Option<Fallback>,
    status: UpdateStatus,
    /// The model-error terms of the filter's rows: `M̂⁻¹Ĉζ`, `M̂⁻¹D̂ζ`, `M̂⁻¹B` (empty where the
    /// model is exact or there is no model), a dof column, and each thruster's force bound.
    error_c: Vec<f64>,
    error_d: Vec<f64>,
    error_gain: Vec<f64>,
    error_column: Vec<f64>,
    thrust_bound: Vec<f64>,
    layout: MarginLayout,
    margins: MarginValues,
    t: f64,
    /// Station-keeping and the tip task (see [`ControllerConfig::station`], [`ControllerConfig::tip`]).
    station: Option<StationKeeping>,
    tip: Option<TipTask>,
    /// Time of the last [`Controller::update`] (−∞ before the first and after a reset).
    t_update: f64,
    /// The potential field, if any, and its command `u_rep`.
    potential: Option<crate::potential::PotentialField>,
    repulsion: Vec<f64>,
    /// The MPC, if any, its first input change `δ_0` and its failed solves.
    mpc: Option<crate::mpc::Mpc>,
    mpc_change: Vec<f64>,
    mpc_failures: u64,
}

impl Controller {
    /// Builds the component.
    ///
    /// # Errors
    /// [`ControlError`] for sizes that do not match, a `dt` that is not positive, a malformed
    /// reference, or a vehicle the model refuses.
    pub fn new(c: ControllerConfig, obstacle_names: &[String]) -> Result<Self, ControlError> {
        let n = c.design.n();
        let len = |what, expected, found| {
            if expected == found {
                Ok(())
            } else {
                Err(ControlError::WrongLength {
                    what,
                    expected,
                    found,
                })
            }
        };
        len("xi0", 2 * n, c.xi0.len())?;
        len("weights (joints)", n, c.weights.q_d.len())?;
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
        let stage = match c.vehicle {
            None => Stage::Acceleration,
            Some(v) => {
                len("vehicle joints", n, v.vehicle.joints())?;
                let m = v.vehicle.thrusters.len();
                let thrust = if v.thrust.is_empty() {
                    vec![0.0; m]
                } else {
                    v.thrust
                };
                len("thrust", m, thrust.len())?;
                let model = Dynamics::with_scales(v.vehicle, v.inertia_estimate, v.drag_estimate)?;
                let fl = FeedbackLinearisation::new(&model);
                Stage::Torque {
                    zeta: vec![0.0; model.dof()],
                    model: Box::new(model),
                    fl,
                    thrust,
                }
            }
        };
        if let Some(t) = c.filter.as_ref().and_then(|f| f.thrusters.as_ref()) {
            let m = match &stage {
                Stage::Torque { model, .. } => model.vehicle().thrusters.len(),
                Stage::Acceleration => 0,
            };
            if m == 0 || t.max_force.len() != m {
                return Err(ControlError::WrongLength {
                    what: "filter thrusters (max_force, one per thruster of the vehicle)",
                    expected: m,
                    found: t.max_force.len(),
                });
            }
        }
        let station = match (c.station, &stage) {
            (None, _) => None,
            (Some(sc), Stage::Torque { model, .. }) => Some(StationKeeping::new(
                sc,
                model.vehicle().thrusters.len(),
                model.dof(),
            )?),
            (Some(_), Stage::Acceleration) => {
                return Err(ControlError::WrongLength {
                    what: "station-keeping thrusters (a vehicle model with thrusters is needed)",
                    expected: 1,
                    found: 0,
                });
            }
        };
        let tip = c
            .tip
            .map(|t| TipTask::new(t, &c.weights.chain))
            .transpose()?;
        let filter = c.filter.map(|f| SafetyFilter::new(f, &c.weights));
        let filter_pose = c.weights.chain.new_pose();
        let layout = MarginLayout::new(&c.weights, obstacle_names);
        let margins = MarginValues::new(&c.weights);
        let thrust_matrix = match &stage {
            Stage::Torque { model, .. } => vec![0.0; model.dof() * model.vehicle().thrusters.len()],
            Stage::Acceleration => Vec::new(),
        };
        let thrust_cmd = match &stage {
            Stage::Torque { thrust, .. } => thrust.clone(),
            Stage::Acceleration => Vec::new(),
        };
        let steer = filter
            .as_ref()
            .is_some_and(|f| f.config().thrusters.is_some());
        let (thrust_e, thrust_t) = if steer {
            let m = thrust_cmd.len();
            (vec![0.0; 6 * m], vec![0.0; n * m])
        } else {
            (Vec::new(), Vec::new())
        };
        let obstacle_velocity = vec![Vector3::zeros(); c.weights.obstacles.count()];
        let obstacle_velocity_error = vec![0.0; c.weights.obstacles.count()];
        let (error_c, error_d, error_gain, error_column, thrust_bound) =
            error_buffers(&stage, filter.as_ref());
        let potential = c
            .potential
            .map(|p| crate::potential::PotentialField::new(p, &c.weights))
            .transpose()?;
        let mpc = c
            .mpc
            .map(|p| crate::mpc::Mpc::new(p, &c.weights))
            .transpose()?;
        let game = GameController::new(c.design, c.weights)?;
        Ok(Self {
            potential,
            mpc,
            mpc_change: vec![0.0; n],
            mpc_failures: 0,
            repulsion: vec![0.0; n],
            game,
            reference: c.reference,
            stage,
            dt: c.dt,
            inject: c.inject_worst_case,
            n,
            xi_eval: c.xi0.clone(),
            xi_method: c.xi_integrator,
            u_star: vec![0.0; n],
            w_star: vec![0.0; n],
            xi_dot: vec![0.0; 2 * n],
            stages: std::array::from_fn(|_| vec![0.0; 2 * n]),
            xi_new: vec![0.0; 2 * n],
            xi_stage: vec![0.0; 2 * n],
            h_xi: c.dt,
            xi_tried: 0,
            xi: c.xi0,
            x: vec![0.0; 2 * n],
            v: vec![0.0; n],
            q_d: vec![0.0; n],
            qd_d: vec![0.0; n],
            qdd_d: vec![0.0; n],
            command: vec![0.0; n],
            quat: [1.0, 0.0, 0.0, 0.0],
            u_applied: vec![0.0; n],
            offset: vec![0.0; n],
            s_map: vec![0.0; n * n],
            tau0: vec![0.0; n],
            acc_map: vec![0.0; 6 * n],
            filter_pose,
            thrust_matrix,
            thrust_cmd,
            thrust_e,
            thrust_t,
            obstacle_velocity,
            obstacle_velocity_error,
            fallback: c.fallback,
            status: UpdateStatus::Nominal,
            error_c,
            error_d,
            error_gain,
            error_column,
            thrust_bound,
            layout,
            margins,
            filter,
            t: 0.0,
            station,
            tip,
            t_update: f64::NEG_INFINITY,
        })
    }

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
        self.xi_eval.copy_from_slice(&self.xi);
        self.status = UpdateStatus::Nominal;
        self.xi_tried = 0;
        // The observer's sample of the period that ends here (before this call's command).
        if self.filter.as_ref().is_some_and(|f| f.observer().is_some()) {
            self.check(m)?;
            if let Some(f) = &mut self.filter {
                f.sample(t, &m.base_twist, m.qdot);
            }
        }
        let Some(fallback) = self.fallback else {
            self.law(t, m)?;
            self.advance_xi(t)?;
            self.t_update = t;
            return Ok(&self.command);
        };
        match self.law(t, m) {
            Ok(()) => {}
            Err(e) if recoverable(&e) => {
                self.braking_law(t, m, fallback)?;
                self.status = UpdateStatus::Fallback { in_xi_step: false };
                self.t_update = t;
                return Ok(&self.command);
            }
            Err(e) => return Err(e),
        }
        match self.advance_xi(t) {
            Ok(()) => {}
            Err(ControlError::XiStepBudget { reached, .. }) => {
                // ξ keeps what the budget reached (advance_xi_adaptive left it in xi_new).
                if self.xi_new.iter().all(|v| v.is_finite()) {
                    self.xi.copy_from_slice(&self.xi_new);
                }
                self.status = UpdateStatus::XiTruncated { reached };
            }
            Err(e) if recoverable(&e) => {
                // The command of the game stands; ξ is held.
                self.status = UpdateStatus::Fallback { in_xi_step: true };
            }
            Err(e) => return Err(e),
        }
        self.t_update = t;
        Ok(&self.command)
    }

    /// How the last [`Controller::update`] went.
    pub fn status(&self) -> UpdateStatus {
        self.status
    }

    /// ξ substeps the last [`Controller::update`] tried (accepted and rejected; 0 when it did
    /// not advance ξ): the ξ step's share of the call's work.
    pub fn xi_substeps(&self) -> usize {
        self.xi_tried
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
        for i in 0..self.n {
            self.u_star[i] = -fallback.damping * m.qdot[i];
        }
        self.w_star.fill(0.0);
        self.xi_dot.fill(0.0);
        self.finish(m)
    }

    /// `ξ̇ = f(x, ξ_stage)` into `stages[k]`.
    fn stage(&mut self, k: usize) -> Result<(), ControlError> {
        self.game.evaluate(&self.x, &self.xi_stage)?;
        self.stages[k].copy_from_slice(self.game.xi_dot());
        Ok(())
    }

    /// `xi_stage = xi_new + a stages[k]`.
    fn stage_point(&mut self, k: usize, a: f64) {
        for i in 0..self.xi_new.len() {
            self.xi_stage[i] = self.xi_new[i] + a * self.stages[k][i];
        }
    }

    /// Adaptive Heun–Euler over one period (see [`XiIntegrator::Adaptive`]).
    fn advance_xi_adaptive(&mut self, t: f64, tol: f64, max: usize) -> Result<(), ControlError> {
        let d = self.xi_new.len();
        self.xi_new.copy_from_slice(&self.xi);
        self.stages[0].copy_from_slice(&self.xi_dot);
        let (mut done, mut tried) = (0.0, 0usize);
        self.xi_tried = 0;
        // The trial step: carried from the last call, grown after every accepted substep (the
        // step controller of the embedded pair), clipped to what is left of the period.
        let mut h = self.h_xi.min(self.dt);
        while done < self.dt * (1.0 - 1e-12) {
            if tried == max {
                return Err(ControlError::XiStepBudget {
                    time: t,
                    substeps: max,
                    reached: done,
                });
            }
            tried += 1;
            self.xi_tried = tried;
            let rest = self.dt - done;
            let clipped = h >= rest;
            let hs = if clipped { rest } else { h };
            self.stage_point(0, hs);
            self.stage(1)?;
            let mut err: f64 = 0.0;
            for i in 0..d {
                let e = 0.5 * hs * (self.stages[1][i] - self.stages[0][i]);
                err = err.max(e.abs() / (tol * (1.0 + self.xi_new[i].abs())));
            }
            let grow = if err > 0.0 {
                (0.9 / err.sqrt()).clamp(0.2, 5.0)
            } else {
                5.0
            };
            if !(err <= 1.0) {
                h = hs * grow.min(0.9);
                continue;
            }
            for i in 0..d {
                self.xi_new[i] += 0.5 * hs * (self.stages[0][i] + self.stages[1][i]);
            }
            done += hs;
            // A substep clipped to the period's end says nothing of the step ξ̇ allows: the
            // trial it replaced is kept (a sliver left by rounding would otherwise become the
            // next trial, and the step would never grow back within a period).
            h = if clipped { h.max(hs * grow) } else { hs * grow };
            self.h_xi = h.min(self.dt).max(self.dt * 1e-9);
            if done < self.dt * (1.0 - 1e-12) {
                self.xi_stage.copy_from_slice(&self.xi_new);
                self.stage(0)?;
            }
        }
        if let Some(index) = self.xi_new.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::XiNonFinite { index, time: t });
        }
        self.xi.copy_from_slice(&self.xi_new);
        Ok(())
    }

    /// ξ over one period with `x` held; `ξ̇` at the start is that of the last evaluation.
    fn advance_xi(&mut self, t: f64) -> Result<(), ControlError> {
        if let XiIntegrator::Adaptive { tol, max_substeps } = self.xi_method {
            return self.advance_xi_adaptive(t, tol, max_substeps);
        }
        let m = self.xi_method.substeps();
        self.xi_tried = m;
        let h = self.dt / m as f64;
        self.xi_new.copy_from_slice(&self.xi);
        for s in 0..m {
            if s == 0 {
                self.stages[0].copy_from_slice(&self.xi_dot);
            } else {
                self.xi_stage.copy_from_slice(&self.xi_new);
                self.stage(0)?;
            }
            let d = self.xi_new.len();
            match self.xi_method {
                XiIntegrator::Euler { .. } => {
                    for i in 0..d {
                        self.xi_new[i] += h * self.stages[0][i];
                    }
                }
                XiIntegrator::Heun { .. } => {
                    self.stage_point(0, h);
                    self.stage(1)?;
                    for i in 0..d {
                        self.xi_new[i] += 0.5 * h * (self.stages[0][i] + self.stages[1][i]);
                    }
                }
                XiIntegrator::Adaptive { .. } => {}
                XiIntegrator::Rk4 { .. } => {
                    self.stage_point(0, 0.5 * h);
                    self.stage(1)?;
                    self.stage_point(1, 0.5 * h);
                    self.stage(2)?;
                    self.stage_point(2, h);
                    self.stage(3)?;
                    let k = &self.stages;
                    for i in 0..d {
                        self.xi_new[i] +=
                            h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
                    }
                }
            }
        }
        if let Some(index) = self.xi_new.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::XiNonFinite { index, time: t });
        }
        self.xi.copy_from_slice(&self.xi_new);
        Ok(())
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
        self.xi_eval.copy_from_slice(xi);
        self.law(t, m)?;
        Ok(&self.command)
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
        self.xi_eval.copy_from_slice(xi);
        self.take_in(t, m)?;
        self.game.evaluate(&self.x, &self.xi_eval)?;
        Ok(())
    }

    /// Takes in a measurement without computing a command: the reference at `t`, the error state,
    /// and the weights' world context (time, base pose, obstacles) — what the barrier margins
    /// ([`Controller::margins`]) are evaluated with — and a sample of the filter's disturbance
    /// observer, if it has one (a continuous-time simulation observes at every accepted step:
    /// the observer changes between steps, never within one). Allocates nothing.
    ///
    /// # Errors
    /// [`ControlError`] on a measurement of the wrong size or with a non-finite value.
    pub fn observe(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        self.take_in(t, m)?;
        if let Some(f) = &mut self.filter {
            f.sample(t, &m.base_twist, m.qdot);
        }
        Ok(())
    }

    /// [`Controller::observe`] without the observer's sample (what every evaluation of the law
    /// starts with).
    fn take_in(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        if !t.is_finite() {
            return Err(ControlError::BadTime {
                time: t,
                previous: self.t_update,
            });
        }
        self.check(m)?;
        self.t = t;
        let n = self.n;
        match &mut self.tip {
            Some(tip) => tip.reference(
                &self.game.weights().chain,
                t,
                (&m.base_position, &m.base_orientation),
                &mut self.q_d,
                &mut self.qd_d,
                &mut self.qdd_d,
            ),
            None => self
                .reference
                .eval(t, &mut self.q_d, &mut self.qd_d, &mut self.qdd_d),
        }
        let w = self.game.weights_mut();
        w.q_d.copy_from_slice(&self.q_d);
        let ctx = &mut w.context;
        ctx.t = t;
        ctx.base_p = Vector3::from(m.base_position);
        ctx.base_r = quat_to_matrix(&m.base_orientation);
        for (s, o) in ctx.obstacles.iter_mut().zip(m.obstacles) {
            *s = o.shape;
        }
        for i in 0..n {
            self.x[i] = m.q[i] - self.q_d[i];
            self.x[n + i] = m.qdot[i] - self.qd_d[i];
        }
        Ok(())
    }

    fn law(&mut self, t: f64, m: &Measurement<'_>) -> Result<(), ControlError> {
        self.take_in(t, m)?;
        self.game.evaluate(&self.x, &self.xi_eval)?;
        self.u_star.copy_from_slice(self.game.u());
        self.w_star.copy_from_slice(self.game.w());
        self.xi_dot.copy_from_slice(self.game.xi_dot());
        self.finish(m)
    }

    /// From `u*`, `w*` of the call: the model at the measurement, the filter, the command (41).
    fn finish(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let n = self.n;
        if let Stage::Torque { model, zeta, .. } = &mut self.stage {
            self.quat = aiauv_model::quaternion::normalised(&m.base_orientation);
            zeta[..6].copy_from_slice(&m.base_twist);
            zeta[6..].copy_from_slice(m.qdot);
            model.evaluate(&self.quat, m.q, zeta);
            model.factorize()?;
        }
        for i in 0..n {
            self.offset[i] = if self.inject { self.w_star[i] } else { 0.0 } + self.qdd_d[i];
        }
        self.u_applied.copy_from_slice(&self.u_star);
        if let Some(p) = &mut self.potential {
            p.repulsion(self.game.weights(), m.q, &mut self.repulsion);
            for (u, r) in self.u_applied.iter_mut().zip(&self.repulsion) {
                *u += r;
            }
        }
        if self.mpc.is_some() {
            self.mpc_input(m)?;
        }
        self.station_thrust(m)?;
        if self.filter.is_some() {
            self.filter_input(m)?;
            if self.station.is_some() && self.u_applied != self.u_star {
                // The filter changed the joint acceleration the arm's reaction comes from:
                // station-keeping again for it, and the filter's rows with that nominal thrust.
                self.station_thrust(m)?;
                self.filter_input(m)?;
            }
        }
        let (u, w) = (&self.u_applied, &self.w_star);
        for i in 0..n {
            let wi = if self.inject { w[i] } else { 0.0 };
            self.v[i] = u[i] + wi + self.qdd_d[i];
        }
        match &mut self.stage {
            Stage::Acceleration => self.command.copy_from_slice(&self.v),
            Stage::Torque { model, fl, .. } => {
                fl.torques(model, &self.v, &self.thrust_cmd, &mut self.command)
            }
        }
        Ok(())
    }

    /// Station-keeping (if configured): the nominal thrust for the joint acceleration
    /// `u_applied + q̈_d (+ w*)` that (41) imposes, replacing the stage's nominal thrust.
    fn station_thrust(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let (Some(sk), Stage::Torque { model, thrust, .. }) = (&mut self.station, &mut self.stage)
        else {
            return Ok(());
        };
        for i in 0..self.n {
            self.v[i] = self.u_applied[i] + self.offset[i];
        }
        sk.thrust(
            model,
            (&m.base_position, &self.quat),
            &m.base_twist,
            &self.v,
            thrust,
        )?;
        self.thrust_cmd.copy_from_slice(thrust);
        Ok(())
    }

    /// The thruster forces of the last command (N, one per thruster; empty on a double
    /// integrator): the nominal ones, or with [`crate::filter::ThrusterInputs`] those the filter
    /// chose. The torques of the command are those of (41) under these forces.
    pub fn thrust(&self) -> &[f64] {
        &self.thrust_cmd
    }

    /// The MPC's first input change `δ_0`, added to `u_applied`. A program without a solution
    /// (its torque rows cannot hold, or the solver's budget ran out) leaves `u_applied` as it
    /// is, counted in [`Controller::mpc_failures`].
    fn mpc_input(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let Some(mpc) = &mut self.mpc else {
            return Ok(());
        };
        for (v, o) in self.obstacle_velocity.iter_mut().zip(m.obstacles) {
            *v = o.velocity;
        }
        let bias = match &mut self.stage {
            Stage::Torque { model, thrust, .. } => Some(crate::filter::base_acceleration(
                model,
                thrust,
                &mut self.thrust_matrix,
                &mut self.acc_map,
                &mut [],
            )?),
            Stage::Acceleration => None,
        };
        let torque_map = match &mut self.stage {
            Stage::Torque {
                model, fl, thrust, ..
            } if mpc.config().torque_limit.is_some() => {
                fl.affine_map(model, thrust, &mut self.s_map, &mut self.tau0)?;
                Some((&self.s_map[..], &self.tau0[..]))
            }
            _ => None,
        };
        let input = crate::mpc::MpcInput {
            q: m.q,
            qdot: m.qdot,
            u_star: &self.u_star,
            offset: &self.offset,
            base_twist: m.base_twist,
            base_acceleration: bias.map(|b| (&self.acc_map[..], b)),
            obstacle_velocity: &self.obstacle_velocity,
            torque_map,
        };
        let w = self.game.weights();
        match mpc.solve(w, &input) {
            Ok(d) => self.mpc_change.copy_from_slice(d),
            Err(_) => {
                self.mpc_change.fill(0.0);
                self.mpc_failures += 1;
            }
        }
        for (u, d) in self.u_applied.iter_mut().zip(&self.mpc_change) {
            *u += d;
        }
        Ok(())
    }

    /// The safety filter between `u*` and (41): `u_applied` nearest `u*` meeting every barrier
    /// row (and the torque limits, through the affine map of (41)).
    fn filter_input(&mut self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let Some(filter) = &mut self.filter else {
            return Ok(());
        };
        self.game
            .weights()
            .chain
            .pose_into(m.q, &mut self.filter_pose);
        let base = if self.game.weights().obstacles.count() > 0 {
            for (k, o) in m.obstacles.iter().enumerate() {
                self.obstacle_velocity[k] = o.velocity;
                self.obstacle_velocity_error[k] = o.velocity_error;
            }
            let acc_bias = match &mut self.stage {
                Stage::Torque { model, thrust, .. } => crate::filter::base_acceleration(
                    model,
                    thrust,
                    &mut self.thrust_matrix,
                    &mut self.acc_map,
                    &mut self.thrust_e,
                )?,
                Stage::Acceleration => [0.0; 6],
            };
            Some(BaseMotion {
                twist: m.base_twist,
                acc_map: &self.acc_map,
                acc_bias,
                thrust_map: &self.thrust_e,
                obstacle_velocity: &self.obstacle_velocity,
                obstacle_velocity_error: &self.obstacle_velocity_error,
            })
        } else {
            None
        };
        let steer = !self.thrust_e.is_empty();
        let torques = match &mut self.stage {
            Stage::Torque {
                model, fl, thrust, ..
            } if filter.config().torque_limit.is_some() => {
                fl.affine_map(model, thrust, &mut self.s_map, &mut self.tau0)?;
                if steer && base.is_some() {
                    // T from the base's response A and the thruster matrix, both at hand.
                    crate::filter::thrust_torque_map(
                        &self.thrust_matrix,
                        &self.acc_map,
                        self.n,
                        &mut self.thrust_t,
                    );
                } else if steer {
                    fl.thrust_map(model, &mut self.thrust_t);
                }
                Some(TorqueMap {
                    s: &self.s_map,
                    tau0: &self.tau0,
                    thrust: &self.thrust_t,
                })
            }
            _ => None,
        };
        if !self.error_c.is_empty()
            && let Stage::Torque { model, thrust, .. } = &mut self.stage
        {
            crate::filter::model_error_terms(
                model,
                &mut self.thrust_matrix,
                &mut self.error_c,
                &mut self.error_d,
                &mut self.error_gain,
                &mut self.error_column,
            );
            if !steer {
                for (b, f) in self.thrust_bound.iter_mut().zip(thrust.iter()) {
                    *b = f.abs();
                }
            }
        }
        let error = (!self.error_c.is_empty()).then_some(ErrorTerms {
            c: &self.error_c,
            d: &self.error_d,
            thrust_gain: &self.error_gain,
            thrust_force: &self.thrust_bound,
        });
        let nominal = match &self.stage {
            Stage::Torque { thrust, .. } => &thrust[..],
            Stage::Acceleration => &[],
        };
        let st = FilterState {
            time: self.t,
            q: m.q,
            qdot: m.qdot,
            offset: &self.offset,
            pose: &self.filter_pose,
            base,
            thrust: nominal,
            error,
        };
        let u = filter
            .apply(self.game.weights(), &self.u_star, &st, torques)
            .map_err(ControlError::Filter)?;
        self.u_applied.copy_from_slice(u);
        if steer {
            for (k, d) in filter.thrust_change().iter().enumerate() {
                self.thrust_cmd[k] = nominal[k] + d;
            }
        }
        Ok(())
    }

    fn check_xi_len(&self, xi: &[f64]) -> Result<(), ControlError> {
        if xi.len() == 2 * self.n {
            return Ok(());
        }
        Err(ControlError::WrongLength {
            what: "xi",
            expected: 2 * self.n,
            found: xi.len(),
        })
    }

    fn check(&self, m: &Measurement<'_>) -> Result<(), ControlError> {
        let n = self.n;
        let no = self.game.weights().context.obstacles.len();
        for (what, expected, found) in [
            ("q", n, m.q.len()),
            ("qdot", n, m.qdot.len()),
            ("obstacles", no, m.obstacles.len()),
        ] {
            if expected != found {
                return Err(ControlError::WrongLength {
                    what,
                    expected,
                    found,
                });
            }
        }
        let lists: [(&'static str, &[f64]); 5] = [
            ("q", m.q),
            ("qdot", m.qdot),
            ("base_position", &m.base_position),
            ("base_orientation", &m.base_orientation),
            ("base_twist", &m.base_twist),
        ];
        for (what, v) in lists {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(ControlError::NonFiniteMeasurement {
                    what,
                    index,
                    value: v[index],
                });
            }
        }
        if let Some((index, o)) = m
            .obstacles
            .iter()
            .enumerate()
            .find(|(_, o)| !(o.velocity_error >= 0.0 && o.velocity_error.is_finite()))
        {
            return Err(ControlError::BadVelocityError {
                index,
                value: o.velocity_error,
            });
        }
        let norm = aiauv_model::quaternion::norm(&m.base_orientation);
        if !(norm > 1e-6) {
            return Err(ControlError::BadQuaternion { norm });
        }
        Ok(())
    }

    /// The command of the last call (N·m, or rad/s² for a double integrator).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// The potential field's repulsive command `u_rep` of the last call (zeros without one).
    pub fn repulsion(&self) -> &[f64] {
        &self.repulsion
    }

    /// The MPC's first input change `δ_0` of the last call (zeros without one).
    pub fn mpc_change(&self) -> &[f64] {
        &self.mpc_change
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
        &self.u_star
    }

    /// The game's worst-case disturbance `w*` of the last call (12).
    pub fn w_star(&self) -> &[f64] {
        &self.w_star
    }

    /// The input applied: `u*` filtered by the safety filter (`u*` itself without one).
    pub fn u_applied(&self) -> &[f64] {
        &self.u_applied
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
        &self.v
    }

    /// `ξ̇` (11) of the last call.
    pub fn xi_dot(&self) -> &[f64] {
        &self.xi_dot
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
        &self.xi_eval
    }

    /// The error state `x = [q - q_d; q̇ - q̇_d]` of the last call.
    pub fn error_state(&self) -> &[f64] {
        &self.x
    }

    /// The reference `q_d` of the last call.
    pub fn q_desired(&self) -> &[f64] {
        &self.q_d
    }

    /// The reference `q̇_d` of the last call.
    pub fn qd_desired(&self) -> &[f64] {
        &self.qd_d
    }

    /// The reference `q̈_d` of the last call.
    pub fn qdd_desired(&self) -> &[f64] {
        &self.qdd_d
    }

    /// Station-keeping, if configured (its wrench, pose error and allocation of the last call).
    pub fn station(&self) -> Option<&StationKeeping> {
        self.station.as_ref()
    }

    /// The tip task, if configured (its target and inverse-kinematics residual of the last call).
    pub fn tip_task(&self) -> Option<&TipTask> {
        self.tip.as_ref()
    }

    /// The tip task, mutably (its warm start).
    pub fn tip_task_mut(&mut self) -> Option<&mut TipTask> {
        self.tip.as_mut()
    }

    /// Time of the last call.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The call period `dt` (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of joints.
    pub fn n(&self) -> usize {
        self.n
    }

    /// The HJI certificate (10) at the state and ξ of the last call. Allocates nothing.
    ///
    /// # Errors
    /// As [`GameController::certify`].
    pub fn certificate(&mut self) -> Result<Certificate, ControlError> {
        Ok(self.game.certify(&self.x, &self.xi_eval)?)
    }

    /// The barrier margins at the measured configuration of the last call. Allocates nothing.
    /// After [`Controller::certificate`] at that call the kinematics of the certificate's weights
    /// at x are reused.
    pub fn margins(&mut self) -> &MarginValues {
        let n = self.n;
        self.margins
            .compute_reusing(self.game.weights(), &self.x[..n], self.game.cache_at_x());
        &self.margins
    }

    /// The margins of the last [`Controller::margins`].
    pub fn last_margins(&self) -> &MarginValues {
        &self.margins
    }

    /// Which margins there are.
    pub fn margin_layout(&self) -> &MarginLayout {
        &self.layout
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
        &self.reference
    }

    /// Whether the command is a torque through (41) (else a joint acceleration).
    pub fn drives_torques(&self) -> bool {
        matches!(self.stage, Stage::Torque { .. })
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
        c.h_xi = 2e-12;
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
        assert!(c.h_xi > 1e-4, "the trial grew back to {:e}", c.h_xi);
    }
}
