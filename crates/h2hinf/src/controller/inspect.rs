//! What the controller's solution is at a point, for checks and tools: `P̄(ξ)`, the weights at
//! `x` and the derivative of `P̄` in `ξ`.

use super::GameController;
use crate::{DensePBar, PJoint, StateWeights, WeightBlocks};
use nalgebra::DMatrix;

impl<W: StateWeights> GameController<W> {
    /// The dense `P1(ξ)`, `P2(ξ)`, `Σ1`, `Σ2` (diagnostics; allocates).
    pub fn pbar_at(&mut self, xi: &[f64]) -> DensePBar {
        self.forget();
        self.weights.eval(xi, &mut self.w_xi, &mut self.cache_xi);
        DensePBar::new(&self.design, &self.w_xi)
    }

    /// The weights at a state (diagnostics; allocates).
    pub fn weights_at(&self, x: &[f64]) -> WeightBlocks {
        let mut out = WeightBlocks::zeros(self.n);
        let mut cache = self.weights.new_cache();
        self.weights.eval(x, &mut out, &mut cache);
        out
    }

    /// `∂P1/∂ξ_j` and `∂P2/∂ξ_j` for every `j = 1..2n`, dense (diagnostics; allocates).
    ///
    /// Built from the weights' pull-back with unit cotangents and the chain rule through
    /// eqs. (25), (28), (29), (36).
    pub fn dpbar_dxi(&mut self, xi: &[f64]) -> (Vec<DMatrix<f64>>, Vec<DMatrix<f64>>) {
        let n = self.n;
        let m = 2 * n;
        let mut w = WeightBlocks::zeros(n);
        let mut cache = self.weights.new_cache();
        self.weights.eval(xi, &mut w, &mut cache);
        let (a, k) = (self.design.a(), self.design.k());
        let mut dp1 = vec![DMatrix::zeros(m, m); m];
        let mut dp2 = vec![DMatrix::zeros(m, m); m];
        for jt in 0..n {
            let p = PJoint::solve(
                &self.design,
                w.q1.q11[jt],
                w.q2.q11[jt],
                w.q1.q22[jt],
                w.q2.q22[jt],
            );
            // ∂s1/∂ξ and ∂s2/∂ξ from unit cotangents.
            let mut ds = [vec![0.0; m], vec![0.0; m]];
            for (which, g) in ds.iter_mut().enumerate() {
                let mut cot = WeightBlocks::zeros(n);
                if which == 0 {
                    cot.q1.q11[jt] = 1.0;
                    cot.q2.q11[jt] = 1.0;
                } else {
                    cot.q1.q22[jt] = 1.0;
                    cot.q2.q22[jt] = 1.0;
                }
                self.weights.pullback(&cache, &cot, g);
            }
            for c in 0..m {
                let (d1, d2) = (ds[0][c], ds[1][c]);
                let d212 = p.dp212_ds1 * d1;
                let d222 = p.dp222_ds1 * d1 + p.dp222_ds2 * d2;
                let d211 = (d212 * p.p222 + p.p212 * d222) / a;
                let (e, v) = (jt, n + jt);
                dp2[c][(e, e)] = d211;
                dp2[c][(e, v)] = d212;
                dp2[c][(v, e)] = d212;
                dp2[c][(v, v)] = d222;
                dp1[c][(e, e)] = -d211;
                dp1[c][(e, v)] = -k * d212;
                dp1[c][(v, e)] = -k * d212;
                dp1[c][(v, v)] = -k * d222;
            }
        }
        (dp1, dp2)
    }
}
