//! Tip tasks: a path of the front end (the tip of the last link) in the world, turned into the
//! joint reference `q_d(t)`, `q̇_d`, `q̈_d` of the game controller by closed-loop inverse
//! kinematics at the base's measured pose.
//!
//! The path: the start, then waypoints, each segment a quintic from rest to rest in
//! `segment_time` (`σ(τ) = 10τ³ − 15τ⁴ + 6τ⁵`), held at the last point after it. At every call
//! the target `p_t(t)` is brought into the base frame with the measured pose,
//! `p̄_t = Rᵀ (p_t − p)`, and `q_d` solves
//!
//! ```text
//! minimise ‖q − q_rest‖²   subject to   p_tip(q) = p̄_t,   |q_i| ≤ q_max,i,
//! ```
//!
//! by the iteration (warm-started from the last call's solution)
//!
//! ```text
//! Δq = J_λ⁺ e + (I − J_μ⁺ J)(q_rest − q),   J_λ⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹,   e = p̄_t − p_tip(q),
//! ```
//!
//! damped least squares for the task (λ bounds the step near a singularity) and the null-space
//! step towards `q_rest` (μ = 1e-6 m keeps its projector defined); a joint that reaches its limit
//! is clamped there and drops out of `J` for the rest of the call. At the fixed point `e = 0`
//! (the projector annihilates the task). The rates: `q̇_d = J_λ⁺ Rᵀ ṗ_t`,
//! `q̈_d = J_λ⁺ (Rᵀ p̈_t − J̇ q̇_d)` (the base taken at rest: station-keeping holds it).

use crate::ControlError;
use aiauv_model::dynamics::quat_to_matrix;
use aiauv_model::{Chain, ChainPose};
use nalgebra::{Matrix3, Vector3};

/// Settings of a tip task.
#[derive(Debug, Clone, PartialEq)]
pub struct TipTaskConfig {
    /// The path of the tip in the world (m): its start (the tip at t = 0), then the waypoints.
    pub path: Vec<[f64; 3]>,
    /// Duration of each segment (s).
    pub segment_time: f64,
    /// The configuration the redundancy is resolved towards (rad), one per joint.
    pub q_rest: Vec<f64>,
    /// `q_max,i` (rad): the joint references stay within `±q_max`.
    pub limits: Vec<f64>,
    /// `λ` (m) of the damped least squares.
    pub damping: f64,
}

/// Most iterations of one solve.
pub const MAX_ITERATIONS: usize = 200;
/// A solve stops when the tip is this close (m) and the step this small (rad).
pub const TOLERANCE: f64 = 1e-11;

/// The tip of the last link (its front end) in the base frame, from a computed pose.
pub fn tip_in_base(chain: &Chain, pose: &ChainPose) -> Vector3<f64> {
    let last = chain.links() - 1;
    pose.origins[last] + pose.rotations[last].column(0) * chain.lengths()[last]
}

/// The tip in the world for the joint angles `q` and the base pose `(p, Q)`; allocates the pose
/// (for setting up, not for the control loop).
pub fn tip_in_world(chain: &Chain, q: &[f64], p: &[f64; 3], quat: &[f64; 4]) -> [f64; 3] {
    let mut pose = chain.new_pose();
    chain.pose_into(q, &mut pose);
    let w = Vector3::from(*p) + quat_to_matrix(quat) * tip_in_base(chain, &pose);
    [w.x, w.y, w.z]
}

/// The quintic path.
fn path_at(c: &TipTaskConfig, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let segments = c.path.len() - 1;
    let total = segments as f64 * c.segment_time;
    if segments == 0 || t >= total {
        return (c.path[segments], [0.0; 3], [0.0; 3]);
    }
    let t = t.max(0.0);
    let s = ((t / c.segment_time) as usize).min(segments - 1);
    let tau = (t - s as f64 * c.segment_time) / c.segment_time;
    let sigma = tau.powi(3) * (10.0 - 15.0 * tau + 6.0 * tau * tau);
    let ds = 30.0 * tau * tau * (1.0 - tau) * (1.0 - tau) / c.segment_time;
    let dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (c.segment_time * c.segment_time);
    let (a, b) = (c.path[s], c.path[s + 1]);
    let mut out = ([0.0; 3], [0.0; 3], [0.0; 3]);
    for k in 0..3 {
        let d = b[k] - a[k];
        out.0[k] = a[k] + sigma * d;
        out.1[k] = ds * d;
        out.2[k] = dds * d;
    }
    out
}

/// The tip task with its buffers.
#[derive(Debug, Clone)]
pub struct TipTask {
    config: TipTaskConfig,
    pose: ChainPose,
    q: Vec<f64>,
    jac: Vec<Vector3<f64>>,
    locked: Vec<bool>,
    step: Vec<f64>,
    target: [f64; 3],
    residual: f64,
    iterations: usize,
}

impl TipTask {
    /// The task for `chain`.
    ///
    /// # Errors
    /// [`ControlError::WrongLength`] for `q_rest` or `limits` of the wrong size or an empty path;
    /// [`ControlError::BadSetting`] for a non-finite point, a segment time or damping ≤ 0, or a
    /// limit ≤ 0.
    pub fn new(config: TipTaskConfig, chain: &Chain) -> Result<Self, ControlError> {
        let n = chain.joints();
        for (what, expected, found) in [
            ("tip task q_rest", n, config.q_rest.len()),
            ("tip task limits", n, config.limits.len()),
        ] {
            if expected != found {
                return Err(ControlError::WrongLength {
                    what,
                    expected,
                    found,
                });
            }
        }
        if config.path.is_empty() {
            return Err(ControlError::WrongLength {
                what: "tip task path (the start, then the waypoints)",
                expected: 1,
                found: 0,
            });
        }
        let bad = |field, value, valid| {
            Err(ControlError::BadSetting {
                field,
                value,
                valid,
            })
        };
        if let Some(v) = config.path.iter().flatten().find(|v| !v.is_finite()) {
            return bad("tip.path", *v, "finite coordinates (m)");
        }
        if !(config.segment_time > 0.0 && config.segment_time.is_finite()) {
            return bad("tip.segment_time", config.segment_time, "a time > 0 (s)");
        }
        if !(config.damping > 0.0 && config.damping.is_finite()) {
            return bad("tip.damping", config.damping, "a length > 0 (m)");
        }
        if let Some(v) = config.limits.iter().find(|v| !(**v > 0.0)) {
            return bad("tip task limits", *v, "a joint limit > 0 (rad)");
        }
        if let Some(v) = config.q_rest.iter().find(|v| !v.is_finite()) {
            return bad("tip task q_rest", *v, "finite angles (rad)");
        }
        Ok(Self {
            pose: chain.new_pose(),
            q: config.q_rest.clone(),
            jac: vec![Vector3::zeros(); n],
            locked: vec![false; n],
            step: vec![0.0; n],
            target: config.path[0],
            residual: 0.0,
            iterations: 0,
            config,
        })
    }

    /// The settings.
    pub fn config(&self) -> &TipTaskConfig {
        &self.config
    }

    /// The target `p_t(t)` and its rates in the world.
    pub fn target_at(&self, t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
        path_at(&self.config, t)
    }

    /// The target of the last call (world, m).
    pub fn target(&self) -> [f64; 3] {
        self.target
    }

    /// `‖p̄_t − p_tip(q_d)‖` of the last solve (m): zero to rounding for a reachable target.
    pub fn residual(&self) -> f64 {
        self.residual
    }

    /// Iterations of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// The warm start (the last solution).
    pub fn solution(&self) -> &[f64] {
        &self.q
    }

    /// `J` (3 × n, the unlocked columns) at `tip` into the buffer.
    fn jacobian(&mut self, tip: &Vector3<f64>) -> (Matrix3<f64>, usize) {
        let link = self.q.len();
        let mut jjt = Matrix3::zeros();
        for k in 0..link {
            self.jac[k] = if self.locked[k] {
                Vector3::zeros()
            } else {
                self.pose.point_jacobian_column(link, tip, k)
            };
            jjt += self.jac[k] * self.jac[k].transpose();
        }
        (jjt, link)
    }

    /// `Jᵀ (J Jᵀ + d² I)⁻¹ r` into `out`.
    fn apply_pinv(&self, jjt: &Matrix3<f64>, d: f64, r: &Vector3<f64>, out: &mut [f64]) {
        let a = jjt + Matrix3::identity() * (d * d);
        let y = a.cholesky().map_or(Vector3::zeros(), |c| c.solve(r));
        for (k, o) in out.iter_mut().enumerate() {
            *o = self.jac[k].dot(&y);
        }
    }

    /// Solves for the joint angles that put the tip at `goal` (base frame), from the warm start.
    /// Allocates nothing. Returns the residual (m).
    pub fn solve(&mut self, chain: &Chain, goal: &Vector3<f64>) -> f64 {
        let n = self.q.len();
        self.locked.fill(false);
        let mut it = 0;
        loop {
            chain.pose_into(&self.q, &mut self.pose);
            let tip = tip_in_base(chain, &self.pose);
            let e = goal - tip;
            self.residual = e.norm();
            if it == MAX_ITERATIONS {
                break;
            }
            it += 1;
            let (jjt, _) = self.jacobian(&tip);
            let mut step = std::mem::take(&mut self.step);
            self.apply_pinv(&jjt, self.config.damping, &e, &mut step);
            // The null-space step towards q_rest: d − J_μ⁺ J d.
            let mut jd = Vector3::zeros();
            for k in 0..n {
                if !self.locked[k] {
                    jd += self.jac[k] * (self.config.q_rest[k] - self.q[k]);
                }
            }
            let a = jjt + Matrix3::identity() * 1e-12;
            let y = a.cholesky().map_or(Vector3::zeros(), |c| c.solve(&jd));
            for k in 0..n {
                if !self.locked[k] {
                    step[k] += self.config.q_rest[k] - self.q[k] - self.jac[k].dot(&y);
                }
            }
            let big = step.iter().fold(0.0f64, |m, s| m.max(s.abs()));
            let scale = if big > 0.2 { 0.2 / big } else { 1.0 };
            for k in 0..n {
                let lim = self.config.limits[k];
                let q = self.q[k] + scale * step[k];
                if q.abs() > lim {
                    self.q[k] = q.clamp(-lim, lim);
                    self.locked[k] = true;
                } else {
                    self.q[k] = q;
                }
            }
            self.step = step;
            if self.residual < TOLERANCE && big < TOLERANCE {
                break;
            }
        }
        self.iterations = it;
        self.residual
    }

    /// The joint reference at `t` for the measured base pose `(p, Q)`: `q_d`, `q̇_d`, `q̈_d`
    /// (rad, rad/s, rad/s²). Allocates nothing.
    pub fn reference(
        &mut self,
        chain: &Chain,
        t: f64,
        base: (&[f64; 3], &[f64; 4]),
        q_d: &mut [f64],
        qd_d: &mut [f64],
        qdd_d: &mut [f64],
    ) {
        let (p, v, a) = path_at(&self.config, t);
        self.target = p;
        let rt = quat_to_matrix(base.1).transpose();
        let goal = rt * (Vector3::from(p) - Vector3::from(*base.0));
        self.solve(chain, &goal);
        q_d.copy_from_slice(&self.q);
        chain.pose_into(&self.q, &mut self.pose);
        let tip = tip_in_base(chain, &self.pose);
        let (jjt, link) = self.jacobian(&tip);
        let d = self.config.damping;
        self.apply_pinv(&jjt, d, &(rt * Vector3::from(v)), qd_d);
        let bias = self.pose.point_bias(link, &tip, qd_d);
        self.apply_pinv(&jjt, d, &(rt * Vector3::from(a) - bias), qdd_d);
    }

    /// Checks that every point of the path is reachable from `q_rest` at the base pose `(p, Q)`
    /// (the hold pose), solving for each in turn; the warm start is left at `q_rest`.
    ///
    /// # Errors
    /// [`ControlError::TipOutOfReach`] for the first point farther than `tolerance` (m) from the
    /// nearest tip the joints reach within their limits.
    pub fn check_reach(
        &mut self,
        chain: &Chain,
        base: (&[f64; 3], &[f64; 4]),
        tolerance: f64,
    ) -> Result<(), ControlError> {
        let r = quat_to_matrix(base.1);
        let p = Vector3::from(*base.0);
        let mut result = Ok(());
        for k in 0..self.config.path.len() {
            let target = self.config.path[k];
            let goal = r.transpose() * (Vector3::from(target) - p);
            let res = self.solve(chain, &goal);
            if res > tolerance {
                chain.pose_into(&self.q, &mut self.pose);
                let w = p + r * tip_in_base(chain, &self.pose);
                result = Err(ControlError::TipOutOfReach {
                    target,
                    nearest: [w.x, w.y, w.z],
                    short: res,
                });
                break;
            }
        }
        let rest = self.config.q_rest.clone();
        self.q.copy_from_slice(&rest);
        result
    }
}
