//! The warm start: the previous active set forced onto the new program row by row, kept only when
//! the result is optimal (primal feasible, stationary, multipliers non-negative); otherwise the
//! solve is cold.

use super::factor::{dot, norm};
use super::{DenseQp, QpError};

impl DenseQp {
    /// [`DenseQp::solve`] started from a guess of the active set (`guess`, row indices; e.g. the
    /// previous call's [`DenseQp::active_rows`]): the guessed rows are first made active as
    /// equalities (a full step onto each, whatever its sign; rows dependent on those already
    /// active are passed over), and when their multipliers are all non-negative the iterate is
    /// dual feasible, the invariant of the dual method, which then goes on as from a cold start
    /// (most violated row first). A guess whose multipliers are not all non-negative is tried
    /// once more without those rows, then dropped: the solve starts cold. On exit the solution
    /// is verified against the optimality conditions (stationarity `Hz − f − Gᵀλ = 0` to
    /// rounding, `λ ≥ 0`); a warm solve that fails them, or fails at all, is repeated cold, so
    /// the result is the cold solve's to rounding (the program is strictly convex: its minimiser
    /// is unique). Allocates nothing.
    ///
    /// Returns whether the warm start was kept (`false`: the solve was cold).
    ///
    /// # Errors
    /// As [`DenseQp::solve`] (from the cold solve when the warm one failed).
    pub fn solve_warm(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
        guess: &[usize],
    ) -> Result<bool, QpError> {
        let (n, rows) = (self.n, b.len());
        self.work = 0;
        if h.len() != n || f.len() != n || g.len() != rows * n || rows > self.m || guess.is_empty()
        {
            return self.solve_cold(h, f, g, b).map(|_| false);
        }
        let budget = 10 * (rows + n) + 20;
        self.norms(g, rows);
        let mut excluded = 0usize;
        for attempt in 0..2 {
            self.start(h, f, rows);
            let mut negative = false;
            for (slot, &k) in guess.iter().enumerate() {
                if k >= rows || self.is_active[k] || (attempt == 1 && self.excluded(slot, excluded))
                {
                    continue;
                }
                self.force(&g[k * n..(k + 1) * n], b[k], k);
            }
            for a in 0..self.active.len() {
                if self.lambda[a] < 0.0 {
                    negative = true;
                }
            }
            if !negative {
                if self.iterate(g, b, budget).is_ok() && self.stationary(h, f, g) {
                    return Ok(true);
                }
                break;
            }
            if attempt == 0 {
                // The guessed rows whose multipliers came out negative (up to 64 of them).
                excluded = 0;
                for (slot, &k) in guess.iter().enumerate().take(64) {
                    if let Some(a) = self.active.iter().position(|&r| r == k)
                        && self.lambda[a] < 0.0
                    {
                        excluded |= 1 << slot;
                    }
                }
                if excluded == 0 {
                    break;
                }
            }
        }
        self.solve_cold(h, f, g, b).map(|_| false)
    }

    /// Whether slot `slot` of a guess is among the `excluded` (a bit set of the first 64).
    fn excluded(&self, slot: usize, excluded: usize) -> bool {
        slot < 64 && excluded & (1 << slot) != 0
    }

    /// Makes row `p` active as an equality: the full step onto it along the direction that keeps
    /// the active rows, whatever its sign (the multipliers of the equality-constrained program
    /// follow). A row dependent on the active ones (no such direction) is left out.
    fn force(&mut self, gp: &[f64], bp: f64, p: usize) {
        self.iterations += 1;
        self.work += 1;
        self.directions(gp);
        let curv = dot(&self.zdir, gp);
        let scale = dot(gp, gp).sqrt() * norm(&self.zdir);
        if !(curv > 1e-14 * scale.max(1e-300)) {
            return;
        }
        let n = self.n;
        let q = self.active.len();
        let t = (bp - dot(gp, &self.z)) / curv;
        for a in 0..q {
            self.lambda[a] -= t * self.rdir[a];
        }
        for i in 0..n {
            self.z[i] += t * self.zdir[i];
        }
        self.push(p, t);
    }

    /// Stationarity of the last solution, `H z − f − Gᵀλ = 0`, to rounding relative to the size
    /// of its terms, with `λ ≥ 0`.
    fn stationary(&self, h: &[f64], f: &[f64], g: &[f64]) -> bool {
        let n = self.n;
        for i in 0..n {
            let (mut s, mut size) = (
                h[i] * self.z[i] - f[i],
                (h[i] * self.z[i]).abs() + f[i].abs(),
            );
            for (slot, &k) in self.active.iter().enumerate() {
                let t = g[k * n + i] * self.lambda[slot];
                s -= t;
                size += t.abs();
            }
            if !(s.abs() <= 1e-9 * (1.0 + size)) {
                return false;
            }
        }
        self.active.iter().all(|&k| self.multipliers[k] >= 0.0)
    }
}
