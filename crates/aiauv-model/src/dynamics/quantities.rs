//! Quantities of the last evaluation for checks and tools: the total momentum and the kinetic
//! energy (conservation tests), the joint torques of an inverse-dynamics call, and the link
//! Jacobians `J_i`.

use super::{Dynamics, axis_index};
use crate::ModelError;
use nalgebra::{DMatrix, Vector3, Vector6};

impl Dynamics {
    /// Total momentum (rigid + added mass) in the inertial frame: `(P, L)` with `L` about the
    /// inertial origin, for base position `p` and the state of the last evaluation.
    pub fn momentum_world(&self, p: &Vector3<f64>, zeta: &[f64]) -> (Vector3<f64>, Vector3<f64>) {
        let d = self.model.dof;
        let mut h = [0.0; 6];
        for (a, ha) in h.iter_mut().enumerate() {
            *ha = (0..d).map(|b| self.data.m[a * d + b] * zeta[b]).sum();
        }
        let r = self.data.world[0];
        let pw = r * Vector3::new(h[0], h[1], h[2]);
        let lw = r * Vector3::new(h[3], h[4], h[5]) + p.cross(&pw);
        (pw, lw)
    }

    /// Kinetic energy `½ ζᵀ M ζ` of the last evaluation.
    pub fn kinetic_energy(&self, zeta: &[f64]) -> f64 {
        let d = self.model.dof;
        let mut e = 0.0;
        for a in 0..d {
            for b in 0..d {
                e += zeta[a] * self.data.m[a * d + b] * zeta[b];
            }
        }
        0.5 * e
    }

    /// Joint torques that give the joint accelerations `qdd` at the state of the last evaluation
    /// with no thrust (in the current of the last evaluation, if any), and the resulting base
    /// acceleration (floating-base inverse dynamics:
    /// `M_bb v̇_b = -(M_bq q̈ + h_b)`, `τ_q = M_qb v̇_b + M_qq q̈ + h_q`). Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if the base block of `M` is singular.
    pub fn joint_torques_for(
        &self,
        qdd: &[f64],
        tau_q: &mut [f64],
        base_acc: &mut [f64],
    ) -> Result<(), ModelError> {
        let (d, n) = (self.model.dof, self.model.n);
        let mbb = nalgebra::Matrix6::from_fn(|a, b| self.data.m[a * d + b]);
        let mut rhs = Vector6::zeros();
        for a in 0..6 {
            let mut s = self.data.cz[a] + self.data.dz[a] + self.data.gz[a];
            if self.data.current_on {
                s -= self.data.az[a];
            }
            for j in 0..n {
                s += self.data.m[a * d + 6 + j] * qdd[j];
            }
            rhs[a] = -s;
        }
        let ch = mbb.cholesky().ok_or_else(|| ModelError::NotPositive {
            field: "base block of the mass matrix".into(),
            value: 0.0,
        })?;
        let ab = ch.solve(&rhs);
        base_acc.copy_from_slice(ab.as_slice());
        for i in 0..n {
            let r = 6 + i;
            let mut s = self.data.cz[r] + self.data.dz[r] + self.data.gz[r];
            if self.data.current_on {
                s -= self.data.az[r];
            }
            for a in 0..6 {
                s += self.data.m[r * d + a] * ab[a];
            }
            for j in 0..n {
                s += self.data.m[r * d + 6 + j] * qdd[j];
            }
            tau_q[i] = s;
        }
        Ok(())
    }

    /// The link Jacobians `J_i` (6 × dof) at `q`, from their definition (diagnostics; allocates).
    pub fn jacobians(&mut self, q: &[f64]) -> Vec<DMatrix<f64>> {
        self.kinematics(q);
        let nl = self.model.vehicle.links.len();
        let mut out = Vec::with_capacity(nl);
        let mut j = DMatrix::zeros(6, self.model.dof);
        for a in 0..6 {
            j[(a, a)] = 1.0;
        }
        out.push(j.clone());
        for i in 1..nl {
            let ad = self.data.x[i].to_transform().ad_inv_matrix();
            let mut next = DMatrix::from_fn(6, 6, |r, c| ad[(r, c)]) * &j;
            next[(axis_index(self.model.vehicle.axes[i - 1]), 6 + i - 1)] += 1.0;
            out.push(next.clone());
            j = next;
        }
        out
    }
}
