//! The algebraic P̄ solution of Lemma 1 for the double integrator (13), joint by joint.
//!
//! With diagonal n×n weight blocks every block of `P1`, `P2`, `Σ1`, `Σ2` is diagonal, and the
//! solution decouples into one 2×2 problem per joint `k`:
//!
//! - `p212 = √(a (q111 + q211 + b1))` — eq. (25), the (scalar) Cholesky factor;
//! - `p222 = √(a (q122 + q222 + b2 + 2 p212))` — eq. (28), the positive square root;
//! - `p211 = p212 p222 / a` — eq. (29b) with `Σ212 = -Q212`;
//! - `p111 = -p212 p222 / a` — eq. (29a) with `Σ112 = -Q112`;
//! - `p112 = -k p212`, `p122 = -k p222` — eq. (36).

use crate::{BlockDiag, Design, WeightBlocks};
use nalgebra::DMatrix;

/// The six per-joint entries of `P1 = [[P111, P112], [P112, P122]]` and
/// `P2 = [[P211, P212], [P212, P222]]` (eq. 17), and their sensitivities to the weight sums
/// `s1 = q111 + q211` and `s2 = q122 + q222` (the only combinations of the weights that enter).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PJoint {
    /// `P111`, eq. (29a).
    pub p111: f64,
    /// `P112 = -k P212`, eq. (36).
    pub p112: f64,
    /// `P122 = -k P222`, eq. (36).
    pub p122: f64,
    /// `P211`, eq. (29b).
    pub p211: f64,
    /// `P212`, eq. (25).
    pub p212: f64,
    /// `P222`, eq. (28).
    pub p222: f64,
    /// `∂p212/∂s1`.
    pub dp212_ds1: f64,
    /// `∂p222/∂s1`.
    pub dp222_ds1: f64,
    /// `∂p222/∂s2`.
    pub dp222_ds2: f64,
}

impl PJoint {
    /// Lemma 1 for one joint, from the diagonal entries of the weight blocks at that joint.
    #[inline]
    pub fn solve(design: &Design, q111: f64, q211: f64, q122: f64, q222: f64) -> Self {
        let (a, k) = (design.a(), design.k());
        let p212 = (a * (q111 + q211 + design.b1())).sqrt();
        let p222 = (a * (q122 + q222 + design.b2() + 2.0 * p212)).sqrt();
        let p211 = p212 * p222 / a;
        let dp212_ds1 = 0.5 * a / p212;
        let dp222_ds2 = 0.5 * a / p222;
        let dp222_ds1 = a * dp212_ds1 / p222;
        Self {
            p111: -p211,
            p112: -k * p212,
            p122: -k * p222,
            p211,
            p212,
            p222,
            dp212_ds1,
            dp222_ds1,
            dp222_ds2,
        }
    }

    /// Derivatives of `½ [e v] P_i [e v]ᵀ` (i = 1, 2) with respect to `s1` and `s2`, for the
    /// joint error `e` and velocity `v`: `(∂/∂s1, ∂/∂s2)` for P1, then for P2.
    #[inline]
    pub fn quadratic_sensitivities(&self, design: &Design, e: f64, v: f64) -> [[f64; 2]; 2] {
        let (a, k) = (design.a(), design.k());
        // p211 = p212 p222 / a; p111 = -p211; p112 = -k p212; p122 = -k p222.
        let dp211_ds1 = (self.dp212_ds1 * self.p222 + self.p212 * self.dp222_ds1) / a;
        let dp211_ds2 = self.p212 * self.dp222_ds2 / a;
        let (hee, hev, hvv) = (0.5 * e * e, e * v, 0.5 * v * v);
        let p2_s1 = hee * dp211_ds1 + hev * self.dp212_ds1 + hvv * self.dp222_ds1;
        let p2_s2 = hee * dp211_ds2 + hvv * self.dp222_ds2;
        let p1_s1 = -hee * dp211_ds1 - k * hev * self.dp212_ds1 - k * hvv * self.dp222_ds1;
        let p1_s2 = -hee * dp211_ds2 - k * hvv * self.dp222_ds2;
        [[p1_s1, p1_s2], [p2_s1, p2_s2]]
    }
}

/// The dense algebraic P̄ solution and its Σ matrices at one set of weights
/// (diagnostics, verification and tests; allocates).
#[derive(Debug, Clone, PartialEq)]
pub struct DensePBar {
    /// `P1` (negative definite).
    pub p1: DMatrix<f64>,
    /// `P2` (positive definite).
    pub p2: DMatrix<f64>,
    /// `Σ1` of eq. (16a), with the choices of Lemma 1.
    pub sigma1: DMatrix<f64>,
    /// `Σ2` of eq. (16b), with the choices of Lemma 1.
    pub sigma2: DMatrix<f64>,
}

impl DensePBar {
    /// Assembles `P1`, `P2`, `Σ1`, `Σ2` at the weights `w`.
    pub fn new(design: &Design, w: &WeightBlocks) -> Self {
        let n = w.q1.n();
        let mut p1 = BlockDiag::zeros(n);
        let mut p2 = BlockDiag::zeros(n);
        let mut s1 = BlockDiag::zeros(n);
        let mut s2 = BlockDiag::zeros(n);
        let (b1, b2, k) = (design.b1(), design.b2(), design.k());
        for j in 0..n {
            let p = PJoint::solve(design, w.q1.q11[j], w.q2.q11[j], w.q1.q22[j], w.q2.q22[j]);
            (p1.q11[j], p1.q12[j], p1.q22[j]) = (p.p111, p.p112, p.p122);
            (p2.q11[j], p2.q12[j], p2.q22[j]) = (p.p211, p.p212, p.p222);
            // Σ111 = Q211 + b1 I, Σ112 = -Q112, Σ122 = Q222 + (1-k)(P212ᵀ + P212) + b2 I (27).
            (s1.q11[j], s1.q12[j], s1.q22[j]) = (
                w.q2.q11[j] + b1,
                -w.q1.q12[j],
                w.q2.q22[j] + (1.0 - k) * 2.0 * p.p212 + b2,
            );
            // Σ211 = Q111 + b1 I, Σ212 = -Q212, Σ222 = Q122 + b2 I.
            (s2.q11[j], s2.q12[j], s2.q22[j]) = (w.q1.q11[j] + b1, -w.q2.q12[j], w.q1.q22[j] + b2);
        }
        Self {
            p1: p1.to_dense(),
            p2: p2.to_dense(),
            sigma1: s1.to_dense(),
            sigma2: s2.to_dense(),
        }
    }

    /// The residuals of the two matrix equations (16a), (16b) for the double integrator (13),
    /// written out with `F = [[0, I], [0, 0]]`, `g1 = g2 = [0; I]`.
    pub fn residuals_eq16(
        &self,
        design: &Design,
        w: &WeightBlocks,
    ) -> (DMatrix<f64>, DMatrix<f64>) {
        let n = w.q1.n();
        let mut f = DMatrix::zeros(2 * n, 2 * n);
        let mut gg = DMatrix::zeros(2 * n, 2 * n);
        for k in 0..n {
            f[(k, n + k)] = 1.0;
            gg[(n + k, n + k)] = 1.0;
        }
        let (p1, p2) = (&self.p1, &self.p2);
        let q1 = w.q1.to_dense();
        let q2 = w.q2.to_dense();
        let ig2 = 1.0 / (design.gamma() * design.gamma());
        let r16a = -&q1 - p2 * &gg * p2 - ig2 * (p1 * &gg * p1) + p1 * &f + f.transpose() * p1
            - p1 * &gg * p2
            - p2 * &gg * p1
            - &self.sigma1;
        let r16b = &q2 - p2 * &gg * p2 + p2 * &f + f.transpose() * p2
            - ig2 * (p2 * &gg * p1)
            - ig2 * (p1 * &gg * p2)
            + &self.sigma2;
        (r16a, r16b)
    }
}
