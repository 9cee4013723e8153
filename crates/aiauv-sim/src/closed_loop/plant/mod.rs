//! The simulated plant of a closed loop: the double integrator (13), or the AIAUV (37) with its
//! base pose, driven by the controller's command.

use crate::PlantChoice;
use aiauv_control::{Measurement, ObstacleState};
use aiauv_model::StateLayout;
use aiauv_model::{Current, CurrentAt, Dynamics, ModelError, Vehicle};

mod rhs;

/// The true plant and its state layout.
#[derive(Debug, Clone)]
pub enum SimPlant {
    /// `q̈ = a` (the command is the acceleration). State `[q - q_d(0), q̇]`: the joints relative to
    /// the reference at t = 0 (the paper's error coordinates for a setpoint).
    DoubleIntegrator {
        /// `q_d(0)`.
        offset: Vec<f64>,
        /// Absolute joint angles of the last measurement.
        q: Vec<f64>,
    },
    /// The AIAUV with constant thrust. State `[p (3), Q (4), q (n), ζ (6 + n)]`.
    Aiauv(Box<AiauvState>),
}

/// The AIAUV's model and buffers.
#[derive(Debug, Clone)]
pub struct AiauvState {
    dynamics: Dynamics,
    /// The thruster forces applied (N): the scenario's, or the controller's command saturated at
    /// `max_force`.
    thrust: Vec<f64>,
    max_force: Vec<f64>,
    /// Joint torque limits (infinite: none).
    limit: Vec<f64>,
    /// The joint torques applied at the last evaluation (the command, saturated).
    applied: Vec<f64>,
    b: Vec<f64>,
    tau: Vec<f64>,
    quat: [f64; 4],
    /// How far the last evaluation's torque command went past its limit (N·m, 0 within).
    torque_excess: f64,
    /// How far the last thrust command went past its limit (N, 0 within).
    thrust_excess: f64,
    clipping: Clipping,
    /// The ocean current (none: still water), the time the plant is evaluated at, and the
    /// current the last evaluation met.
    current: Option<Current>,
    time: f64,
    current_at: CurrentAt,
}

impl AiauvState {
    /// The AIAUV of `dynamics` with the constant thrust `thrust` (none: zero; each within its
    /// thruster's limit, which `prepare` checks), joint torques saturated at `torque_limit`
    /// (none: unlimited), in `current` (none: still water).
    pub(crate) fn new(
        dynamics: Dynamics,
        thrust: &[f64],
        torque_limit: Option<Vec<f64>>,
        current: Option<Current>,
    ) -> Self {
        let vehicle = dynamics.vehicle();
        let (n, dof, m) = (dynamics.n(), dynamics.dof(), vehicle.thrusters.len());
        Self {
            limit: torque_limit.unwrap_or(vec![f64::INFINITY; n]),
            applied: vec![0.0; n],
            b: vec![0.0; dof * m],
            tau: vec![0.0; dof],
            quat: [1.0, 0.0, 0.0, 0.0],
            thrust: if thrust.is_empty() {
                vec![0.0; m]
            } else {
                thrust.to_vec()
            },
            max_force: vehicle.thrusters.iter().map(|t| t.max_force).collect(),
            dynamics,
            torque_excess: 0.0,
            thrust_excess: 0.0,
            clipping: Clipping::default(),
            current,
            time: 0.0,
            current_at: CurrentAt::default(),
        }
    }

    /// The thruster forces from now on (N), each saturated at its `max_force`; a command of
    /// the wrong length is ignored.
    pub(crate) fn set_thrust(&mut self, f: &[f64]) {
        if f.len() == self.thrust.len() {
            self.thrust_excess = 0.0;
            for (k, v) in f.iter().enumerate() {
                self.thrust[k] = v.clamp(-self.max_force[k], self.max_force[k]);
                self.thrust_excess = self.thrust_excess.max(excess(*v, self.max_force[k]));
            }
        }
    }

    /// The dynamics and their last evaluation.
    pub(crate) fn dynamics(&self) -> &Dynamics {
        &self.dynamics
    }

    /// The generalised force `τ` (6 + n) the last [`AiauvState::drive`] applied: the thrust
    /// through the thruster map, plus the saturated joint torques.
    pub(crate) fn generalised_force(&self) -> &[f64] {
        &self.tau
    }
}

/// The commands the plant clipped (a joint torque or a thruster force asked beyond its limit),
/// seen at the output samples: a command *on* its bound is not clipped.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Clipping {
    /// Output samples at which a command was clipped.
    pub samples: usize,
    /// The time of those samples, each counting the interval that ends there (s).
    pub time: f64,
    /// Largest excess of a torque command over its limit (N·m).
    pub max_torque_excess: f64,
    /// Largest excess of a thrust command over its limit (N).
    pub max_thrust_excess: f64,
    /// Time of the last sample seen.
    last_t: Option<f64>,
}

impl Clipping {
    /// The largest excesses, `[torque (N·m), thrust (N)]`.
    pub fn max_excess(&self) -> [f64; 2] {
        [self.max_torque_excess, self.max_thrust_excess]
    }
}

/// A command beyond its limit by more than rounding (relative 1e-9).
fn excess(command: f64, limit: f64) -> f64 {
    let e = command.abs() - limit;
    if e > 1e-9 * limit.max(1.0) { e } else { 0.0 }
}

impl SimPlant {
    /// The plant of a run.
    ///
    /// # Errors
    /// What the model refuses of the vehicle.
    pub fn new(choice: &PlantChoice, vehicle: &Vehicle, q_d0: &[f64]) -> Result<Self, ModelError> {
        Ok(match choice {
            PlantChoice::DoubleIntegrator => Self::DoubleIntegrator {
                offset: q_d0.to_vec(),
                q: q_d0.to_vec(),
            },
            PlantChoice::Aiauv {
                thrust,
                torque_limit,
                current,
            } => Self::Aiauv(Box::new(AiauvState::new(
                Dynamics::new(vehicle.clone())?,
                thrust,
                torque_limit.clone(),
                current.clone(),
            ))),
        })
    }

    /// Joints.
    pub fn n(&self) -> usize {
        match self {
            Self::DoubleIntegrator { offset, .. } => offset.len(),
            Self::Aiauv(a) => a.dynamics.n(),
        }
    }

    /// State dimension.
    pub fn dim(&self) -> usize {
        match self {
            Self::DoubleIntegrator { .. } => 2 * self.n(),
            Self::Aiauv(_) => StateLayout::new(self.n()).rigid_dim(),
        }
    }

    /// Where the joint angles and rates sit in the state, and (AIAUV) the base twist.
    fn offsets(&self) -> (usize, usize) {
        let n = self.n();
        match self {
            Self::DoubleIntegrator { .. } => (0, n),
            Self::Aiauv(_) => (StateLayout::Q, StateLayout::new(n).qdot().start),
        }
    }

    /// The state at rest pose (base at the origin, level) with `q(0)`, `q̇(0)`.
    pub fn initial(&self, q0: &[f64], qdot0: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut y = vec![0.0; self.dim()];
        let (qo, vo) = self.offsets();
        match self {
            Self::DoubleIntegrator { offset, .. } => {
                for i in 0..n {
                    y[i] = q0[i] - offset[i];
                }
            }
            Self::Aiauv(_) => {
                y[StateLayout::QUAT] = 1.0;
                y[qo..qo + n].copy_from_slice(q0);
            }
        }
        y[vo..vo + n].copy_from_slice(qdot0);
        y
    }

    /// What the vehicle would measure in state `y`, with the obstacles `obstacles`.
    pub fn measure<'a>(
        &'a mut self,
        y: &'a [f64],
        obstacles: &'a [ObstacleState],
    ) -> Measurement<'a> {
        let n = self.n();
        match self {
            Self::DoubleIntegrator { offset, q } => {
                for i in 0..n {
                    q[i] = y[i] + offset[i];
                }
                Measurement {
                    obstacles,
                    ..Measurement::joints(q, &y[n..2 * n])
                }
            }
            Self::Aiauv(_) => {
                let l = StateLayout::new(n);
                let (p, quat) = (StateLayout::P, StateLayout::QUAT);
                Measurement {
                    q: &y[l.q()],
                    qdot: &y[l.qdot()],
                    base_position: std::array::from_fn(|k| y[p + k]),
                    base_orientation: std::array::from_fn(|k| y[quat + k]),
                    base_twist: std::array::from_fn(|k| y[l.zeta() + k]),
                    obstacles,
                }
            }
        }
    }

    /// Joint angles and rates in `y`, measuring nothing else: the double integrator's absolute
    /// angles are made from `y` here (as [`SimPlant::measure`] makes them).
    pub fn joints_in<'a>(&'a mut self, y: &'a [f64]) -> (&'a [f64], &'a [f64]) {
        if let Self::DoubleIntegrator { offset, q } = self {
            for i in 0..offset.len() {
                q[i] = y[i] + offset[i];
            }
        }
        self.joints(y)
    }

    /// Measured joint angles and rates in `y` (after [`SimPlant::measure`] for the double
    /// integrator's absolute angles).
    pub fn joints<'a>(&'a self, y: &'a [f64]) -> (&'a [f64], &'a [f64]) {
        let n = self.n();
        match self {
            Self::DoubleIntegrator { q, .. } => (q, &y[n..2 * n]),
            Self::Aiauv(_) => {
                let l = StateLayout::new(n);
                (&y[l.q()], &y[l.qdot()])
            }
        }
    }

    /// Base position and raw quaternion in `y` (AIAUV).
    pub fn base<'a>(&self, y: &'a [f64]) -> Option<(&'a [f64], &'a [f64])> {
        match self {
            Self::DoubleIntegrator { .. } => None,
            Self::Aiauv(_) => Some((
                &y[StateLayout::P..StateLayout::QUAT],
                &y[StateLayout::QUAT..StateLayout::Q],
            )),
        }
    }

    /// The joint torques applied at the last [`SimPlant::derivative`]: the command saturated at
    /// the torque limits (AIAUV).
    pub fn applied_torques(&self) -> Option<&[f64]> {
        match self {
            Self::DoubleIntegrator { .. } => None,
            Self::Aiauv(a) => Some(&a.applied),
        }
    }

    /// Sets the thruster forces (N) from the controller's command, each saturated at its
    /// `max_force` (AIAUV; ignored on the double integrator, and when the lengths differ).
    pub fn set_thrust(&mut self, f: &[f64]) {
        if let Self::Aiauv(a) = self {
            a.set_thrust(f);
        }
    }

    /// Notes an output sample at `t` after an evaluation there: whether the plant clipped a
    /// command of it (AIAUV; nothing is clipped on the double integrator).
    pub fn note_sample(&mut self, t: f64) {
        if let Self::Aiauv(a) = self {
            let c = &mut a.clipping;
            if a.torque_excess > 0.0 || a.thrust_excess > 0.0 {
                c.samples += 1;
                c.time += c.last_t.map_or(0.0, |t0| t - t0);
                c.max_torque_excess = c.max_torque_excess.max(a.torque_excess);
                c.max_thrust_excess = c.max_thrust_excess.max(a.thrust_excess);
            }
            c.last_t = Some(t);
        }
    }

    /// What the plant clipped over the samples noted so far.
    pub fn clipping(&self) -> Clipping {
        match self {
            Self::DoubleIntegrator { .. } => Clipping::default(),
            Self::Aiauv(a) => a.clipping,
        }
    }

    /// The thruster forces applied (AIAUV).
    pub fn applied_thrust(&self) -> Option<&[f64]> {
        match self {
            Self::DoubleIntegrator { .. } => None,
            Self::Aiauv(a) => Some(&a.thrust),
        }
    }

    /// Where `q̈` sits in `ẏ`.
    pub fn qdd_offset(&self) -> usize {
        self.offsets().1
    }
}
