//! The AIAUV plant on its own: free-floating dynamics (37) with base pose, driven by prescribed
//! joint torques and thruster forces.
//!
//! State `y = [p (3), Q (4, scalar first), q (n), ζ (6 + n), W]` ([`StateLayout`] with `W`),
//! `ṗ = R(Q) v`, `Q̇ = ½ Q ⊗ (0, ω)` (with a first-order pull back onto |Q| = 1), `q̇ = ζ_q`,
//! `ζ̇ = M⁻¹(B τ_thr + [0; τ_q] - Cζ - Dζ - g)`, and `Ẇ = ζᵀ(τ - Dζ - g)`, the power of the
//! non-inertial forces (for the energy balance).

use crate::ode::OdeSystem;
pub use aiauv_model::StateLayout;
pub use aiauv_model::state::base_kinematics;
use aiauv_model::{Dynamics, ModelError};

/// Joint torques and thruster forces as functions of time and plant state.
pub trait Actuation {
    /// Writes `τ_q` (n) and `τ_thr` (number of thrusters). `dynamics` holds the evaluation at
    /// the current state (its `M`, `Cζ`, `Dζ`, `g`) for controllers that need them.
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

/// The plant as an ODE.
#[derive(Debug, Clone)]
pub struct Plant<A> {
    /// The dynamics (workspace included).
    pub dynamics: Dynamics,
    /// The inputs.
    pub actuation: A,
    layout: StateLayout,
    tau_q: Vec<f64>,
    tau_thr: Vec<f64>,
    b: Vec<f64>,
    tau: Vec<f64>,
    quat: [f64; 4],
}

impl<A: Actuation> Plant<A> {
    /// A plant for the dynamics and inputs.
    pub fn new(dynamics: Dynamics, actuation: A) -> Self {
        let n = dynamics.n();
        let m = dynamics.vehicle().thrusters.len();
        let dof = dynamics.dof();
        Self {
            layout: StateLayout::new(n),
            tau_q: vec![0.0; n],
            tau_thr: vec![0.0; m],
            b: vec![0.0; dof * m],
            tau: vec![0.0; dof],
            quat: [1.0, 0.0, 0.0, 0.0],
            dynamics,
            actuation,
        }
    }

    /// The state layout.
    pub fn layout(&self) -> StateLayout {
        self.layout
    }
}

impl<A: Actuation> OdeSystem for Plant<A> {
    type Error = ModelError;
    fn dim(&self) -> usize {
        self.layout.dim()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ModelError> {
        let n = self.layout.n;
        let (zi, dof) = (self.layout.zeta(), 6 + n);
        let qt = &y[StateLayout::QUAT..StateLayout::QUAT + 4];
        let norm2: f64 = qt.iter().map(|v| v * v).sum();
        let inv = 1.0 / norm2.sqrt();
        for k in 0..4 {
            self.quat[k] = qt[k] * inv;
        }
        let zeta = &y[zi..zi + dof];
        self.dynamics
            .evaluate(&self.quat, &y[StateLayout::Q..StateLayout::Q + n], zeta);
        self.actuation
            .inputs(t, y, &self.dynamics, &mut self.tau_q, &mut self.tau_thr);
        let m = self.tau_thr.len();
        self.dynamics.thruster_matrix(&mut self.b);
        for r in 0..dof {
            let mut s = if r >= 6 { self.tau_q[r - 6] } else { 0.0 };
            for k in 0..m {
                s += self.b[r * m + k] * self.tau_thr[k];
            }
            self.tau[r] = s;
        }
        base_kinematics(qt, zeta, &mut dy[..7]);
        dy[StateLayout::Q..StateLayout::Q + n].copy_from_slice(&zeta[6..]);
        let mut power = 0.0;
        for r in 0..dof {
            power += zeta[r] * (self.tau[r] - self.dynamics.d_zeta()[r] - self.dynamics.g()[r]);
        }
        dy[self.layout.work()] = power;
        self.dynamics.forward(&self.tau, &mut dy[zi..zi + dof])
    }
}
