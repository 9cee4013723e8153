//! The paper's performance weights (Sec. III-C, IV-B) as [`StateWeights`] for the game controller.
//!
//! `Q1 = const` (diagonal blocks), `Q2 = blockdiag(Q211(q), Q222)` with
//! `Q211_i = α_i + β^l_i g^l_i(q_i) + β^c_i g^c(q) + β^o_i g^o(q)` (46), `q = q̃ + q_d` the
//! absolute joint angles, with the obstacle barrier `g^o` of [`ObstacleBarrier`] beside the paper's
//! collision (50) and joint-limit (47) functions. When tracking, `q_d` is the reference at the
//! instant of the evaluation (set by the [`crate::Controller`] at every call).

use aiauv_model::{
    Chain, ChainPose, LinkCore, ObstacleBarrier, SelfCollision, WorldContext, joint_limit,
    joint_limit_derivative,
};
use h2hinf::{BlockDiag, StateWeights, WeightBlocks};

/// Barrier-shaped weights of eq. (46) over a kinematic chain.
#[derive(Debug, Clone)]
pub struct BarrierWeights {
    /// The chain whose configuration the barriers watch.
    pub chain: Chain,
    /// Collision function (50).
    pub collision: SelfCollision,
    /// Joint-limit poles `q_lim,i` of (47).
    pub q_lim: Vec<f64>,
    /// Desired configuration `q_d` at the current instant (so `q = q̃ + q_d`).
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
    /// Time, measured base pose and obstacle shapes at which the obstacle barrier is evaluated.
    pub context: WorldContext,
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
    /// The obstacle-checked links' cores at the evaluated configuration, in the world
    /// (left as they were when there are no obstacles).
    pub cores: Vec<LinkCore>,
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
            cores: vec![(Default::default(), Default::default(), 0.0); self.obstacles.links.len()],
        }
    }

    fn eval(&self, x: &[f64], out: &mut WeightBlocks, c: &mut BarrierCache) {
        self.eval_with(x, out, c, true);
    }

    /// The pose, `q` and the barrier values in the cache; `grad_gc`, `grad_go` and `dgl` are
    /// left as they were.
    fn eval_values(&self, x: &[f64], out: &mut WeightBlocks, c: &mut BarrierCache) {
        self.eval_with(x, out, c, false);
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

impl BarrierWeights {
    /// The weights at `x` into `out`, the pose and barrier values into the cache, and, with
    /// `derivatives`, the barrier derivatives the pull-back needs.
    fn eval_with(
        &self,
        x: &[f64],
        out: &mut WeightBlocks,
        c: &mut BarrierCache,
        derivatives: bool,
    ) {
        let n = self.n();
        for i in 0..n {
            c.q[i] = x[i] + self.q_d[i];
        }
        self.chain.pose_into(&c.q, &mut c.pose);
        let grad_gc = derivatives.then_some(&mut c.grad_gc[..]);
        c.gc = self.collision.value_grad(&c.pose, grad_gc);
        c.go = if self.context.obstacles.is_empty() {
            0.0
        } else {
            let ctx = &self.context;
            // Sized by `new_cache`; only a change of the checked links after it reallocates.
            let links = self.obstacles.links.len();
            if c.cores.len() != links {
                c.cores
                    .resize(links, (Default::default(), Default::default(), 0.0));
            }
            self.obstacles
                .link_cores(&self.chain, &c.pose, ctx, &mut c.cores);
            if derivatives {
                self.obstacles
                    .value_grad(&c.pose, ctx, &c.cores, &mut c.grad_go)
            } else {
                self.obstacles.value(ctx, &c.cores)
            }
        };
        out.q1.copy_from(&self.q1);
        for i in 0..n {
            let gl = joint_limit(c.q[i], self.q_lim[i]);
            if derivatives {
                c.dgl[i] = joint_limit_derivative(c.q[i], self.q_lim[i]);
            }
            out.q2.q11[i] = self.alpha[i]
                + self.beta_l[i] * gl
                + self.beta_c[i] * c.gc
                + self.obstacles.beta_o[i] * c.go;
            out.q2.q12[i] = self.q212[i];
            out.q2.q22[i] = self.q222[i];
        }
    }
}
