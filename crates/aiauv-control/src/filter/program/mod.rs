//! The filter's quadratic program with a slack per row, added only where a row cannot hold.
//!
//! ```text
//! minimise ½ zᵀ H z − fᵀ z + Σ_{k relaxed} (ρ_k s_k + ½ s_k²)
//! subject to   g_k z + s_k ≥ b_k  (relaxed rows),   g_k z ≥ b_k  (every other row),   s ≥ 0,
//! ```
//!
//! `z` the inputs (joint accelerations `u`, thrust changes `δ`). It is first solved with every
//! row hard: the usual case, and then exactly the program without slacks. When the rows cannot
//! all hold, the solver names the row it could not add and the rows that held against it
//! ([`DenseQp::active_rows`]); those that may relax (contacts, joint limits — never a torque or a
//! thrust bound) get a slack of their own, with the exact-penalty weight `ρ` of their class, and
//! the program is solved again. The penalty is exact (linear in `s`): a row whose multiplier can
//! stay below its `ρ` keeps `s = 0`, so a row that cannot hold relaxes itself alone, and a contact
//! (`ρ` = 1e6) yields only after every joint limit (`ρ` = 1e4) that stands against it. Only when
//! the per-row slots ([`POOL`]) run out does a slack shared by a whole class relax the rest.

use crate::qp::{DenseQp, QpError};

mod pool;

/// Rows that may get a slack of their own in one call.
pub const POOL: usize = 16;
/// Iterations one solve of the relaxed program may take.
pub const MAX_RELAXED_ITERATIONS: usize = 300;
/// Re-solves with more per-row slacks before the shared class slacks come in.
const ATTEMPTS: usize = 2;
/// Slack classes with a shared fall-back slack (contacts, limits, soft torques).
pub(super) const CLASSES: usize = super::SLACK_CLASSES;
/// A row that never relaxes.
pub(super) const HARD: u8 = u8::MAX;
const NONE: usize = usize::MAX;

/// Workspace of the program; allocates only in [`Program::new`].
#[derive(Debug, Clone)]
pub(super) struct Program {
    nin: usize,
    /// Rows of the present solve (at most the capacity given to [`Program::new`]).
    rows: usize,
    small: DenseQp,
    big: DenseQp,
    g_big: Vec<f64>,
    b_big: Vec<f64>,
    h_big: Vec<f64>,
    f_big: Vec<f64>,
    /// Slot of each row (`NONE`: no slack of its own).
    slot: Vec<usize>,
    /// Rows holding the slots, in order.
    slot_rows: Vec<usize>,
    /// Slack of each row at the solution (its own slot, or its class's shared slack).
    slack: Vec<f64>,
    z: Vec<f64>,
    multipliers: Vec<f64>,
    /// Whether the class slacks came in at the last solve.
    shared: bool,
    /// Whether the hard program starts from the last call's active set.
    warm: bool,
    /// The active rows of the last solve of the hard program that held (the next warm start).
    guess: Vec<usize>,
    /// Whether the last solve of the hard program kept its warm start.
    warm_kept: bool,
    /// QP iterations since [`Program::reset_work`], of every solve (hard and relaxed, warm
    /// attempts given up included).
    work: usize,
    /// The most iterations the solves between two [`Program::reset_work`] may take together.
    budget: usize,
}

impl Program {
    /// For `nin` inputs and at most `rows` rows.
    pub fn new(nin: usize, rows: usize) -> Self {
        let nz = nin + POOL + CLASSES;
        let mb = rows + POOL + CLASSES;
        let mut big = DenseQp::new(nz, mb);
        // The relaxed program's work is bounded: past this a call is refused (a typed error)
        // instead of cycling through the active sets of a degenerate program (set again before
        // every solve, with what is left of the call's budget).
        big.set_max_iterations(MAX_RELAXED_ITERATIONS);
        Self {
            nin,
            rows,
            small: DenseQp::new(nin, rows),
            big,
            g_big: vec![0.0; mb * nz],
            b_big: vec![0.0; mb],
            h_big: vec![1.0; nz],
            f_big: vec![0.0; nz],
            slot: vec![NONE; rows],
            slot_rows: Vec::with_capacity(POOL),
            slack: vec![0.0; rows],
            z: vec![0.0; nin],
            multipliers: vec![0.0; rows],
            shared: false,
            warm: true,
            guess: Vec::with_capacity(nin),
            warm_kept: false,
            work: 0,
            budget: usize::MAX,
        }
    }

    /// Whether the hard program starts from the last call's active set (`true` by default);
    /// `false`: every solve from the unconstrained minimum, as before warm starts.
    pub fn set_warm_start(&mut self, warm: bool) {
        self.warm = warm;
        self.guess.clear();
    }

    /// Forgets the last active set (the next solve starts cold).
    pub fn forget(&mut self) {
        self.guess.clear();
    }

    /// The start of a solve: the program's size checked (`fits`), the slots, slacks and flags
    /// reset, and the hard program solved — warm from the last active set when there is one.
    fn start(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
        fits: bool,
    ) -> Result<Result<(), QpError>, QpError> {
        let rows = b.len();
        if !fits {
            return Err(QpError::Size {
                what: "rows",
                expected: self.slot.len(),
                found: rows,
            });
        }
        self.rows = rows;
        self.slot.fill(NONE);
        self.slot_rows.clear();
        self.slack.fill(0.0);
        self.shared = false;
        self.warm_kept = false;
        self.small.set_max_iterations(self.left());
        let result = if self.warm && !self.guess.is_empty() {
            self.small
                .solve_warm(h, f, g, b, &self.guess)
                .map(|kept| self.warm_kept = kept)
        } else {
            self.small.solve(h, f, g, b).map(|_| ())
        };
        self.work += self.small.work();
        Ok(result)
    }

    /// Starts the count of [`Program::work`] again.
    pub fn reset_work(&mut self) {
        self.work = 0;
    }

    /// Bounds the iterations of all the solves between two [`Program::reset_work`] together
    /// (`None`: each relaxed solve at most [`MAX_RELAXED_ITERATIONS`], the hard one unbounded
    /// beyond its size-based budget): past it a solve ends with [`QpError::IterationLimit`].
    pub fn set_budget(&mut self, budget: Option<usize>) {
        self.budget = budget.unwrap_or(usize::MAX);
    }

    /// What is left of the budget.
    fn left(&self) -> usize {
        self.budget.saturating_sub(self.work)
    }

    /// QP iterations of every solve since [`Program::reset_work`]: the hard program's (warm
    /// attempts given up included) and the relaxed program's.
    pub fn work(&self) -> usize {
        self.work
    }
    /// The hard program alone (every row without slack): `true` when it holds (then as
    /// [`Program::solve`] would return), `false` when it would relax rows (not attempted).
    ///
    /// # Errors
    /// [`QpError`] other than infeasibility.
    pub fn solve_hard(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
    ) -> Result<bool, QpError> {
        let rows = b.len();
        let result = self.start(h, f, g, b, rows <= self.slot.len())?;
        match result {
            Ok(()) if feasible(g, b, self.small.solution(), self.nin) => {
                self.z.copy_from_slice(self.small.solution());
                self.multipliers[..rows].copy_from_slice(&self.small.multipliers()[..rows]);
                self.guess.clear();
                if self.warm {
                    self.guess.extend_from_slice(self.small.active_rows());
                }
                Ok(true)
            }
            Ok(()) | Err(QpError::Infeasible { .. }) => Ok(false),
            Err(e) => Err(e),
        }
    }

    /// The warm start of the next solve: row indices of its program (cleared and refilled by
    /// every solve that holds, with its active rows).
    pub fn guess_mut(&mut self) -> &mut Vec<usize> {
        &mut self.guess
    }

    /// Whether the last solve's hard program kept its warm start.
    pub fn warm_kept(&self) -> bool {
        self.warm_kept
    }

    /// The inputs at the last solution.
    pub fn solution(&self) -> &[f64] {
        &self.z
    }

    /// Each row's slack at the last solution (0 where it held exactly).
    pub fn slack(&self) -> &[f64] {
        &self.slack[..self.rows]
    }

    /// Each row's multiplier at the last solution.
    pub fn multipliers(&self) -> &[f64] {
        &self.multipliers[..self.rows]
    }

    /// Whether the class-wide slacks were needed (the per-row slots ran out).
    pub fn shared(&self) -> bool {
        self.shared
    }

    /// Solves with diagonal `h`, linear term `f` (both `nin`), rows `g` (`rows × nin`,
    /// row-major) `≥ b`, each row's class (index into `rho`, or [`HARD`]). Allocates nothing.
    ///
    /// # Errors
    /// [`QpError`] when even the hard rows cannot hold (torque and thrust bounds alone are
    /// always feasible) or for sizes that do not match.
    pub fn solve(
        &mut self,
        h: &[f64],
        f: &[f64],
        g: &[f64],
        b: &[f64],
        class: &[u8],
        rho: &[f64; CLASSES],
    ) -> Result<&[f64], QpError> {
        let rows = b.len();
        let mut result = self.start(h, f, g, b, rows <= self.slot.len() && class.len() >= rows)?;
        if self.warm_kept && !feasible(g, b, self.small.solution(), self.nin) {
            // What follows is the cold solve's (which rows get slots depends on its path).
            self.warm_kept = false;
            self.small.set_max_iterations(self.left());
            result = self.small.solve(h, f, g, b).map(|_| ());
            self.work += self.small.work();
        }
        self.guess.clear();
        match result.map(|()| self.small.solution()) {
            Ok(z) if feasible(g, b, z, self.nin) => {
                self.z.copy_from_slice(z);
                self.multipliers[..rows].copy_from_slice(&self.small.multipliers()[..rows]);
                if self.warm {
                    self.guess.extend_from_slice(self.small.active_rows());
                }
                return Ok(&self.z);
            }
            Ok(_) => {
                // Held to the solver but not to the check: the rows violated get slots below.
            }
            Err(QpError::Infeasible { row }) => self.assign(row, class),
            Err(e) => return Err(e),
        }
        self.assign_violated(g, b, class);
        for _ in 0..ATTEMPTS {
            match self.solve_big(h, f, g, b, class, rho) {
                Ok(()) => return Ok(&self.z),
                Err(QpError::Infeasible { row }) if row < self.rows => {
                    let before = self.slot_rows.len();
                    self.assign_big(row, class);
                    if self.slot_rows.len() == before {
                        break;
                    }
                }
                Err(QpError::Infeasible { .. }) => break,
                Err(e) => return Err(e),
            }
        }
        self.shared = true;
        self.solve_big(h, f, g, b, class, rho)?;
        Ok(&self.z)
    }
}

/// Whether `g z ≥ b` holds to rounding.
fn row_holds(g: &[f64], b: f64, z: &[f64]) -> bool {
    let (mut s, mut scale) = (0.0, b.abs());
    for (gi, zi) in g.iter().zip(z) {
        s += gi * zi;
        scale += (gi * zi).abs();
    }
    s >= b - 1e-9 * (1.0 + scale)
}

/// Whether every row holds at `z`.
fn feasible(g: &[f64], b: &[f64], z: &[f64], nin: usize) -> bool {
    (0..b.len()).all(|k| row_holds(&g[k * nin..(k + 1) * nin], b[k], z))
}
