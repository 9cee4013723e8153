//! The feedback linearisation (41) of the AIAUV to the double integrator (13), with its sign
//! corrected (MODEL.md):
//!
//! ```text
//! τ_q = M̂_inv,q⁻¹ ( v - [0 I] M̂⁻¹ (B τ_thr - Ĉζ - D̂ζ - g) )
//! ```
//!
//! `v` is the virtual input (the game's `u*`, plus a feed-forward `q̈_d` when tracking), `M̂`, `Ĉ`,
//! `D̂` the controller's estimates, `g` and `B` known exactly (Remark 3). With exact estimates the
//! joints then obey `q̈ = v`; with inexact ones `q̈ = v + w`, `w` the mismatch of (42).
//!
//! `M̂_inv,q⁻¹`, the inverse of the joint block of `M̂⁻¹`, is the Schur complement
//! `S = M̂_qq - M̂_qb M̂_bb⁻¹ M̂_bq`, taken from the Cholesky factor of `M̂` (no second
//! factorisation). The torques are affine in `v`: `τ_q = S v + τ_0` with `τ_0 = -S [0 I] M̂⁻¹ r`.

use crate::Dynamics;

/// Workspace of the feedback linearisation (41) for one vehicle. Allocates only in
/// [`FeedbackLinearisation::new`].
///
/// ```
/// use aiauv_model::{Dynamics, FeedbackLinearisation, Vehicle};
/// // Exact estimates: the torques (41) for v give q̈ = v on the plant itself.
/// let mut plant = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
/// let (n, dof) = (plant.n(), plant.dof());
/// let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.3, -0.1];
/// let zeta: Vec<f64> = (0..dof).map(|i| 0.05 * (i as f64 - 5.0)).collect();
/// plant.evaluate(&[1.0, 0.0, 0.0, 0.0], &q, &zeta);
/// plant.factorize().unwrap();
/// let mut fl = FeedbackLinearisation::new(&plant);
/// let v = [1.0, -2.0, 0.5, 0.0, 0.3, -0.7, 2.0, 0.1];
/// let mut tau_q = vec![0.0; n];
/// fl.torques(&mut plant, &v, &[], &mut tau_q);
/// let mut tau = vec![0.0; dof];
/// tau[6..].copy_from_slice(&tau_q);
/// let mut acc = vec![0.0; dof];
/// plant.forward(&tau, &mut acc).unwrap();
/// for i in 0..n {
///     assert!((acc[6 + i] - v[i]).abs() < 1e-10);
/// }
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackLinearisation {
    r: Vec<f64>,
    tmp: Vec<f64>,
    b: Vec<f64>,
}

impl FeedbackLinearisation {
    /// Buffers for the vehicle of `model`.
    pub fn new(model: &Dynamics) -> Self {
        let (n, dof, m) = (model.n(), model.dof(), model.vehicle().thrusters.len());
        Self {
            r: vec![0.0; dof],
            tmp: vec![0.0; n],
            b: vec![0.0; dof * m],
        }
    }

    /// The joint torques (41) for the virtual input `v` (n) and the thruster forces `thrust`
    /// (one per thruster, or empty for none), into `tau_q` (n).
    ///
    /// `model` is the controller's estimate (`M̂`, `Ĉ`, `D̂`; [`Dynamics::with_scales`] builds
    /// the paper's `M̂ = s M`), already evaluated at the measured state
    /// ([`Dynamics::evaluate`]) and factorised ([`Dynamics::factorize`]). Allocates nothing.
    pub fn torques(&mut self, model: &mut Dynamics, v: &[f64], thrust: &[f64], tau_q: &mut [f64]) {
        self.residual(model, thrust);
        let n = model.n();
        for i in 0..n {
            self.tmp[i] = v[i] - self.r[6 + i];
        }
        model.apply_joint_schur(&self.tmp, tau_q);
    }

    /// `τ_0` of `τ_q = S v + τ_0` (the torques for `v = 0`) into `tau0`, and `S` row-major into
    /// `s` (n × n): the affine map from the virtual input to the joint torques, at the state of
    /// the last evaluation (for constraints on the torques, say). Allocates nothing.
    ///
    /// # Errors
    /// [`crate::ModelError::NotPositive`] if the base block of `M̂` is singular.
    pub fn affine_map(
        &mut self,
        model: &mut Dynamics,
        thrust: &[f64],
        s: &mut [f64],
        tau0: &mut [f64],
    ) -> Result<(), crate::ModelError> {
        self.residual(model, thrust);
        let n = model.n();
        for i in 0..n {
            self.tmp[i] = -self.r[6 + i];
        }
        model.apply_joint_schur(&self.tmp, tau0);
        model.joint_schur_complement(s)
    }

    /// `T = ∂τ_q/∂τ_thr` of (41), row-major into `t` (n × thrusters): the torques change by
    /// `T δ` when the thrusters push `δ` more, for the same `v` (`T = −S [0 I] M̂⁻¹ B`), at the
    /// state of the last evaluation. With it `τ_q = S v + τ_0 + T (τ_thr − τ_thr,0)`, `τ_0` that of
    /// the thrust `τ_thr,0` given to [`FeedbackLinearisation::affine_map`]. Allocates nothing.
    pub fn thrust_map(&mut self, model: &mut Dynamics, t: &mut [f64]) {
        let (n, dof, m) = (model.n(), model.dof(), model.vehicle().thrusters.len());
        model.thruster_matrix(&mut self.b);
        for k in 0..m {
            for i in 0..dof {
                self.r[i] = self.b[i * m + k];
            }
            model.solve(&mut self.r);
            for i in 0..n {
                self.tmp[i] = -self.r[6 + i];
            }
            // The column into r's first n entries (free after the solve was read).
            let (col, _) = self.r.split_at_mut(n);
            model.apply_joint_schur(&self.tmp, col);
            for i in 0..n {
                t[i * m + k] = col[i];
            }
        }
    }

    /// `r ← M̂⁻¹ (B τ_thr - Ĉζ - D̂ζ - g)`.
    fn residual(&mut self, model: &mut Dynamics, thrust: &[f64]) {
        let dof = model.dof();
        let m = thrust.len();
        let thrusting = thrust.iter().any(|f| *f != 0.0);
        if thrusting {
            model.thruster_matrix(&mut self.b);
        }
        for i in 0..dof {
            let mut s = -model.c_zeta()[i] - model.d_zeta()[i] - model.g()[i];
            if thrusting {
                for k in 0..m {
                    s += self.b[i * m + k] * thrust[k];
                }
            }
            self.r[i] = s;
        }
        model.solve(&mut self.r);
    }
}
