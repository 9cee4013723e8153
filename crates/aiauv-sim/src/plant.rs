//! The AIAUV plant on its own: free-floating dynamics (37) with base pose, driven by prescribed
//! joint torques and thruster forces (an [`Actuation`]) instead of a controller.
//!
//! It is the closed loop's own AIAUV plant (the right-hand side of
//! [`crate::closed_loop::SimPlant`], evaluated in two halves so that the inputs can read the
//! dynamics at the state), with one more state: the work integral `W`.
//!
//! State `y = [p (3), Q (4, scalar first), q (n), ζ (6 + n), W]` ([`StateLayout`] with `W`),
//! `ṗ = R(Q) v`, `Q̇ = ½ Q ⊗ (0, ω)` (with a first-order pull back onto |Q| = 1), `q̇ = ζ_q`,
//! `ζ̇ = M⁻¹(B τ_thr + [0; τ_q] - Cζ - Dζ - g)`, and `Ẇ = ζᵀ(τ - Dζ - g)`, the power of the
//! non-inertial forces (for the energy balance).

use crate::closed_loop::AiauvState;
use crate::ode::OdeSystem;
pub use aiauv_model::StateLayout;
pub use aiauv_model::state::base_kinematics;
use aiauv_model::{Dynamics, ModelError};

/// Joint torques and thruster forces as functions of time and plant state.
pub trait Actuation {
    /// Writes `τ_q` (n) and `τ_thr` (number of thrusters; the plant saturates each at its
    /// `max_force`). `dynamics` holds the evaluation at the current state (its `M`, `Cζ`, `Dζ`,
    /// `g`) for controllers that need them.
    fn inputs(
        &mut self,
        t: f64,
        y: &[f64],
        dynamics: &Dynamics,
        tau_q: &mut [f64],
        tau_thr: &mut [f64],
    );
}

/// No torque, no thrust.
#[derive(Debug, Clone, Copy, Default)]
pub struct Passive;

impl Actuation for Passive {
    fn inputs(&mut self, _t: f64, _y: &[f64], _d: &Dynamics, tq: &mut [f64], tt: &mut [f64]) {
        tq.iter_mut().chain(tt.iter_mut()).for_each(|v| *v = 0.0);
    }
}

/// The AIAUV of the closed loop (the right-hand side of [`crate::closed_loop::SimPlant`]: no
/// second copy of the plant) driven by an [`Actuation`] instead of a controller's command, with
/// the work integral `W` as one more state. The thruster forces are saturated at their
/// `max_force` as in a run; the joint torques are not limited.
#[derive(Debug, Clone)]
pub struct Plant<A> {
    aiauv: AiauvState,
    /// The inputs.
    pub actuation: A,
    layout: StateLayout,
    tau_q: Vec<f64>,
    tau_thr: Vec<f64>,
}

impl<A: Actuation> Plant<A> {
    /// A plant for the dynamics and inputs (still water).
    pub fn new(dynamics: Dynamics, actuation: A) -> Self {
        let n = dynamics.n();
        let m = dynamics.vehicle().thrusters.len();
        Self {
            layout: StateLayout::new(n),
            tau_q: vec![0.0; n],
            tau_thr: vec![0.0; m],
            aiauv: AiauvState::new(dynamics, &[], None, None),
            actuation,
        }
    }

    /// The state layout.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }

    /// The dynamics, holding the terms of the last evaluation of the right-hand side.
    pub fn dynamics(&self) -> &Dynamics {
        self.aiauv.dynamics()
    }
}

impl<A: Actuation> OdeSystem for Plant<A> {
    type Error = ModelError;
    fn dim(&self) -> usize {
        self.layout.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ModelError> {
        let (zi, dof) = (self.layout.zeta(), 6 + self.layout.n);
        self.aiauv.evaluate(y, dy);
        self.actuation.inputs(
            t,
            y,
            self.aiauv.dynamics(),
            &mut self.tau_q,
            &mut self.tau_thr,
        );
        self.aiauv.set_thrust(&self.tau_thr);
        self.aiauv.drive(y, &self.tau_q, dy)?;
        let (d, tau) = (self.aiauv.dynamics(), self.aiauv.generalised_force());
        let zeta = &y[zi..zi + dof];
        let mut power = 0.0;
        for r in 0..dof {
            power += zeta[r] * (tau[r] - d.d_zeta()[r] - d.g()[r]);
        }
        dy[self.layout.work()] = power;
        Ok(())
    }
}
