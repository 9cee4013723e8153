//! Prediction of a closed-loop run from a candidate ξ(0), for the trajectory-constrained ξ(0)
//! search.
//!
//! Sec. V of the paper: whether the solution stays in the region Ω where (10) holds "depends, at
//! least in part, on the choice of ξ(0). Finding such a ξ(0) is not easy and often relies on much
//! trial and error. In addition, a new ξ(0) is required for every new motion." The barrier weights
//! keep `h2ᵀh2` finite only while the robot stays off their poles, and the strategies (12) have no
//! term that pushes the robot off a pole (u* sees the weights only through `P̄(ξ)`, at the
//! extension). The prediction makes the trial and error automatic: it integrates the scenario's own
//! closed loop from ξ(0) over a horizon, looking past contacts of the robot, and returns the
//! smallest margin to every pole the weights have (β ≠ 0): clearance of each collision pair and of
//! each link to each obstacle (m), and distance of each joint to its physical limit (rad).

use crate::SimError;
use crate::closed_loop::ClosedLoop;
use crate::ode::Method;
use crate::run::integrate;
use crate::weights::BarrierWeights;

/// What a barrier margin measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarginKind {
    /// Clearance of a collision pair (m).
    Pair(usize),
    /// `q_phys,i - |q_i|` of joint `i` (rad).
    Joint(usize),
    /// Clearance of link `links[k]` to obstacle `o` (m), index `o * links + k` of
    /// [`crate::ObstacleBarrier::clearances`].
    Obstacle(usize),
    /// `τ_max - |τ_i|` of joint `i` (N·m): an actuator limit, not a pole of the weights.
    Torque(usize, f64),
}

/// The margins a prediction tracks: the poles of the weights (β ≠ 0), with readable names.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginSet {
    /// What each margin is.
    pub kinds: Vec<MarginKind>,
    /// `predicted clearance of links 1 and 9`, `predicted limit of joint 3`, ...
    pub names: Vec<String>,
}

impl MarginSet {
    /// The margins of every pole of `w` (pairs if some β^c ≠ 0, joint i if β^l_i ≠ 0, every
    /// link–obstacle pair if some β^o ≠ 0 and the obstacle's weight ≠ 0).
    pub fn of(w: &BarrierWeights) -> Self {
        let (mut kinds, mut names) = (Vec::new(), Vec::new());
        if w.beta_c.iter().any(|b| *b != 0.0) {
            for (k, p) in w.collision.pairs().iter().enumerate() {
                kinds.push(MarginKind::Pair(k));
                names.push(format!(
                    "predicted clearance of links {} and {}",
                    p.i + 1,
                    p.j + 1
                ));
            }
        }
        for (i, b) in w.beta_l.iter().enumerate() {
            if *b != 0.0 {
                kinds.push(MarginKind::Joint(i));
                names.push(format!("predicted physical limit of joint {}", i + 1));
            }
        }
        let nl = w.obstacles.links.len();
        for (o, ob) in w.obstacles.obstacles.iter().enumerate() {
            if w.obstacles.has_pole(o) {
                for (k, l) in w.obstacles.links.iter().enumerate() {
                    kinds.push(MarginKind::Obstacle(o * nl + k));
                    names.push(format!(
                        "predicted clearance of link {} to obstacle {:?}",
                        l + 1,
                        ob.name
                    ));
                }
            }
        }
        Self { kinds, names }
    }

    /// Adds the actuator limit `|τ_i| ≤ tau_max` of every joint.
    pub fn with_torque_limit(mut self, n: usize, tau_max: f64) -> Self {
        for i in 0..n {
            self.kinds.push(MarginKind::Torque(i, tau_max));
            self.names
                .push(format!("predicted torque margin of joint {} (N·m)", i + 1));
        }
        self
    }

    /// Number of margins.
    pub fn len(&self) -> usize {
        self.kinds.len()
    }

    /// Whether there is nothing to track (all β = 0).
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }
}

/// Integrates `sys` from `x0`, `ξ(0) = xi0` over `[0, horizon]` and writes the smallest value of
/// every margin of `set` over the samples (every `sim.dt_out`) into `out`.
///
/// Contacts of the robot do not stop a prediction: their margins go negative and say by how
/// much. The closed loop itself can fail (the ξ configuration crosses a pole, the state becomes
/// non-finite or diverges, the step size collapses): then `out` holds the margins up to that
/// moment and the [`SimError`] is returned.
#[allow(clippy::too_many_arguments)]
pub fn predict_margins<L: ClosedLoop>(
    sys: &mut L,
    set: &MarginSet,
    sim: &crate::SimulationSpec,
    method: Method,
    physical_limit: &[f64],
    x0: &[f64],
    xi0: &[f64],
    out: &mut [f64],
) -> Option<SimError> {
    out.iter_mut().for_each(|m| *m = f64::INFINITY);
    let w = sys.controller().weights();
    let n = w.q_d.len();
    let mut pose = w.chain.new_pose();
    let mut q = vec![0.0; n];
    let mut x = vec![0.0; 2 * n];
    let mut pairs = vec![0.0; w.collision.pairs().len()];
    let mut obst = vec![0.0; w.obstacles.obstacles.len() * w.obstacles.links.len()];
    let torques = set
        .kinds
        .iter()
        .any(|k| matches!(k, MarginKind::Torque(..)));
    let mut dy = vec![0.0; sys.dim()];
    let mut tau = vec![f64::NAN; n];
    let (_, failure, _) = integrate(sys, sim, method, x0, xi0, false, &mut |sys, t, y| {
        if torques {
            // A loop without actuators reports no torque: its margins stay NaN, never met.
            tau.fill(f64::NAN);
            if sys.rhs(t, y, &mut dy).is_ok()
                && let Some(q) = sys.actuator_torques()
            {
                tau.copy_from_slice(q);
            }
        }
        sys.error_state(y, &mut x);
        sys.set_context(t, y);
        let w = sys.controller().weights();
        for i in 0..n {
            q[i] = x[i] + w.q_d[i];
        }
        w.chain.pose_into(&q, &mut pose);
        w.collision.clearances(&pose, &mut pairs);
        w.obstacles
            .clearances(&w.chain, &pose, &w.context, &mut obst);
        for (m, kind) in out.iter_mut().zip(&set.kinds) {
            let v = match *kind {
                MarginKind::Pair(k) => pairs[k],
                MarginKind::Joint(i) => physical_limit[i] - q[i].abs(),
                MarginKind::Obstacle(k) => obst[k],
                MarginKind::Torque(i, max) => max - tau[i].abs(),
            };
            // NaN-propagating minimum: an unknown torque makes the margin unknown.
            *m = if v.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.min(v)
            };
        }
    });
    failure
}
