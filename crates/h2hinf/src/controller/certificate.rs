//! The certificate of a solution at one state: both inequalities (10), derived and printed, and
//! the value functions (9).

use super::{GameController, check_weights};
use crate::{H2HinfError, StateWeights};

/// Values that certify the solution at one state: the two inequalities (10) in the derived
/// form (consistent with eq. 16 and the substitution of eq. 12) and in the printed form,
/// and the value functions (9).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Certificate {
    /// HJI1 of (10a), derived form; the solution requires `hji1 ≥ 0`.
    pub hji1: f64,
    /// HJI2 of (10b), derived form; the solution requires `hji2 ≤ 0`.
    pub hji2: f64,
    /// HJI1 as printed in the paper (cross term `-½ V1x g2 g2ᵀ V2xᵀ`, last term `V1ξ ξ̇`).
    pub hji1_printed: f64,
    /// HJI2 as printed in the paper (cross term `-½ V2x g2 g2ᵀ V1xᵀ`).
    pub hji2_printed: f64,
    /// `V1(x, ξ)`, eq. (9).
    pub v1: f64,
    /// `V2(x, ξ)`, eq. (9).
    pub v2: f64,
    /// `h1ᵀ h1 = xᵀ Q1(x) x`.
    pub h1_sq: f64,
    /// `h2ᵀ h2 = xᵀ Q2(x) x`.
    pub h2_sq: f64,
}

impl<W: StateWeights> GameController<W> {
    /// Evaluates the strategies (as [`GameController::evaluate`]) and the certificate: both
    /// inequalities (10), in the derived and in the printed form, and the value functions.
    ///
    /// # Errors
    /// As [`GameController::evaluate`], and [`H2HinfError::WeightNotPsd`] if the weights at `x`
    /// are not usable.
    pub fn certify(&mut self, x: &[f64], xi: &[f64]) -> Result<Certificate, H2HinfError> {
        self.value_gradients(x, xi)?;
        let n = self.n;
        // ∂V1/∂ξ = ½ xᵀ ∂P1/∂ξ x + R1 (x - ξ),  ∂V2/∂ξ = ½ xᵀ ∂P2/∂ξ x - R2 (x - ξ)
        self.set_cotangent(x, 1.0, 0.0);
        self.v1xi.copy_from_slice(&self.r1dx);
        self.weights
            .pullback(&self.cache_xi, &self.cot, &mut self.v1xi);
        self.set_cotangent(x, 0.0, 1.0);
        self.v2xi
            .iter_mut()
            .zip(&self.r2dx)
            .for_each(|(g, r)| *g = -r);
        self.weights
            .pullback(&self.cache_xi, &self.cot, &mut self.v2xi);
        let kappa = self.design.kappa();
        for i in 0..2 * n {
            self.xi_dot[i] = -kappa * (self.v2xi[i] - self.v1xi[i]);
        }

        // Only the weights at x enter (10); their derivatives are never pulled back.
        self.weights
            .eval_values(x, &mut self.w_x, &mut self.cache_x);
        check_weights(&self.design, &self.w_x)?;
        let h1_sq = self.w_x.q1.quadratic_form(x);
        let h2_sq = self.w_x.q2.quadratic_form(x);
        let ig2 = 1.0 / (self.design.gamma() * self.design.gamma());
        let (mut a11, mut a22, mut a12, mut v1f, mut v2f) = (0.0, 0.0, 0.0, 0.0, 0.0);
        let (mut xp1x, mut xp2x) = (0.0, 0.0);
        for j in 0..n {
            let (a1, a2) = (self.v1x[n + j], self.v2x[n + j]);
            a11 += a1 * a1;
            a22 += a2 * a2;
            a12 += a1 * a2;
            // f(x) = F x = [q̇; 0]
            v1f += self.v1x[j] * x[n + j];
            v2f += self.v2x[j] * x[n + j];
            let p = &self.pj[j];
            let (e, v) = (x[j], x[n + j]);
            xp1x += p.p111 * e * e + 2.0 * p.p112 * e * v + p.p122 * v * v;
            xp2x += p.p211 * e * e + 2.0 * p.p212 * e * v + p.p222 * v * v;
        }
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| x * y).sum::<f64>();
        let v1xi_dot = dot(&self.v1xi, &self.xi_dot);
        let v2xi_dot = dot(&self.v2xi, &self.xi_dot);
        let common1 = -0.5 * h1_sq - 0.5 * a22 - 0.5 * ig2 * a11 + v1f + v1xi_dot;
        let common2 = 0.5 * h2_sq - 0.5 * a22 + v2f + v2xi_dot;
        Ok(Certificate {
            hji1: common1 - a12,
            hji2: common2 - ig2 * a12,
            hji1_printed: common1 - 0.5 * a12,
            hji2_printed: common2 - 0.5 * a12,
            v1: 0.5 * xp1x - 0.5 * dot(&self.dx, &self.r1dx),
            v2: 0.5 * xp2x + 0.5 * dot(&self.dx, &self.r2dx),
            h1_sq,
            h2_sq,
        })
    }
}
