//! The dynamic game controller: value functions (9), extension dynamics (11), strategies (12)
//! and the two inequalities (10) for the double integrator (13).

use crate::{Design, H2HinfError, PJoint, StateWeights, WeightBlocks};

mod certificate;
mod coupling;
mod inspect;

use coupling::RMatrix;

pub use certificate::Certificate;

/// The mixed H2/H∞ controller of Theorem 1 with the algebraic P̄ solution of Lemma 1.
///
/// It owns its weights and every buffer it needs: [`GameController::evaluate`] and
/// [`GameController::certify`] allocate nothing.
///
/// ```
/// use h2hinf::{ConstantWeights, Design, GameController, WeightBlocks, BlockDiag};
/// use nalgebra::DMatrix;
/// let r = |d: f64| DMatrix::from_row_slice(2, 2, &[d, -1.0, -1.0, d]);
/// let design = Design::new(1, 1.2, 4.5, 1.5, 1.0, r(1.1), r(1.2)).unwrap();
/// let weights = ConstantWeights(WeightBlocks {
///     q1: BlockDiag::scaled_identity(1, 1.0),
///     q2: BlockDiag { q11: vec![0.5], q12: vec![0.0], q22: vec![0.5] },
/// });
/// let mut c = GameController::new(design, weights).unwrap();
/// // With ξ = x the strategies are the state feedback u* = -[P212 P222] x.
/// let x = [0.3, -0.1];
/// c.evaluate(&x, &x).unwrap();
/// let p = c.pbar_at(&x);
/// let expected = -(p.p2[(1, 0)] * x[0] + p.p2[(1, 1)] * x[1]);
/// assert!((c.u()[0] - expected).abs() < 1e-14);
/// ```
#[derive(Debug, Clone)]
pub struct GameController<W: StateWeights> {
    design: Design,
    weights: W,
    n: usize,
    r1: RMatrix,
    r2: RMatrix,
    w_xi: WeightBlocks,
    w_x: WeightBlocks,
    cache_xi: W::Cache,
    cache_x: W::Cache,
    pj: Vec<PJoint>,
    /// `PJoint::quadratic_sensitivities` per joint at the memoised `(x, ξ)`, when `sens_fresh`.
    sens: Vec<[[f64; 2]; 2]>,
    sens_fresh: bool,
    cot: WeightBlocks,
    dx: Vec<f64>,
    r1dx: Vec<f64>,
    r2dx: Vec<f64>,
    v1x: Vec<f64>,
    v2x: Vec<f64>,
    v1xi: Vec<f64>,
    v2xi: Vec<f64>,
    u: Vec<f64>,
    w: Vec<f64>,
    xi_dot: Vec<f64>,
    /// `x` and `ξ` of the last successful `value_gradients`, whose results are still valid
    /// (NaN, which equals nothing, whenever the weights may have changed).
    memo_x: Vec<f64>,
    memo_xi: Vec<f64>,
}

/// Checks that one set of weights can be used by Lemma 1 (finite, PSD per joint, Assumption 2).
fn check_weights(design: &Design, w: &WeightBlocks) -> Result<(), H2HinfError> {
    let bound = design.b1() * design.b2();
    for (player, q) in [(1u8, &w.q1), (2u8, &w.q2)] {
        for j in 0..q.n() {
            let (q11, q12, q22) = (q.q11[j], q.q12[j], q.q22[j]);
            let ok = q11 >= 0.0
                && q22 >= 0.0
                && q11 * q22 - q12 * q12 >= 0.0
                && q11.is_finite()
                && q22.is_finite();
            if !(q12 * q12 < bound) {
                return Err(H2HinfError::AssumptionTwo {
                    player,
                    joint: j + 1,
                    value: q12 * q12,
                    bound,
                });
            }
            if !ok {
                return Err(H2HinfError::WeightNotPsd {
                    player,
                    joint: j + 1,
                    q11,
                    q12,
                    q22,
                });
            }
        }
    }
    Ok(())
}

impl<W: StateWeights> GameController<W> {
    /// A controller for the given design and weights.
    ///
    /// # Errors
    /// [`H2HinfError::DimensionMismatch`] if the weights are for another number of joints.
    pub fn new(design: Design, weights: W) -> Result<Self, H2HinfError> {
        let n = design.n();
        if weights.n() != n {
            return Err(H2HinfError::DimensionMismatch {
                what: "the weights (joints)",
                expected: n,
                found: weights.n(),
            });
        }
        let m = 2 * n;
        Ok(Self {
            r1: RMatrix::new(design.r1()),
            r2: RMatrix::new(design.r2()),
            cache_xi: weights.new_cache(),
            cache_x: weights.new_cache(),
            design,
            weights,
            n,
            w_xi: WeightBlocks::zeros(n),
            w_x: WeightBlocks::zeros(n),
            pj: vec![PJoint::default(); n],
            sens: vec![[[0.0; 2]; 2]; n],
            sens_fresh: false,
            cot: WeightBlocks::zeros(n),
            dx: vec![0.0; m],
            r1dx: vec![0.0; m],
            r2dx: vec![0.0; m],
            v1x: vec![0.0; m],
            v2x: vec![0.0; m],
            v1xi: vec![0.0; m],
            v2xi: vec![0.0; m],
            u: vec![0.0; n],
            w: vec![0.0; n],
            xi_dot: vec![0.0; m],
            memo_x: vec![f64::NAN; m],
            memo_xi: vec![f64::NAN; m],
        })
    }

    /// The design constants.
    pub fn design(&self) -> &Design {
        &self.design
    }
    /// The weights.
    pub fn weights(&self) -> &W {
        &self.weights
    }
    /// The weights, mutably: for weights that depend on an external context (time, a measured
    /// base pose), set that context here before an evaluation.
    pub fn weights_mut(&mut self) -> &mut W {
        self.forget();
        &mut self.weights
    }

    /// Marks the stored value gradients stale (the weights or their cache may have changed).
    fn forget(&mut self) {
        self.memo_x[0] = f64::NAN;
        self.sens_fresh = false;
    }
    /// Number of joints.
    pub fn n(&self) -> usize {
        self.n
    }
    /// `u*` of eq. (12) at the last evaluation.
    pub fn u(&self) -> &[f64] {
        &self.u
    }
    /// `w*` of eq. (12) at the last evaluation.
    pub fn w(&self) -> &[f64] {
        &self.w
    }
    /// `ξ̇` of eq. (11) at the last evaluation.
    pub fn xi_dot(&self) -> &[f64] {
        &self.xi_dot
    }
    /// `∂V1/∂x` (as a column) at the last evaluation.
    pub fn v1_x(&self) -> &[f64] {
        &self.v1x
    }
    /// `∂V2/∂x` (as a column) at the last evaluation.
    pub fn v2_x(&self) -> &[f64] {
        &self.v2x
    }
    /// `∂V1/∂ξ` (as a column) at the last [`GameController::certify`].
    pub fn v1_xi(&self) -> &[f64] {
        &self.v1xi
    }
    /// `∂V2/∂ξ` (as a column) at the last [`GameController::certify`].
    pub fn v2_xi(&self) -> &[f64] {
        &self.v2xi
    }
    /// The weights' cache of the last evaluation at ξ (left by [`StateWeights::eval`]; the ξ it
    /// belongs to is that of the last `evaluate`, `certify` or `values`, whether or not the
    /// weights there passed the checks).
    pub fn cache_at_xi(&self) -> &W::Cache {
        &self.cache_xi
    }
    /// The weights' cache of the last evaluation at x by [`GameController::certify`] (left by
    /// [`StateWeights::eval_values`]).
    pub fn cache_at_x(&self) -> &W::Cache {
        &self.cache_x
    }

    fn check_dims(&self, x: &[f64], xi: &[f64]) -> Result<(), H2HinfError> {
        for (what, v) in [("the state x", x), ("the extension state xi", xi)] {
            if v.len() != 2 * self.n {
                return Err(H2HinfError::DimensionMismatch {
                    what,
                    expected: 2 * self.n,
                    found: v.len(),
                });
            }
        }
        Ok(())
    }

    /// Everything that depends on (x, ξ) except the pull-backs: weights at ξ, P̄ per joint,
    /// ∂V_i/∂x and the strategies.
    ///
    /// Evaluated once per `(x, ξ)`: a second call with the same arguments (the certificate of
    /// the point just evaluated, say) reuses the results. Allocates nothing.
    fn value_gradients(&mut self, x: &[f64], xi: &[f64]) -> Result<(), H2HinfError> {
        self.check_dims(x, xi)?;
        if self.memo_x[..] == x[..] && self.memo_xi[..] == xi[..] {
            return Ok(());
        }
        self.forget();
        self.compute_value_gradients(x, xi)?;
        self.memo_x.copy_from_slice(x);
        self.memo_xi.copy_from_slice(xi);
        Ok(())
    }

    fn compute_value_gradients(&mut self, x: &[f64], xi: &[f64]) -> Result<(), H2HinfError> {
        let n = self.n;
        self.weights.eval(xi, &mut self.w_xi, &mut self.cache_xi);
        check_weights(&self.design, &self.w_xi)?;
        for j in 0..n {
            self.pj[j] = PJoint::solve(
                &self.design,
                self.w_xi.q1.q11[j],
                self.w_xi.q2.q11[j],
                self.w_xi.q1.q22[j],
                self.w_xi.q2.q22[j],
            );
        }
        for i in 0..2 * n {
            self.dx[i] = x[i] - xi[i];
        }
        self.r1.mul(&self.dx, &mut self.r1dx);
        self.r2.mul(&self.dx, &mut self.r2dx);
        let ig2 = 1.0 / (self.design.gamma() * self.design.gamma());
        for j in 0..n {
            let p = &self.pj[j];
            let (e, v) = (x[j], x[n + j]);
            // ∂V1/∂x = P1(ξ) x - R1 (x - ξ),  ∂V2/∂x = P2(ξ) x + R2 (x - ξ)   (9)
            self.v1x[j] = p.p111 * e + p.p112 * v - self.r1dx[j];
            self.v1x[n + j] = p.p112 * e + p.p122 * v - self.r1dx[n + j];
            self.v2x[j] = p.p211 * e + p.p212 * v + self.r2dx[j];
            self.v2x[n + j] = p.p212 * e + p.p222 * v + self.r2dx[n + j];
            // u* = -g2ᵀ ∂V2/∂xᵀ,  w* = -(1/γ²) g1ᵀ ∂V1/∂xᵀ   (12)
            self.u[j] = -self.v2x[n + j];
            self.w[j] = -ig2 * self.v1x[n + j];
        }
        Ok(())
    }

    /// Cotangents of `½ xᵀ P_i(ξ) x` on the weight entries: `c1·(player-1 sensitivities) +
    /// c2·(player-2 sensitivities)`, at the `(x, ξ)` of the last `value_gradients` (the
    /// sensitivities computed once there, shared by ξ̇ and the certificate).
    fn set_cotangent(&mut self, x: &[f64], c1: f64, c2: f64) {
        let n = self.n;
        if !self.sens_fresh {
            for j in 0..n {
                self.sens[j] = self.pj[j].quadratic_sensitivities(&self.design, x[j], x[n + j]);
            }
            self.sens_fresh = true;
        }
        for j in 0..n {
            let s = self.sens[j];
            let ds1 = c1 * s[0][0] + c2 * s[1][0];
            let ds2 = c1 * s[0][1] + c2 * s[1][1];
            // s1 = q111 + q211, s2 = q122 + q222: both entries of a sum get the same cotangent.
            self.cot.q1.q11[j] = ds1;
            self.cot.q2.q11[j] = ds1;
            self.cot.q1.q22[j] = ds2;
            self.cot.q2.q22[j] = ds2;
            self.cot.q1.q12[j] = 0.0;
            self.cot.q2.q12[j] = 0.0;
        }
    }

    /// Evaluates `u*`, `w*` (12) and `ξ̇` (11) at the state `x = [q̃; q̇]` and extension `ξ`.
    ///
    /// # Errors
    /// [`H2HinfError::DimensionMismatch`] for wrong lengths; [`H2HinfError::WeightNotPsd`] or
    /// [`H2HinfError::AssumptionTwo`] if the weights at ξ cannot be used by Lemma 1 (for a
    /// barrier weight: ξ sits on a pole).
    pub fn evaluate(&mut self, x: &[f64], xi: &[f64]) -> Result<(), H2HinfError> {
        self.value_gradients(x, xi)?;
        // ξ̇ = -κ (∂V2/∂ξ - ∂V1/∂ξ)ᵀ = κ (R1 + R2)(x - ξ) - (κ/2) [xᵀ ∂(P2 - P1)/∂ξ_j x]_j
        self.set_cotangent(x, -1.0, 1.0);
        let kappa = self.design.kappa();
        self.xi_dot.iter_mut().for_each(|v| *v = 0.0);
        self.weights
            .pullback(&self.cache_xi, &self.cot, &mut self.xi_dot);
        for i in 0..2 * self.n {
            self.xi_dot[i] = -kappa * (self.xi_dot[i] - self.r1dx[i] - self.r2dx[i]);
        }
        Ok(())
    }

    /// Value functions `(V1, V2)` of eq. (9) (allocates nothing, but evaluates the weights).
    pub fn values(&mut self, x: &[f64], xi: &[f64]) -> Result<(f64, f64), H2HinfError> {
        self.value_gradients(x, xi)?;
        let n = self.n;
        let (mut xp1x, mut xp2x) = (0.0, 0.0);
        for j in 0..n {
            let p = &self.pj[j];
            let (e, v) = (x[j], x[n + j]);
            xp1x += p.p111 * e * e + 2.0 * p.p112 * e * v + p.p122 * v * v;
            xp2x += p.p211 * e * e + 2.0 * p.p212 * e * v + p.p222 * v * v;
        }
        let d1: f64 = self.dx.iter().zip(&self.r1dx).map(|(a, b)| a * b).sum();
        let d2: f64 = self.dx.iter().zip(&self.r2dx).map(|(a, b)| a * b).sum();
        Ok((0.5 * xp1x - 0.5 * d1, 0.5 * xp2x + 0.5 * d2))
    }
}
