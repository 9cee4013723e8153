//! The plant's right-hand side: the state's derivative under the applied torques, at the
//! current of its time, checked for a model error, and the name of each component.

use super::{AiauvState, SimPlant, excess};
use aiauv_model::state::base_kinematics;
use aiauv_model::{Current, CurrentAt, ModelError, StateLayout};

impl SimPlant {
    /// `ẏ` of the plant under the command (joint accelerations, or joint torques on the AIAUV),
    /// for a plant that does not depend on time (still water or a constant current).
    /// Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] when the mass matrix is not positive definite;
    /// [`ModelError::NeedsTime`] in a current that varies in time (use
    /// [`SimPlant::derivative_at`]).
    pub fn derivative(
        &mut self,
        y: &[f64],
        command: &[f64],
        dy: &mut [f64],
    ) -> Result<(), ModelError> {
        if let Self::Aiauv(a) = self
            && a.current.as_ref().is_some_and(Current::varies_in_time)
        {
            return Err(ModelError::NeedsTime {
                field: "current.gauss_markov".into(),
            });
        }
        self.derivative_inner(y, command, dy)
    }

    /// `ẏ` of the plant at time `t` (the time enters through the ocean current only).
    /// Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] when the mass matrix is not positive definite.
    pub fn derivative_at(
        &mut self,
        t: f64,
        y: &[f64],
        command: &[f64],
        dy: &mut [f64],
    ) -> Result<(), ModelError> {
        if let Self::Aiauv(a) = self {
            a.time = t;
        }
        self.derivative_inner(y, command, dy)
    }

    fn derivative_inner(
        &mut self,
        y: &[f64],
        command: &[f64],
        dy: &mut [f64],
    ) -> Result<(), ModelError> {
        let n = self.n();
        match self {
            Self::DoubleIntegrator { .. } => {
                dy[..n].copy_from_slice(&y[n..2 * n]);
                dy[n..2 * n].copy_from_slice(command);
                Ok(())
            }
            Self::Aiauv(a) => a.derivative(y, command, dy),
        }
    }

    /// The current the last evaluation met (world frame; none in still water).
    pub fn current(&self) -> Option<&CurrentAt> {
        match self {
            Self::Aiauv(a) if a.current.is_some() => Some(&a.current_at),
            _ => None,
        }
    }

    /// [`SimPlant::derivative`] for callers outside a simulation (the Python `Plant`): a state
    /// or command that is not finite, or a state so large that `ẏ` overflows (1e300, say), is an
    /// error naming the component, never an `ẏ` of inf or NaN.
    ///
    /// # Errors
    /// [`ModelError::NonFinite`]; what [`SimPlant::derivative`] refuses.
    pub fn derivative_checked(
        &mut self,
        y: &[f64],
        command: &[f64],
        dy: &mut [f64],
    ) -> Result<(), ModelError> {
        let finite = "the plant takes finite numbers";
        if let Some(i) = y.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                field: format!("state[{i}] ({})", self.component_name(i)),
                value: y[i],
                why: finite.into(),
            });
        }
        if let Some(i) = command.iter().position(|v| !v.is_finite()) {
            return Err(ModelError::NonFinite {
                field: format!("command[{i}]"),
                value: command[i],
                why: finite.into(),
            });
        }
        self.derivative(y, command, dy)?;
        if let Some(i) = dy.iter().position(|v| !v.is_finite()) {
            let (j, big) = y.iter().enumerate().fold((0, 0.0_f64), |a, (k, v)| {
                if v.abs() > a.1.abs() { (k, *v) } else { a }
            });
            return Err(ModelError::NonFinite {
                field: format!("the derivative ẏ[{i}] ({})", self.component_name(i)),
                value: dy[i],
                why: format!(
                    "the state is beyond what the model can evaluate in floating point (its largest component is {} = {big:e})",
                    self.component_name(j)
                ),
            });
        }
        Ok(())
    }

    /// Name of component `i` of the plant state.
    pub fn component_name(&self, i: usize) -> String {
        let n = self.n();
        match self {
            Self::DoubleIntegrator { .. } if i < n => format!("q{}", i + 1),
            Self::DoubleIntegrator { .. } => format!("qdot{}", i - n + 1),
            Self::Aiauv(_) => StateLayout::new(n).component_name(i),
        }
    }
}
impl AiauvState {
    fn derivative(&mut self, y: &[f64], tau_q: &[f64], dy: &mut [f64]) -> Result<(), ModelError> {
        self.evaluate(y, dy);
        self.drive(y, tau_q, dy)
    }

    /// The first half of `ẏ`: the base's kinematics `ṗ, Q̇` into `dy`, and the dynamics (37)
    /// evaluated at `y` (in the current of the plant's time), so that [`AiauvState::dynamics`]
    /// holds `M`, `Cζ`, `Dζ`, `g` at this state for inputs that depend on them.
    pub(crate) fn evaluate(&mut self, y: &[f64], dy: &mut [f64]) {
        let n = self.dynamics.n();
        let l = StateLayout::new(n);
        let (zi, dof) = (l.zeta(), 6 + n);
        let qt = &y[StateLayout::QUAT..StateLayout::Q];
        self.quat = aiauv_model::quaternion::normalised(qt);
        let zeta = &y[zi..zi + dof];
        base_kinematics(qt, zeta, &mut dy[..StateLayout::Q]);
        match &self.current {
            None => self.dynamics.evaluate(&self.quat, &y[l.q()], zeta),
            Some(c) => {
                // At the base origin's height, rising at ż = (R v)_z.
                self.current_at = c.at(self.time, y[2], dy[2]);
                let at = self.current_at;
                self.dynamics
                    .evaluate_in_current(&self.quat, &y[l.q()], zeta, &at);
            }
        }
    }

    /// The second half of `ẏ` after [`AiauvState::evaluate`] at the same `y`: the joint torques
    /// `tau_q` saturated at their limits, the thrust through the thruster map, `q̇ = ζ_q` and
    /// `ζ̇` of the forward dynamics.
    pub(crate) fn drive(
        &mut self,
        y: &[f64],
        tau_q: &[f64],
        dy: &mut [f64],
    ) -> Result<(), ModelError> {
        let n = self.dynamics.n();
        let l = StateLayout::new(n);
        let (zi, dof) = (l.zeta(), 6 + n);
        let zeta = &y[zi..zi + dof];
        let m = self.thrust.len();
        let thrusting = self.thrust.iter().any(|f| *f != 0.0);
        if thrusting {
            self.dynamics.thruster_matrix(&mut self.b);
        }
        self.torque_excess = 0.0;
        for i in 0..n {
            self.applied[i] = tau_q[i].clamp(-self.limit[i], self.limit[i]);
            self.torque_excess = self.torque_excess.max(excess(tau_q[i], self.limit[i]));
        }
        for i in 0..dof {
            let mut s = if i >= 6 { self.applied[i - 6] } else { 0.0 };
            if thrusting {
                for k in 0..m {
                    s += self.b[i * m + k] * self.thrust[k];
                }
            }
            self.tau[i] = s;
        }
        dy[l.q()].copy_from_slice(&zeta[6..]);
        self.dynamics.forward(&self.tau, &mut dy[zi..zi + dof])
    }
}
