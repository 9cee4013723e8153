//! A dense, allocation-free solver for the small strictly convex quadratic programs of a safety
//! filter:
//!
//! ```text
//! minimise ½ zᵀ H z − fᵀ z   over z ∈ Rⁿ,   H = diag(h) > 0,
//! subject to g_kᵀ z ≥ b_k,   k = 1..m.
//! ```
//!
//! The dual active-set method of Goldfarb and Idnani (1983): it starts at the unconstrained
//! minimum `z = H⁻¹ f`, adds the most violated constraint at a time, keeps the active constraints'
//! normals factored as `Jᵀ N = [R; 0]` with `J = L⁻ᵀ Q` (`H = L Lᵀ`), and drops a constraint when
//! its multiplier would turn negative. Every iterate is dual feasible; the first primal feasible
//! one is the optimum. Feasibility is judged by checking `G z ≥ b` on the result, not by a flag.

/// Why a program has no solution.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum QpError {
    /// The constraints cannot all hold (constraint `row` is the one that could not be added).
    #[error("the constraints are infeasible (row {row} could not be satisfied)")]
    Infeasible {
        /// The row.
        row: usize,
    },
    /// The iteration budget ran out.
    #[error("the QP solver used its {iterations} iterations")]
    IterationLimit {
        /// The budget.
        iterations: usize,
    },
    /// Sizes that do not match the solver's.
    #[error("the QP has {found} {what}; the solver was built for {expected}")]
    Size {
        /// Which size.
        what: &'static str,
        /// The solver's.
        expected: usize,
        /// Given.
        found: usize,
    },
}

/// Workspace for programs with `n` variables and up to `m` constraints. Allocates only in
/// [`DenseQp::new`].
#[derive(Debug, Clone)]
pub struct DenseQp {
    n: usize,
    m: usize,
    /// `J`, n × n, column-major by index `j * n + i`.
    j: Vec<f64>,
    /// `R`, upper triangular, column-major `j * n + i`.
    r: Vec<f64>,
    z: Vec<f64>,
    lambda: Vec<f64>,
    active: Vec<usize>,
    is_active: Vec<bool>,
    d: Vec<f64>,
    zdir: Vec<f64>,
    rdir: Vec<f64>,
    multipliers: Vec<f64>,
    /// `1 / ‖g_k‖` of each row of the current program.
    inv_norm: Vec<f64>,
    iterations: usize,
    /// Iterations of the last [`DenseQp::solve`] or [`DenseQp::solve_warm`] in all, the warm
    /// attempts that were given up included.
    work: usize,
    /// A cap on the iterations of one solve (beside the size-based budget).
    max_iterations: usize,
}

impl DenseQp {
    /// A solver for `n` variables and at most `m` constraint rows.
    pub fn new(n: usize, m: usize) -> Self {
        Self {
            n,
            m,
            j: vec![0.0; n * n],
            r: vec![0.0; n * n],
            z: vec![0.0; n],
            lambda: vec![0.0; n],
            active: Vec::with_capacity(n),
            is_active: vec![false; m],
            d: vec![0.0; n],
            zdir: vec![0.0; n],
            rdir: vec![0.0; n],
            multipliers: vec![0.0; m],
            inv_norm: vec![0.0; m],
            iterations: 0,
            work: 0,
            max_iterations: usize::MAX,
        }
    }

    /// The solution of the last [`DenseQp::solve`].
    pub fn solution(&self) -> &[f64] {
        &self.z
    }

    /// The multiplier of every row at the last solution (zero for inactive rows).
    pub fn multipliers(&self) -> &[f64] {
        &self.multipliers
    }

    /// The rows active at the end of the last solve, in the order they entered: at the optimum,
    /// or, after [`QpError::Infeasible`], those that held when the failing row could not be added
    /// (the rows it conflicts with).
    pub fn active_rows(&self) -> &[usize] {
        &self.active
    }

    /// Caps the iterations of every call of [`DenseQp::solve`] or [`DenseQp::solve_warm`] at
    /// `k`, counted as [`DenseQp::work`] (the warm attempts given up included; beside the
    /// budget of `10 (rows + n) + 20` for each attempt): past it the call ends with
    /// [`QpError::IterationLimit`], so the work of one call is bounded.
    pub fn set_max_iterations(&mut self, k: usize) {
        self.max_iterations = k;
    }

    /// Iterations (constraints added or dropped) of the last solve.
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// Iterations of the last [`DenseQp::solve`] or [`DenseQp::solve_warm`] in all: with a warm
    /// start, those of the attempts given up as well as those of the solve that stood (the
    /// call's work, where [`DenseQp::iterations`] is the last solve's).
    pub fn work(&self) -> usize {
        self.work
    }

    /// Solves the program with diagonal `h` (n), linear term `f` (n), and the rows of `g`
    /// (`rows` × n, row-major) with right-hand sides `b` (`rows`). Allocates nothing.
    ///
    /// # Errors
    /// [`QpError::Infeasible`] when the constraints cannot all hold, [`QpError::Size`] for sizes
    /// beyond the workspace, [`QpError::IterationLimit`] (never seen in tests).
    pub fn solve(&mut self, h: &[f64], f: &[f64], g: &[f64], b: &[f64]) -> Result<&[f64], QpError> {
        self.work = 0;
        self.solve_cold(h, f, g, b)
    }

    /// [`DenseQp::solve`] without resetting [`DenseQp::work`].
    fn solve_cold(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
    ) -> Result<&[f64], QpError> {
        let (n, rows) = (self.n, b.len());
        for (what, expected, found) in [
            ("variables", n, h.len()),
            ("linear terms", n, f.len()),
            ("constraint entries", rows * n, g.len()),
        ] {
            if expected != found {
                return Err(QpError::Size {
                    what,
                    expected,
                    found,
                });
            }
        }
        if rows > self.m {
            return Err(QpError::Size {
                what: "rows",
                expected: self.m,
                found: rows,
            });
        }
        self.start(h, f, rows);
        let budget = 10 * (rows + n) + 20;
        self.norms(g, rows);
        self.iterate(g, b, budget)
    }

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

    /// `1 / ‖g_k‖` of every row.
    fn norms(&mut self, g: &[f64], rows: usize) {
        let n = self.n;
        for k in 0..rows {
            self.inv_norm[k] = 1.0 / norm(&g[k * n..(k + 1) * n]).max(1e-300);
        }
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

    /// The dual method from the present (dual feasible) iterate: the most violated row enters
    /// until none is; the multipliers of the active rows are then recorded.
    fn iterate(&mut self, g: &[f64], b: &[f64], budget: usize) -> Result<&[f64], QpError> {
        let (n, rows) = (self.n, b.len());
        let row = |k: usize| &g[k * n..(k + 1) * n];
        loop {
            // The most violated constraint (scaled by its normal's length).
            let mut worst = (usize::MAX, -1e-12);
            for k in 0..rows {
                if self.is_active[k] {
                    continue;
                }
                let s = (dot(row(k), &self.z) - b[k]) * self.inv_norm[k];
                if s < worst.1 {
                    worst = (k, s);
                }
            }
            let p = worst.0;
            if p == usize::MAX {
                break;
            }
            self.add_violated(row(p), b[p], p, budget)?;
        }
        for (slot, &k) in self.active.iter().enumerate() {
            self.multipliers[k] = self.lambda[slot];
        }
        Ok(&self.z)
    }

    /// The unconstrained minimum and an empty active set.
    fn start(&mut self, h: &[f64], f: &[f64], rows: usize) {
        let n = self.n;
        self.j.fill(0.0);
        for i in 0..n {
            self.z[i] = f[i] / h[i];
            self.j[i * n + i] = 1.0 / h[i].sqrt();
        }
        self.active.clear();
        self.is_active[..rows].fill(false);
        self.multipliers[..rows].fill(0.0);
        self.iterations = 0;
    }

    /// Steps until the violated row `p` is active (dropping rows whose multipliers would turn
    /// negative on the way).
    fn add_violated(
        &mut self,
        gp: &[f64],
        bp: f64,
        p: usize,
        budget: usize,
    ) -> Result<(), QpError> {
        let n = self.n;
        let mut u_plus = 0.0;
        loop {
            self.iterations += 1;
            self.work += 1;
            if self.work > self.max_iterations {
                return Err(QpError::IterationLimit {
                    iterations: self.max_iterations,
                });
            }
            if self.iterations > budget {
                return Err(QpError::IterationLimit { iterations: budget });
            }
            let q = self.active.len();
            self.directions(gp);
            // The partial step: the largest before an active multiplier reaches zero.
            let mut t1 = (f64::INFINITY, usize::MAX);
            for a in 0..q {
                if self.rdir[a] > 0.0 {
                    let t = self.lambda[a] / self.rdir[a];
                    if t < t1.0 {
                        t1 = (t, a);
                    }
                }
            }
            // The full step: onto the constraint.
            let curv = dot(&self.zdir, gp);
            let scale = dot(gp, gp).sqrt() * norm(&self.zdir);
            let t2 = if curv > 1e-14 * scale.max(1e-300) {
                (bp - dot(gp, &self.z)) / curv
            } else {
                f64::INFINITY
            };
            let t = t1.0.min(t2);
            if !t.is_finite() {
                return Err(QpError::Infeasible { row: p });
            }
            for a in 0..q {
                self.lambda[a] -= t * self.rdir[a];
            }
            u_plus += t;
            if t2.is_finite() {
                for i in 0..n {
                    self.z[i] += t * self.zdir[i];
                }
            }
            if t == t2 {
                self.push(p, u_plus);
                return Ok(());
            }
            self.drop_active(t1.1);
        }
    }

    /// `d = Jᵀ g_p`, the primal direction `J₂ d₂` and the dual direction `R⁻¹ d₁`.
    fn directions(&mut self, gp: &[f64]) {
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
    fn push(&mut self, p: usize, u: f64) {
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
    fn drop_active(&mut self, l: usize) {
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

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}
