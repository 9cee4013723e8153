//! The paper's performance weights (Sec. III-C, IV-B) as [`StateWeights`] for the game controller.
//!
//! `Q1 = const` (diagonal blocks), `Q2 = blockdiag(Q211(q), Q222)` with
//! `Q211_i = α_i + β^l_i g^l_i(q_i) + β^c_i g^c(q)` (46), `q = q̃ + q_d` the absolute joint angles.

use aiauv_model::geometry::{Obstacle, link_contact};
use aiauv_model::{
    Chain, ChainPose, LinkShape, SelfCollision, joint_limit, joint_limit_derivative,
};
use h2hinf::{BlockDiag, StateWeights, WeightBlocks};
use nalgebra::{Matrix3, Vector3};

/// Barrier-shaped weights of eq. (46) over a kinematic chain.
#[derive(Debug, Clone)]
pub struct BarrierWeights {
    /// The chain whose configuration the barriers watch.
    pub chain: Chain,
    /// Collision function (50).
    pub collision: SelfCollision,
    /// Joint-limit poles `q_lim,i` of (47).
    pub q_lim: Vec<f64>,
    /// Desired configuration `q_d` (so `q = q̃ + q_d`).
    pub q_d: Vec<f64>,
    /// `α_i`.
    pub alpha: Vec<f64>,
    /// `β^l_i`.
    pub beta_l: Vec<f64>,
    /// `β^c_i`.
    pub beta_c: Vec<f64>,
    /// The constant `Q1`.
    pub q1: BlockDiag,
    /// The constant `Q212` diagonal.
    pub q212: Vec<f64>,
    /// The constant `Q222` diagonal.
    pub q222: Vec<f64>,
    /// Obstacles in the world and their barrier.
    pub obstacles: ObstacleBarrier,
    /// Time and measured base pose at which the obstacle barrier is evaluated.
    pub context: WorldContext,
}

/// The obstacle barrier `g^o(q) = Σ_obstacles Σ_links 1 / m²`, `m` the surface clearance (m)
/// between a link and an obstacle, computed from the measured base pose and the joint angles;
/// it enters `Q211_i` as `β^o_i g^o` beside the self-collision and joint-limit terms of (46).
#[derive(Debug, Clone, PartialEq)]
pub struct ObstacleBarrier {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// Weight `w_o` of each obstacle: `g^o = Σ_o w_o Σ_links 1/m²`.
    pub weights: Vec<f64>,
    /// `β^o_i`.
    pub beta_o: Vec<f64>,
    /// Links (0-based) checked against the obstacles.
    pub links: Vec<usize>,
    /// Link approximation.
    pub shape: LinkShape,
    /// Link radii (for capsules).
    pub radii: Vec<f64>,
}

impl ObstacleBarrier {
    /// No obstacles.
    pub fn none(n: usize) -> Self {
        Self {
            obstacles: Vec::new(),
            weights: Vec::new(),
            beta_o: vec![0.0; n],
            links: Vec::new(),
            shape: LinkShape::Sphere,
            radii: Vec::new(),
        }
    }

    /// Whether obstacle `o` puts a pole in the weights (some `β^o_i ≠ 0` and `w_o ≠ 0`).
    pub fn has_pole(&self, o: usize) -> bool {
        self.weights[o] != 0.0 && self.beta_o.iter().any(|b| *b != 0.0)
    }

    /// Core segment and radius of link `j` in the world.
    pub fn link_core(
        &self,
        chain: &Chain,
        pose: &ChainPose,
        ctx: &WorldContext,
        j: usize,
    ) -> (Vector3<f64>, Vector3<f64>, f64) {
        let w = |p: Vector3<f64>| ctx.base_p + ctx.base_r * p;
        match self.shape {
            LinkShape::Sphere => {
                let c = w(pose.centres[j]);
                (c, c, 0.5 * chain.lengths()[j])
            }
            LinkShape::Capsule => {
                let a = pose.origins[j];
                let b = a + pose.rotations[j].column(0) * chain.lengths()[j];
                (w(a), w(b), self.radii[j])
            }
        }
    }

    /// Clearance of every (obstacle, link) pair into `out` (obstacle-major).
    pub fn clearances(&self, chain: &Chain, pose: &ChainPose, ctx: &WorldContext, out: &mut [f64]) {
        let nl = self.links.len();
        for (o, ob) in self.obstacles.iter().enumerate() {
            let shape = ob.at(ctx.t);
            for (k, &j) in self.links.iter().enumerate() {
                let (a, b, r) = self.link_core(chain, pose, ctx, j);
                out[o * nl + k] = link_contact(&a, &b, r, &shape).clearance;
            }
        }
    }

    /// `g^o` and its gradient with respect to the joint angles (written into `grad`).
    fn value_grad(
        &self,
        chain: &Chain,
        pose: &ChainPose,
        ctx: &WorldContext,
        grad: &mut [f64],
    ) -> f64 {
        grad.iter_mut().for_each(|v| *v = 0.0);
        let mut g = 0.0;
        for (ob, &w) in self.obstacles.iter().zip(&self.weights) {
            if w == 0.0 {
                continue;
            }
            let shape = ob.at(ctx.t);
            for &j in &self.links {
                let (a, b, r) = self.link_core(chain, pose, ctx, j);
                let c = link_contact(&a, &b, r, &shape);
                let m = c.clearance;
                g += w / (m * m);
                // ∂m/∂q_k = n · (a_k × (p - o_{k+1})) in the base frame, for the joints before link j.
                let n_b = ctx.base_r.tr_mul(&c.normal);
                let p_b = ctx.base_r.tr_mul(&(c.point - ctx.base_p));
                let s = -2.0 * w / (m * m * m);
                for k in 0..j {
                    grad[k] += s * n_b.dot(&pose.joint_axes[k].cross(&(p_b - pose.origins[k + 1])));
                }
            }
        }
        g
    }
}

/// Time and measured base pose for the obstacle barrier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorldContext {
    /// Time (s).
    pub t: f64,
    /// Base position in the world (m).
    pub base_p: Vector3<f64>,
    /// Base orientation in the world.
    pub base_r: Matrix3<f64>,
}

impl Default for WorldContext {
    fn default() -> Self {
        Self {
            t: 0.0,
            base_p: Vector3::zeros(),
            base_r: Matrix3::identity(),
        }
    }
}

/// What [`BarrierWeights::eval`] leaves for the pull-back: the pose and barrier derivatives.
#[derive(Debug, Clone)]
pub struct BarrierCache {
    /// Pose of the chain at the evaluated configuration.
    pub pose: ChainPose,
    /// Absolute configuration `q`.
    pub q: Vec<f64>,
    /// `∂g^c/∂q`.
    pub grad_gc: Vec<f64>,
    /// `g^c(q)`.
    pub gc: f64,
    /// `dg^l_i/dq_i`.
    pub dgl: Vec<f64>,
    /// `g^o(q)`.
    pub go: f64,
    /// `∂g^o/∂q`.
    pub grad_go: Vec<f64>,
}

impl StateWeights for BarrierWeights {
    type Cache = BarrierCache;

    fn n(&self) -> usize {
        self.q_d.len()
    }

    fn new_cache(&self) -> BarrierCache {
        let n = self.n();
        BarrierCache {
            pose: self.chain.new_pose(),
            q: vec![0.0; n],
            grad_gc: vec![0.0; n],
            gc: 0.0,
            dgl: vec![0.0; n],
            go: 0.0,
            grad_go: vec![0.0; n],
        }
    }

    fn eval(&self, x: &[f64], out: &mut WeightBlocks, c: &mut BarrierCache) {
        let n = self.n();
        for i in 0..n {
            c.q[i] = x[i] + self.q_d[i];
        }
        self.chain.pose_into(&c.q, &mut c.pose);
        c.gc = self.collision.value_grad(&c.pose, Some(&mut c.grad_gc));
        c.go = if self.obstacles.obstacles.is_empty() {
            0.0
        } else {
            self.obstacles
                .value_grad(&self.chain, &c.pose, &self.context, &mut c.grad_go)
        };
        out.q1.copy_from(&self.q1);
        for i in 0..n {
            let gl = joint_limit(c.q[i], self.q_lim[i]);
            c.dgl[i] = joint_limit_derivative(c.q[i], self.q_lim[i]);
            out.q2.q11[i] = self.alpha[i]
                + self.beta_l[i] * gl
                + self.beta_c[i] * c.gc
                + self.obstacles.beta_o[i] * c.go;
            out.q2.q12[i] = self.q212[i];
            out.q2.q22[i] = self.q222[i];
        }
    }

    fn pullback(&self, c: &BarrierCache, cot: &WeightBlocks, grad: &mut [f64]) {
        let n = self.n();
        let (mut s, mut so) = (0.0, 0.0);
        for k in 0..n {
            s += cot.q2.q11[k] * self.beta_c[k];
            so += cot.q2.q11[k] * self.obstacles.beta_o[k];
        }
        for j in 0..n {
            grad[j] +=
                cot.q2.q11[j] * self.beta_l[j] * c.dgl[j] + s * c.grad_gc[j] + so * c.grad_go[j];
        }
    }
}
