//! The plant with the controller's command held between calls (zero-order hold):
//! state `[plant, τ (n, with a torque lag), f (m, with thruster dynamics), ∫‖u‖², ∫‖w_injected‖²]`,
//! the controller's ξ advanced by its own [`aiauv_control::Controller::update`]. With
//! `[hardware]` the controller reads the [`Sensors`] instead of the truth and its commands pass
//! the computation delay and the actuators ([`super::actuators`]).

use super::actuators::{ActuatorConfig, Command, CommandQueue, thrust_rate};
use super::perception::{Perception, PerceptionConfig};
use super::sensors::{SensorConfig, Sensors};
use super::{LoopError, Observed, RowInputs, SimPlant, record_row, squares};
use crate::World;
use crate::ode::OdeSystem;
use crate::record::{Recorder, Sample, Trajectory};
use aiauv_control::{ControlError, Controller, Measurement, ObstacleState};

/// The sensors and actuators of a sampled-data run.
#[derive(Debug, Clone, PartialEq)]
pub struct Hardware {
    /// What the controller reads.
    pub sensors: SensorConfig,
    /// What applies its commands.
    pub actuators: ActuatorConfig,
}

/// The plant under a held command, and the controller that computes it at each call.
#[derive(Debug, Clone)]
pub struct HeldLoop {
    /// The controller component.
    pub ctrl: Controller,
    /// The plant.
    pub plant: SimPlant,
    world: World,
    obstacles: Vec<ObstacleState>,
    inject: bool,
    /// The command the plant gets now (or the target of the actuator lags).
    now: Command,
    sensors: Option<Sensors>,
    perception: Option<Perception>,
    /// What the perception hands the controller (empty without it).
    seen: Vec<ObstacleState>,
    queue: Option<CommandQueue>,
    actuators: ActuatorConfig,
    /// Torque-lag states (n or 0) and thruster states (m or 0).
    n_tau: usize,
    n_thrust: usize,
    thrust0: Vec<f64>,
    xi: Vec<f64>,
    dy: Vec<f64>,
}

impl HeldLoop {
    /// The loop; `inject` says whether the controller adds `w*`.
    pub fn new(ctrl: Controller, plant: SimPlant, world: World, inject: bool) -> Self {
        let n = ctrl.n();
        let thrust0 = plant.applied_thrust().map_or(Vec::new(), <[f64]>::to_vec);
        Self {
            obstacles: world.state_buffer(),
            dy: vec![0.0; plant.dim() + 2],
            now: Command::zero(n, &thrust0),
            sensors: None,
            perception: None,
            seen: Vec::new(),
            queue: None,
            actuators: ActuatorConfig::default(),
            n_tau: 0,
            n_thrust: 0,
            thrust0,
            xi: ctrl.xi().to_vec(),
            ctrl,
            plant,
            world,
            inject,
        }
    }

    /// The loop with sensors and actuators, for a controller called every `period` s over
    /// `t_end`.
    pub fn with_hardware(mut self, hw: &Hardware, period: f64, t_end: f64) -> Self {
        let n = self.ctrl.n();
        if !hw.sensors.is_ideal() {
            self.sensors = Some(Sensors::new(hw.sensors.clone(), n, period, t_end));
        }
        let a = hw.actuators;
        if a.delay > 0.0 {
            self.queue = Some(CommandQueue::new(a.delay, period, n, &self.thrust0));
        }
        self.n_tau = if a.torque_time_constant > 0.0 { n } else { 0 };
        self.n_thrust = if a.thruster_time_constant > 0.0 {
            self.thrust0.len()
        } else {
            0
        };
        self.actuators = a;
        self.dy = vec![0.0; self.dim()];
        self
    }

    /// The loop with the obstacles detected and tracked ([`Perception`]) rather than handed
    /// over, for a controller called every `period` s.
    ///
    /// # Errors
    /// The tracker's settings.
    pub fn with_perception(
        mut self,
        cfg: &PerceptionConfig,
        period: f64,
    ) -> Result<Self, ControlError> {
        let n = self.obstacles.len();
        self.perception = Some(Perception::new(cfg.clone(), n, period)?);
        self.seen = self.obstacles.clone();
        Ok(self)
    }

    /// The perception, if the controller does not get the true obstacles.
    pub fn perception(&self) -> Option<&Perception> {
        self.perception.as_ref()
    }

    /// Where the actuator states start in the state.
    fn lag_offset(&self) -> usize {
        self.plant.dim()
    }

    /// The state at t = 0 (the torque lags at 0, the thrusters at their initial force).
    pub fn initial_state(&self, q0: &[f64], qdot0: &[f64]) -> Vec<f64> {
        let mut y = self.plant.initial(q0, qdot0);
        y.extend(std::iter::repeat_n(0.0, self.n_tau));
        y.extend_from_slice(&self.thrust0[..self.n_thrust]);
        y.extend_from_slice(&[0.0, 0.0]);
        y
    }

    /// The sensors, if the controller does not read the truth.
    pub fn sensors(&self) -> Option<&Sensors> {
        self.sensors.as_ref()
    }

    /// One controller call at `(t, y)`: the command to hold until the next call (after the
    /// computation delay, if any).
    ///
    /// # Errors
    /// What the controller refuses.
    pub fn call(&mut self, t: f64, y: &[f64]) -> Result<(), LoopError> {
        let p = self.plant.dim();
        if let Some(per) = &mut self.perception
            && !per.primed()
        {
            let base = self.plant.measure(&y[..p], &self.obstacles).base_position;
            per.prime(&self.world, base, &mut self.obstacles, &mut self.seen);
        }
        self.world.states(t, &mut self.obstacles);
        let truth = self.plant.measure(&y[..p], &self.obstacles);
        let base = truth.base_position;
        let m = match &mut self.sensors {
            Some(s) => s.read(t, &truth),
            None => truth,
        };
        let m = match &mut self.perception {
            Some(per) => {
                per.see(t, &self.obstacles, base, &mut self.seen);
                Measurement {
                    obstacles: &self.seen,
                    ..m
                }
            }
            None => m,
        };
        self.ctrl.update(t, &m)?;
        let at = t + self.actuators.delay;
        let slot = match &mut self.queue {
            Some(q) => q.push_slot(),
            None => &mut self.now,
        };
        slot.at = at;
        slot.command.copy_from_slice(self.ctrl.command());
        let f = self.ctrl.thrust();
        if f.len() == slot.thrust.len() {
            slot.thrust.copy_from_slice(f);
        }
        slot.u_star.copy_from_slice(self.ctrl.u_star());
        slot.u_applied.copy_from_slice(self.ctrl.u_applied());
        slot.report = self.ctrl.filter().map(|f| f.report());
        slot.squares = squares(&self.ctrl, self.inject);
        if self.queue.is_none() {
            self.apply_now();
        }
        self.deliver(t);
        Ok(())
    }

    /// Applies the commands in flight that are due at `t` (the last of them stays).
    pub fn deliver(&mut self, t: f64) {
        if let Some(q) = &mut self.queue {
            let mut any = false;
            while let Some(c) = q.pop_due(t) {
                self.now.copy_from(c);
                any = true;
            }
            if any {
                self.apply_now();
            }
        }
    }

    /// The thrust of the command now to the plant (held with the torques), unless the
    /// thrusters have dynamics of their own.
    fn apply_now(&mut self) {
        if self.n_thrust == 0 {
            self.plant.set_thrust(&self.now.thrust);
        }
    }
}

impl OdeSystem for HeldLoop {
    type Error = LoopError;
    fn dim(&self) -> usize {
        self.plant.dim() + self.n_tau + self.n_thrust + 2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopError> {
        let p = self.plant.dim();
        let (a, f) = (p, p + self.n_tau);
        let q = f + self.n_thrust;
        if self.n_thrust > 0 {
            self.plant.set_thrust(&y[f..q]);
            let (tau, limit) = (
                self.actuators.thruster_time_constant,
                self.actuators.thruster_rate_limit,
            );
            for k in 0..self.n_thrust {
                dy[f + k] = thrust_rate(self.now.thrust[k], y[f + k], tau, limit);
            }
        }
        let command = if self.n_tau > 0 {
            let tau = self.actuators.torque_time_constant;
            for i in 0..self.n_tau {
                dy[a + i] = (self.now.command[i] - y[a + i]) / tau;
            }
            &y[a..f]
        } else {
            &self.now.command[..]
        };
        self.plant
            .derivative_at(t, &y[..p], command, &mut dy[..p])?;
        dy[q] = self.now.squares[0];
        dy[q + 1] = self.now.squares[1];
        Ok(())
    }
}

impl Observed for HeldLoop {
    fn controller(&mut self) -> &mut Controller {
        &mut self.ctrl
    }
    fn guarded(&self) -> usize {
        self.plant.dim() + self.n_tau + self.n_thrust
    }
    fn component_name(&self, i: usize) -> String {
        let p = self.lag_offset();
        let f = p + self.n_tau;
        let q = f + self.n_thrust;
        match i {
            i if i < p => self.plant.component_name(i),
            i if i < f => format!("applied torque {}", i - p + 1),
            i if i < q => format!("thrust {}", i - f + 1),
            i if i == q => "control effort".into(),
            _ => "disturbance energy".into(),
        }
    }
    fn observe<'a>(&'a mut self, t: f64, y: &'a [f64]) -> Result<&'a [f64], LoopError> {
        let p = self.plant.dim();
        self.world.states(t, &mut self.obstacles);
        let m = self.plant.measure(&y[..p], &self.obstacles);
        self.ctrl.observe(t, &m)?;
        Ok(self.ctrl.xi())
    }
    fn quadratures(&self, y: &[f64]) -> [f64; 2] {
        let q = self.guarded();
        [y[q], y[q + 1]]
    }
    /// The row shows the state at `t`, the u* and torques held since the last call, and the
    /// certificate and margins at the state and the controller's ξ now.
    fn clipping(&self) -> super::Clipping {
        self.plant.clipping()
    }
    fn record(&mut self, rec: &mut Recorder, t: f64, y: &[f64], out: &mut Trajectory) {
        if out.layout.derived.is_none() {
            // The state alone: ξ is the controller's since its last call, nothing is evaluated.
            let measured = self.sensors.as_ref().map(|s| s.joints());
            let base = self.plant.base(y);
            let joints = self.plant.joints_in(y);
            let s = Sample::state(t, joints, base, measured);
            return rec.record_state(&s, self.ctrl.xi(), self.ctrl.reference(), out);
        }
        let p = self.plant.dim();
        let mut dy = std::mem::take(&mut self.dy);
        let ok = self.rhs(t, y, &mut dy).is_ok();
        self.plant.note_sample(t);
        self.world.states(t, &mut self.obstacles);
        self.xi.copy_from_slice(self.ctrl.xi());
        let m = self.plant.measure(&y[..p], &self.obstacles);
        // The game alone, for the row (certificate and margins at the state now): the command
        // stays the one held, and the filter, MPC and station-keeping keep the state of the
        // last call (a full evaluation here would re-solve the filter at the sample and leave
        // its warm start, held inputs and observer prediction to the next call).
        let _ = self.ctrl.evaluate_game(t, &m, &self.xi);
        let row = RowInputs {
            t,
            y,
            dy: ok.then_some(&dy[..]),
            tau: self.plant.applied_torques(),
            held: Some((&self.now.u_star, &self.now.u_applied, self.now.report)),
            measured: self.sensors.as_ref().map(|s| s.joints()),
        };
        record_row(&mut self.ctrl, &self.plant, rec, &row, out);
        self.dy = dy;
    }
}
