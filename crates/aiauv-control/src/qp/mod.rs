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

mod factor;
mod warm;

use factor::{dot, norm};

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

    /// `1 / ‖g_k‖` of every row.
    fn norms(&mut self, g: &[f64], rows: usize) {
        let n = self.n;
        for k in 0..rows {
            self.inv_norm[k] = 1.0 / norm(&g[k * n..(k + 1) * n]).max(1e-300);
        }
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
}
