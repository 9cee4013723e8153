//! The allocation's solves: the thrusters' box program (a QR of `B` for the exact wrench, a QP
//! within the limits), the regularised least squares, and the pseudo-inverse with clipping.

use super::{LS_REGULARISATION, ThrustAllocator};
use crate::ControlError;
use crate::qp::QpError;

impl ThrustAllocator {
    /// `B̃ = B_b W^-½` entry `(r, k)`.
    fn bt(&self, bb: &[f64], r: usize, k: usize) -> f64 {
        bb[r * self.thrusters() + k] / self.weight[k].sqrt()
    }

    /// Programs (A) then (B); whether (A) was feasible.
    pub(super) fn qp(&mut self, bb: &[f64], tau: &[f64; 6]) -> Result<bool, ControlError> {
        if self.exact_program(bb, tau)? {
            return Ok(true);
        }
        self.least_squares(bb, tau)?;
        Ok(false)
    }

    /// The Householder QR of `B̃ᵀ` (m × 6) into `a` (R in its top rows) with `Q` accumulated
    /// in `q`; `false` when `B̃` is rank deficient.
    fn householder_qr(&mut self, bb: &[f64]) -> bool {
        let m = self.thrusters();
        for i in 0..m {
            for j in 0..6 {
                self.a[i * 6 + j] = self.bt(bb, j, i);
            }
            for j in 0..m {
                self.q[i * m + j] = if i == j { 1.0 } else { 0.0 };
            }
        }
        let mut rmax: f64 = 0.0;
        for j in 0..6 {
            let norm = (j..m)
                .map(|i| self.a[i * 6 + j].powi(2))
                .sum::<f64>()
                .sqrt();
            if norm == 0.0 {
                return false;
            }
            let alpha = if self.a[j * 6 + j] > 0.0 { -norm } else { norm };
            for i in j..m {
                self.v[i] = self.a[i * 6 + j];
            }
            self.v[j] -= alpha;
            let vv: f64 = (j..m).map(|i| self.v[i] * self.v[i]).sum();
            for c in j..6 {
                let d: f64 = (j..m).map(|i| self.v[i] * self.a[i * 6 + c]).sum::<f64>() * 2.0 / vv;
                for i in j..m {
                    self.a[i * 6 + c] -= d * self.v[i];
                }
            }
            for r in 0..m {
                let d: f64 = (j..m).map(|i| self.q[r * m + i] * self.v[i]).sum::<f64>() * 2.0 / vv;
                for i in j..m {
                    self.q[r * m + i] -= d * self.v[i];
                }
            }
            rmax = rmax.max(self.a[j * 6 + j].abs());
        }
        !(0..6).any(|j| self.a[j * 6 + j].abs() <= 1e-10 * rmax)
    }

    /// (A) by the null space of `B̃`; `false` when it is infeasible.
    fn exact_program(&mut self, bb: &[f64], tau: &[f64; 6]) -> Result<bool, ControlError> {
        let m = self.thrusters();
        if m < 6 {
            return Ok(false);
        }
        if !self.householder_qr(bb) {
            return Ok(false);
        }
        // f̃_p = Q₁ y with Rᵀ y = τ.
        let mut y = [0.0; 6];
        for j in 0..6 {
            let s: f64 = (0..j).map(|i| self.a[i * 6 + j] * y[i]).sum();
            y[j] = (tau[j] - s) / self.a[j * 6 + j];
        }
        for i in 0..m {
            self.fp[i] = (0..6).map(|j| self.q[i * m + j] * y[j]).sum();
        }
        let nz = m - 6;
        if nz == 0 {
            for k in 0..m {
                if self.fp[k].abs() > self.max_force[k] * self.weight[k].sqrt() * (1.0 + 1e-12) {
                    return Ok(false);
                }
            }
        } else {
            // Rows ±(f̃_p + N z)_k ≥ −f̃_max,k.
            for k in 0..m {
                let lim = self.max_force[k] * self.weight[k].sqrt();
                for c in 0..nz {
                    let n = self.q[k * m + 6 + c];
                    self.g[(2 * k) * nz + c] = n;
                    self.g[(2 * k + 1) * nz + c] = -n;
                }
                self.b[2 * k] = -lim - self.fp[k];
                self.b[2 * k + 1] = -lim + self.fp[k];
            }
            self.lin[..nz].fill(0.0);
            self.h[..nz].fill(1.0);
            let qp = self.exact.as_mut().expect("built for m > 6");
            match qp.solve(
                &self.h[..nz],
                &self.lin[..nz],
                &self.g[..2 * m * nz],
                &self.b,
            ) {
                Ok(z) => {
                    for k in 0..m {
                        self.fp[k] += (0..nz).map(|c| self.q[k * m + 6 + c] * z[c]).sum::<f64>();
                    }
                }
                Err(QpError::Infeasible { .. }) => return Ok(false),
                Err(e) => return Err(ControlError::Allocation(e)),
            }
        }
        for k in 0..m {
            self.force[k] = self.fp[k] / self.weight[k].sqrt();
        }
        self.clip();
        Ok(true)
    }

    /// (B) in `y = Lᵀ f̃`.
    fn least_squares(&mut self, bb: &[f64], tau: &[f64; 6]) -> Result<(), ControlError> {
        let m = self.thrusters();
        // L Lᵀ = B̃ᵀB̃ + ε I (lower, in place).
        for i in 0..m {
            for j in 0..=i {
                let mut s: f64 = (0..6).map(|r| self.bt(bb, r, i) * self.bt(bb, r, j)).sum();
                if i == j {
                    s += LS_REGULARISATION;
                }
                for k in 0..j {
                    s -= self.l[i * m + k] * self.l[j * m + k];
                }
                self.l[i * m + j] = if i == j {
                    s.max(f64::MIN_POSITIVE).sqrt()
                } else {
                    s / self.l[j * m + j]
                };
            }
        }
        // Row k of L⁻ᵀ is (L⁻¹ e_k)ᵀ; c = L⁻¹ B̃ᵀ τ.
        for k in 0..m {
            let row = &mut self.linv_t[k * m..(k + 1) * m];
            row.fill(0.0);
            for i in k..m {
                let e = if i == k { 1.0 } else { 0.0 };
                let s: f64 = (k..i).map(|j| self.l[i * m + j] * row[j]).sum();
                row[i] = (e - s) / self.l[i * m + i];
            }
        }
        for i in 0..m {
            let bt_tau: f64 = (0..6).map(|r| self.bt(bb, r, i) * tau[r]).sum();
            let s: f64 = (0..i).map(|j| self.l[i * m + j] * self.lin[j]).sum();
            self.lin[i] = (bt_tau - s) / self.l[i * m + i];
        }
        for k in 0..m {
            let lim = self.max_force[k] * self.weight[k].sqrt();
            for c in 0..m {
                let v = self.linv_t[k * m + c];
                self.g[(2 * k) * m + c] = v;
                self.g[(2 * k + 1) * m + c] = -v;
            }
            self.b[2 * k] = -lim;
            self.b[2 * k + 1] = -lim;
        }
        self.h.fill(1.0);
        let y = self
            .ls
            .solve(&self.h, &self.lin, &self.g[..2 * m * m], &self.b)
            .map_err(ControlError::Allocation)?;
        for k in 0..m {
            let f: f64 = (0..m).map(|c| self.linv_t[k * m + c] * y[c]).sum();
            self.force[k] = f / self.weight[k].sqrt();
        }
        self.clip();
        Ok(())
    }

    /// The solver meets its rows to rounding; the limits are then made exact.
    fn clip(&mut self) {
        for (f, max) in self.force.iter_mut().zip(&self.max_force) {
            *f = f.clamp(-max, *max);
        }
    }
    /// `f = W⁻¹ B_bᵀ (B_b W⁻¹ B_bᵀ + μ I)⁻¹ τ`, clipped; `μ` = 1e-12 of the trace keeps a
    /// rank-deficient `B_b` solvable (the minimum-norm least-squares solution in the limit).
    pub(super) fn pseudo_inverse(&mut self, bb: &[f64], tau: &[f64; 6]) {
        let m = self.thrusters();
        let mut a = nalgebra::Matrix6::<f64>::zeros();
        for r in 0..6 {
            for c in 0..6 {
                a[(r, c)] = (0..m)
                    .map(|k| bb[r * m + k] * bb[c * m + k] / self.weight[k])
                    .sum();
            }
        }
        let mu = 1e-12 * a.trace().max(1e-300);
        for r in 0..6 {
            a[(r, r)] += mu;
        }
        let y = match a.cholesky() {
            Some(ch) => ch.solve(&nalgebra::Vector6::from_column_slice(tau)),
            None => nalgebra::Vector6::zeros(),
        };
        for k in 0..m {
            self.force[k] = (0..6).map(|r| bb[r * m + k] * y[r]).sum::<f64>() / self.weight[k];
        }
        self.clip();
    }
}
