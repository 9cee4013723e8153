//! The active set's factorisation `Jᵀ N = [R; 0]`: the step directions, and its update when a
//! row is added (Givens rotations onto `R`) or dropped.

use super::DenseQp;

impl DenseQp {
    /// `d = Jᵀ g_p`, the primal direction `J₂ d₂` and the dual direction `R⁻¹ d₁`.
    pub(super) fn directions(&mut self, gp: &[f64]) {
        let n = self.n;
        let q = self.active.len();
        for c in 0..n {
            self.d[c] = (0..n).map(|i| self.j[c * n + i] * gp[i]).sum();
        }
        for i in 0..n {
            self.zdir[i] = (q..n).map(|c| self.j[c * n + i] * self.d[c]).sum();
        }
        for a in (0..q).rev() {
            let s: f64 = (a + 1..q).map(|c| self.r[c * n + a] * self.rdir[c]).sum();
            self.rdir[a] = (self.d[a] - s) / self.r[a * n + a];
        }
    }

    /// Adds row `p` with multiplier `u` to the active set: rotations zero `d[q+1..]`, and `d[..=q]`
    /// becomes the new column of `R`.
    pub(super) fn push(&mut self, p: usize, u: f64) {
        let n = self.n;
        let q = self.active.len();
        for c in (q + 1..n).rev() {
            let (a, b) = (self.d[c - 1], self.d[c]);
            if b == 0.0 {
                continue;
            }
            let rho = a.hypot(b);
            let (cs, sn) = (a / rho, b / rho);
            self.d[c - 1] = rho;
            self.d[c] = 0.0;
            for i in 0..n {
                let (x, y) = (self.j[(c - 1) * n + i], self.j[c * n + i]);
                self.j[(c - 1) * n + i] = cs * x + sn * y;
                self.j[c * n + i] = -sn * x + cs * y;
            }
        }
        for a in 0..=q {
            self.r[q * n + a] = self.d[a];
        }
        self.lambda[q] = u;
        self.active.push(p);
        self.is_active[p] = true;
    }

    /// Drops active slot `l`: its column leaves `R`, rotations restore the triangle, and the same
    /// rotations act on the columns of `J`.
    pub(super) fn drop_active(&mut self, l: usize) {
        let n = self.n;
        let q = self.active.len();
        self.is_active[self.active[l]] = false;
        self.active.remove(l);
        for a in l..q - 1 {
            self.lambda[a] = self.lambda[a + 1];
            for i in 0..n {
                self.r[a * n + i] = self.r[(a + 1) * n + i];
            }
        }
        for a in l..q - 1 {
            let (x, y) = (self.r[a * n + a], self.r[a * n + a + 1]);
            let rho = x.hypot(y);
            if rho == 0.0 {
                continue;
            }
            let (cs, sn) = (x / rho, y / rho);
            for c in a..q - 1 {
                let (u, v) = (self.r[c * n + a], self.r[c * n + a + 1]);
                self.r[c * n + a] = cs * u + sn * v;
                self.r[c * n + a + 1] = -sn * u + cs * v;
            }
            for i in 0..n {
                let (u, v) = (self.j[a * n + i], self.j[(a + 1) * n + i]);
                self.j[a * n + i] = cs * u + sn * v;
                self.j[(a + 1) * n + i] = -sn * u + cs * v;
            }
        }
    }
}

pub(super) fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

pub(super) fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}
