//! The paper's performance weights (Sec. III-C, IV-B) as [`StateWeights`] for the game controller.
//!
//! `Q1 = const` (diagonal blocks), `Q2 = blockdiag(Q211(q), Q222)` with
//! `Q211_i = α_i + β^l_i g^l_i(q_i) + β^c_i g^c(q) + β^o_i g^o(q)` (46), `q = q̃ + q_d` the
//! absolute joint angles, with the obstacle barrier `g^o` of [`aiauv_model::ObstacleBarrier`]
//! beside the paper's collision (50) and joint-limit (47) functions. When tracking, `q_d` is the
//! reference at the instant of the evaluation (set by the [`crate::Controller`] at every call).
//!
//! [`BarrierWeights`], its static [`crate::BarrierModel`] and its [`BarrierCache`] are declared
//! with the barrier kinds they carry (the registry, `margins/mod.rs`, which also writes the sum
//! of (46), `q11`); each kind's term `β_i g_i`, its values and its pull-back are in the kind's
//! file. What is here is no kind's: the configuration, the pose and the constant blocks.

use crate::margins;
use crate::{BarrierCache, BarrierWeights};
use h2hinf::{StateWeights, WeightBlocks};

impl StateWeights for BarrierWeights {
    type Cache = BarrierCache;

    fn n(&self) -> usize {
        self.q_d.len()
    }

    fn new_cache(&self) -> BarrierCache {
        margins::new_cache(self)
    }

    fn eval(&self, x: &[f64], out: &mut WeightBlocks, c: &mut BarrierCache) {
        self.eval_with(x, out, c, true);
    }

    /// The pose, `q` and the barrier values in the cache; the barriers' derivatives are left as
    /// they were.
    fn eval_values(&self, x: &[f64], out: &mut WeightBlocks, c: &mut BarrierCache) {
        self.eval_with(x, out, c, false);
    }

    fn pullback(&self, c: &BarrierCache, cot: &WeightBlocks, grad: &mut [f64]) {
        margins::pullback(self, c, &cot.q2.q11, grad);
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
        self.model.chain.pose_into(&c.q, &mut c.pose);
        margins::evaluate(self, c, derivatives);
        out.q1.copy_from(&self.model.q1);
        for i in 0..n {
            out.q2.q11[i] = margins::q11(self, c, i);
            out.q2.q12[i] = self.model.q212[i];
            out.q2.q22[i] = self.model.q222[i];
        }
    }
}
