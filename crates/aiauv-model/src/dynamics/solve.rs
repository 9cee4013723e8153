//! The forward dynamics: the Cholesky factor of `M`, solves with it, the joint block of `M⁻¹`
//! and its Schur complement, and the thrusters' generalised forces.

use super::{Dynamics, axis_index};
use crate::ModelError;
use nalgebra::Vector6;

impl Dynamics {
    /// Cholesky factor of `M` into the workspace.
    fn factor(&mut self) -> Result<(), ModelError> {
        self.data.chol.copy_from_slice(&self.data.m);
        crate::linalg::cholesky_in_place(&mut self.data.chol, self.model.dof).map_err(
            |(j, value)| ModelError::NotPositive {
                field: format!("pivot {j} of the mass matrix"),
                value,
            },
        )
    }

    fn solve_in_place(&self, b: &mut [f64]) {
        crate::linalg::cholesky_solve(&self.data.chol, self.model.dof, b);
    }

    /// Forward dynamics at the last evaluation: `ζ̇ = M⁻¹ (τ - Cζ - Dζ - g)` with the generalised
    /// force `τ` (length `6 + n`), plus `f_c` after [`Dynamics::evaluate_in_current`] in a
    /// current. Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if `M` is not numerically positive definite.
    pub fn forward(&mut self, tau: &[f64], zeta_dot: &mut [f64]) -> Result<(), ModelError> {
        self.factor()?;
        for i in 0..self.model.dof {
            zeta_dot[i] = tau[i] - self.data.cz[i] - self.data.dz[i] - self.data.gz[i];
        }
        if self.data.current_on {
            for i in 0..self.model.dof {
                zeta_dot[i] += self.data.az[i];
            }
        }
        self.solve_in_place(zeta_dot);
        Ok(())
    }

    /// Solves `M x = b` in place with `M` of the last evaluation (after [`Dynamics::forward`] or
    /// [`Dynamics::factorize`]).
    pub fn solve(&self, b: &mut [f64]) {
        self.solve_in_place(b);
    }

    /// Factorises `M` of the last evaluation.
    ///
    /// # Errors
    /// As [`Dynamics::forward`].
    pub fn factorize(&mut self) -> Result<(), ModelError> {
        self.factor()
    }

    /// The lower-right `n × n` block of `M⁻¹` (row-major into `out`), after [`Dynamics::factorize`].
    pub fn minv_qq(&mut self, out: &mut [f64]) {
        let n = self.model.n;
        for j in 0..n {
            self.data.tmp.iter_mut().for_each(|v| *v = 0.0);
            self.data.tmp[6 + j] = 1.0;
            let mut t = std::mem::take(&mut self.data.tmp);
            self.solve_in_place(&mut t);
            for i in 0..n {
                out[i * n + j] = t[6 + i];
            }
            self.data.tmp = t;
        }
    }

    /// The Schur complement `S = M_qq - M_qb M_bb⁻¹ M_bq` of the base block of `M` (row-major
    /// `n × n` into `out`), at the last evaluation. `S⁻¹` is the lower-right block of `M⁻¹`, so
    /// `M_inv,q⁻¹ = S` needs no inversion. Allocates nothing.
    ///
    /// # Errors
    /// [`ModelError::NotPositive`] if the base block is singular.
    pub fn joint_schur_complement(&self, out: &mut [f64]) -> Result<(), ModelError> {
        let (d, n) = (self.model.dof, self.model.n);
        let mbb = nalgebra::Matrix6::from_fn(|a, b| self.data.m[a * d + b]);
        let ch = mbb.cholesky().ok_or_else(|| ModelError::NotPositive {
            field: "base block of the mass matrix".into(),
            value: 0.0,
        })?;
        for j in 0..n {
            let col = Vector6::from_fn(|a, _| self.data.m[a * d + 6 + j]);
            let z = ch.solve(&col);
            for i in 0..n {
                let mut s = self.data.m[(6 + i) * d + 6 + j];
                for a in 0..6 {
                    s -= self.data.m[(6 + i) * d + a] * z[a];
                }
                out[i * n + j] = s;
            }
        }
        Ok(())
    }

    /// `S x` with `S = M_qq - M_qb M_bb⁻¹ M_bq`, from the Cholesky factor of the last
    /// [`Dynamics::factorize`]: the joint block `L_qq` of `L` satisfies `S = L_qq L_qqᵀ`, so no
    /// further factorisation is needed. Allocates nothing.
    pub fn apply_joint_schur(&self, x: &[f64], out: &mut [f64]) {
        let (d, n) = (self.model.dof, self.model.n);
        let l = |i: usize, j: usize| self.data.chol[(6 + i) * d + 6 + j];
        // t = L_qqᵀ x, then out = L_qq t.
        for i in 0..n {
            out[i] = (i..n).map(|k| l(k, i) * x[k]).sum();
        }
        for i in (0..n).rev() {
            out[i] = (0..=i).map(|k| l(i, k) * out[k]).sum();
        }
    }

    /// `B(q)`: column `k` is the generalised force of a unit thrust of thruster `k`
    /// (row-major `dof × m` into `out`). Uses the transforms of the last evaluation, and is
    /// computed once for them. Allocates nothing.
    pub fn thruster_matrix(&mut self, out: &mut [f64]) {
        if !self.data.thrusters_b_current {
            let mut b = std::mem::take(&mut self.data.thrusters_b);
            self.compute_thruster_matrix(&mut b);
            self.data.thrusters_b = b;
            self.data.thrusters_b_current = true;
        }
        out[..self.data.thrusters_b.len()].copy_from_slice(&self.data.thrusters_b);
    }

    fn compute_thruster_matrix(&self, out: &mut [f64]) {
        let m = self.model.vehicle.thrusters.len();
        let d = self.model.dof;
        for (k, t) in self.model.vehicle.thrusters.iter().enumerate() {
            let mo = t.position.cross(&t.direction);
            let mut f = Vector6::new(
                t.direction.x,
                t.direction.y,
                t.direction.z,
                mo.x,
                mo.y,
                mo.z,
            );
            for row in 0..d {
                out[row * m + k] = 0.0;
            }
            let mut i = t.link;
            while i > 0 {
                out[(6 + i - 1) * m + k] = f[axis_index(self.model.vehicle.axes[i - 1])];
                f = self.data.x[i].wrench_to_parent(&f);
                i -= 1;
            }
            for a in 0..6 {
                out[a * m + k] = f[a];
            }
        }
    }
}
