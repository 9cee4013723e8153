//! The matrix `C(q, ζ)` itself (not only `C ζ`), with `Ṁ − 2C` skew-symmetric.

use super::{Dynamics, axis_index};
use crate::spatial::{JointTransform, ad, ad_matrix};
use nalgebra::Vector6;

impl Dynamics {
    /// The matrix `C(q, ζ)` of (37) (left-hand-side convention, `M ζ̇ + C ζ + D ζ + g = τ`),
    /// row-major `dof × dof` into `out`, at joint angles `q` and generalised velocity
    /// `ζ = (v, ω, q̇)`:
    ///
    /// `C(q, ζ) = Σ_i J_iᵀ ( M_i J̇_i + (M_i ad_{ν_i} − ad_{ν_i}ᵀ M_i) J_i )`,
    ///
    /// with `J_i` the Jacobian of link `i` (`ν_i = J_i ζ`), `J̇_i = Σ_k (∂J_i/∂q_k) q̇_k` its rate
    /// along `q̇`, `M_i` the link inertia (rigid + added mass, with the scale of
    /// [`Dynamics::with_scales`]) and `ad_ν x = ν × x` the motion cross product
    /// ([`crate::spatial::ad`]: `ad_ν = [[ω×, v×], [0, ω×]]` for `ν = (v, ω)`). Because
    /// `ad_ν ν = 0`,
    ///
    /// - `C(q, ζ) ζ = Σ_i J_iᵀ (M_i J̇_i ζ − ad_{ν_i}ᵀ M_i ν_i)`, the Kirchhoff form of MODEL.md,
    ///   i.e. [`Dynamics::c_zeta`] (Munk moments of the added mass included);
    /// - `Ṁ − 2C = Σ_i (J̇_iᵀ M_i J_i − J_iᵀ M_i J̇_i) − 2 Σ_i J_iᵀ (M_i ad_{ν_i} − (M_i ad_{ν_i})ᵀ) J_i`
    ///   is skew-symmetric as a matrix (with `Ṁ = dM(q)/dt = Σ_i (J̇_iᵀ M_i J_i + J_iᵀ M_i J̇_i)`),
    ///   not only along `ζ`;
    /// - `C` is linear in `ζ` (both `J̇_i` and `ad_{ν_i}` are) and in the link inertias, so the
    ///   estimate `M̂ = s M` gives `Ĉ = s C`.
    ///
    /// `C` with these properties is not unique; this is the factorisation above. `J_i` and `J̇_i`
    /// are built by the recursion `J_{i+1} = X_i J_i + s_i e_{6+i}ᵀ`,
    /// `J̇_{i+1} = X_i J̇_i − q̇_i ad_{s_i} J_{i+1}` (`X_i = Ad_{g_i⁻¹}`, `s_i` the joint's unit
    /// twist), in O(n³) work. Needs no prior [`Dynamics::evaluate`] and leaves the results of the
    /// last one untouched. Allocates nothing (workspace in `self`).
    ///
    /// ```
    /// use aiauv_model::{Dynamics, Vehicle};
    /// let mut d = Dynamics::new(Vehicle::paper(-0.0425)).unwrap();
    /// let quat = [0.9, 0.1, -0.3, 0.2];
    /// let q = [0.3, -0.2, 0.5, 0.1, -0.4, 0.2, 0.6, -0.1];
    /// let zeta = [
    ///     0.1, -0.2, 0.3, 0.05, -0.1, 0.2, 0.3, -0.3, 0.2, 0.1, -0.2, 0.4, 0.1, -0.1,
    /// ];
    /// d.evaluate(&quat, &q, &zeta);
    /// let dof = d.dof();
    /// let mut c = vec![0.0; dof * dof];
    /// d.coriolis_matrix(&q, &zeta, &mut c);
    /// let scale = d.c_zeta().iter().fold(0.0f64, |m, v| m.max(v.abs()));
    /// for r in 0..dof {
    ///     let c_zeta_r: f64 = (0..dof).map(|k| c[r * dof + k] * zeta[k]).sum();
    ///     assert!((c_zeta_r - d.c_zeta()[r]).abs() <= 1e-13 * scale);
    /// }
    /// ```
    pub fn coriolis_matrix(&mut self, q: &[f64], zeta: &[f64], out: &mut [f64]) {
        let (nl, dof) = (self.model.vehicle.links.len(), self.model.dof);
        assert_eq!(
            q.len(),
            self.model.n,
            "coriolis_matrix: q has the wrong length"
        );
        assert_eq!(zeta.len(), dof, "coriolis_matrix: ζ has the wrong length");
        assert_eq!(
            out.len(),
            dof * dof,
            "coriolis_matrix: out is not dof × dof"
        );
        out.iter_mut().for_each(|v| *v = 0.0);
        let (jac, jac_dot, n_cols) = (
            &mut self.data.jac,
            &mut self.data.jac_dot,
            &mut self.data.n_cols,
        );
        // Link 1: J = [I_6 0], J̇ = 0.
        for (c, (j, jd)) in jac.iter_mut().zip(jac_dot.iter_mut()).enumerate() {
            *j = Vector6::zeros();
            if c < 6 {
                j[c] = 1.0;
            }
            *jd = Vector6::zeros();
        }
        let mut nu = Vector6::from_column_slice(&zeta[..6]);
        for i in 0..nl {
            // Columns beyond the joints of links 1..=i are zero.
            let m = 6 + i;
            if i >= 1 {
                let axis = self.model.vehicle.axes[i - 1];
                let x = JointTransform::new(axis, q[i - 1], self.model.vehicle.links[i - 1].length);
                let mut s = Vector6::zeros();
                s[axis_index(axis)] = 1.0;
                let qd = zeta[6 + i - 1];
                for c in 0..m - 1 {
                    jac[c] = x.twist_to_child(&jac[c]);
                    jac_dot[c] = x.twist_to_child(&jac_dot[c]) - ad(&s, &jac[c]) * qd;
                }
                // The new column s: ad_s s = 0, and s is constant.
                jac[m - 1] = s;
                jac_dot[m - 1] = Vector6::zeros();
                nu = x.twist_to_child(&nu) + s * qd;
            }
            let mi = &self.model.inertia[i];
            let mad = mi * ad_matrix(&nu);
            let k = mad - mad.transpose();
            for c in 0..m {
                n_cols[c] = mi * jac_dot[c] + k * jac[c];
            }
            for r in 0..m {
                let row = &mut out[r * dof..r * dof + m];
                for (c, o) in row.iter_mut().enumerate() {
                    *o += jac[r].dot(&n_cols[c]);
                }
            }
        }
    }
}
