//! One call of the filter: every row built (or deferred by the screen), the program solved from
//! the last active set, deferred rows checked at the solution, and the report.

use super::{FilterReport, FilterState, RowKind, SafetyFilter, TorqueMap};
use crate::BarrierWeights;
use crate::qp::QpError;

impl SafetyFilter {
    /// The input nearest `u_star` meeting every row at state `st` (and the torque limits through
    /// `torques`, when given). Allocates nothing.
    ///
    /// # Errors
    /// [`QpError`] only for sizes that do not match (hard rows are torque and thrust bounds,
    /// which can always hold together; every barrier row may relax).
    pub fn apply(
        &mut self,
        w: &BarrierWeights,
        u_star: &[f64],
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
    ) -> Result<&[f64], QpError> {
        let (n, mt) = (self.desc.n, self.desc.m);
        let nin = n + mt;
        let (first, screening) = self.start_call(u_star, st);
        let mut counts = Counts::default();
        self.build_rows(w, st, torques, (screening, first), &mut counts);
        self.built = self.desc.kinds.len() - self.deferred.len();
        let rho = self.desc.cfg.slack_weights;
        self.solves = 0;
        self.program.reset_work();
        // The first call checks ψ₁(0) on every row and has no last command to hold: unbounded.
        let budget = if first {
            None
        } else {
            self.desc.cfg.max_qp_iterations
        };
        self.program.set_budget(budget);
        loop {
            self.solves += 1;
            let held = match self.solve_live(&rho) {
                Ok(held) => held,
                Err(QpError::IterationLimit { .. }) if budget.is_some() => {
                    self.hold(u_star, &counts);
                    self.commanded(st);
                    return Ok(&self.u);
                }
                Err(e) => return Err(e),
            };
            if self.deferred.is_empty() {
                break;
            }
            if !held {
                // Which rows get slack slots depends on every row: the full program, as without
                // the screen.
                for i in 0..self.deferred.len() {
                    let k = self.deferred[i];
                    self.is_deferred[k] = false;
                    self.barrier_row(k, w, st, torques, first, &mut counts);
                }
                self.deferred.clear();
                self.built = self.desc.kinds.len();
                continue;
            }
            // Every deferred row must hold at this solution, for every plant: those the bound
            // cannot show to hold are built, and the program solved again with them.
            let added = self.build_unproven(w, st, torques, first, &mut counts);
            if !added {
                break;
            }
        }
        let z = self.program.solution();
        self.u.copy_from_slice(&z[..n]);
        self.thrust.copy_from_slice(&z[n..nin]);
        self.summarise(u_star, &counts);
        self.commanded(st);
        Ok(&self.u)
    }

    /// The call's start: the cost's linear term at `u*`, the last call's inputs kept, the
    /// observer's bound, and, when the screen runs (`(first, screening)` returned), the bound on
    /// the links' accelerations at the last solution.
    fn start_call(&mut self, u_star: &[f64], st: &FilterState<'_>) -> (bool, bool) {
        let n = self.desc.n;
        self.f[..n].copy_from_slice(u_star);
        self.f[n..].fill(0.0);
        self.g.fill(0.0);
        let first = !self.started;
        self.started = true;
        self.no_capacity = 0;
        self.observed = 0;
        // The last call's inputs: the observer rows' `y₀`, and what a call whose QP budget runs
        // out holds.
        self.u_prev.copy_from_slice(&self.u);
        self.thrust_prev.copy_from_slice(&self.thrust);
        self.observe(st);
        self.braking.invalidate();
        self.deferred.clear();
        self.is_deferred.fill(false);
        // The screen needs the base's motion and a previous solution (the first call checks
        // ψ₁(0) on every row).
        let screening = self.screening && !first && st.base.is_some();
        if screening {
            self.rates.update(st);
            let (u, d) = (
                std::mem::take(&mut self.u),
                std::mem::take(&mut self.thrust),
            );
            self.bound_acceleration(st, &u, &d);
            (self.u, self.thrust) = (u, d);
        }
        (first, screening)
    }

    /// Every row of the call built, except the obstacle rows the screen defers (when
    /// `screening`): each of those is left out of the program until a solution is checked.
    fn build_rows(
        &mut self,
        w: &BarrierWeights,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
        (screening, first): (bool, bool),
        counts: &mut Counts,
    ) {
        let (n, nin) = (self.desc.n, self.desc.n + self.desc.m);
        for k in 0..self.desc.kinds.len() {
            let kind = self.desc.kinds[k];
            match kind {
                RowKind::Torque { joint, upper } => self.torque_row(k, joint, upper, st, torques),
                RowKind::Thrust { thruster, upper } => {
                    // ∓δ ≥ −(F ∓ τ_thr,0): the force within ±F.
                    let max = self
                        .desc
                        .cfg
                        .thrusters
                        .as_ref()
                        .map_or(0.0, |c| c.max_force[thruster]);
                    let nominal = st.thrust.get(thruster).copied().unwrap_or(0.0);
                    let sign = if upper { -1.0 } else { 1.0 };
                    self.g[k * nin + n + thruster] = sign;
                    self.b[k] = -max - sign * nominal;
                }
                // Only the rows of (obstacle, link) margins are screened.
                RowKind::Barrier { id, .. }
                    if screening
                        && id
                            .obstacle()
                            .is_some_and(|(o, link)| self.defer(k, w, st, torques, o, link)) =>
                {
                    self.b[k] = -1.0;
                    self.gains[k] = [0.0; 2];
                }
                RowKind::Barrier { .. } => self.barrier_row(k, w, st, torques, first, counts),
            }
        }
    }

    /// The deferred rows checked at the program's solution: those the screen's bound cannot show
    /// to hold for every plant are built (and the program must be solved again: `true`).
    fn build_unproven(
        &mut self,
        w: &BarrierWeights,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
        first: bool,
        counts: &mut Counts,
    ) -> bool {
        let (n, nin) = (self.desc.n, self.desc.n + self.desc.m);
        let z = self.program.solution();
        self.u.copy_from_slice(&z[..n]);
        self.thrust.copy_from_slice(&z[n..nin]);
        let (u, d) = (
            std::mem::take(&mut self.u),
            std::mem::take(&mut self.thrust),
        );
        self.bound_acceleration(st, &u, &d);
        (self.u, self.thrust) = (u, d);
        let mut kept = 0;
        let mut added = false;
        for i in 0..self.deferred.len() {
            let k = self.deferred[i];
            if self.screen_holds(k) {
                self.deferred[kept] = k;
                kept += 1;
            } else {
                self.is_deferred[k] = false;
                self.barrier_row(k, w, st, torques, first, counts);
                added = true;
            }
        }
        self.deferred.truncate(kept);
        self.built = self.desc.kinds.len() - kept;
        added
    }

    /// The program over the rows not deferred (the rows left out hold, and need no place in
    /// it), from the last active set mapped onto them; multipliers and slacks back to every row.
    ///
    /// With rows deferred only the hard program is solved: `false` when it would relax rows
    /// (the caller builds every row and solves again; which rows get slacks depends on all).
    fn solve_live(&mut self, rho: &[f64; super::SLACK_CLASSES]) -> Result<bool, QpError> {
        let nin = self.desc.n + self.desc.m;
        self.live.clear();
        for k in 0..self.desc.kinds.len() {
            if self.is_deferred[k] {
                self.place[k] = usize::MAX;
            } else {
                let c = self.live.len();
                self.place[k] = c;
                self.live.push(k);
                self.g_live[c * nin..(c + 1) * nin]
                    .copy_from_slice(&self.g[k * nin..(k + 1) * nin]);
                self.b_live[c] = self.b[k];
                self.class_live[c] = self.desc.class[k];
            }
        }
        let guess = self.program.guess_mut();
        guess.clear();
        for &k in &self.guess {
            if self.place[k] != usize::MAX {
                guess.push(self.place[k]);
            }
        }
        let l = self.live.len();
        let (g, b) = (&self.g_live[..l * nin], &self.b_live[..l]);
        if self.deferred.is_empty() {
            self.program
                .solve(&self.desc.h, &self.f, g, b, &self.class_live[..l], rho)?;
        } else if !self.program.solve_hard(&self.desc.h, &self.f, g, b)? {
            return Ok(false);
        }
        self.guess.clear();
        for &c in self.program.guess_mut().iter() {
            self.guess.push(self.live[c]);
        }
        self.lambda.fill(0.0);
        self.slack.fill(0.0);
        for (c, &k) in self.live.iter().enumerate() {
            self.lambda[k] = self.program.multipliers()[c];
            self.slack[k] = self.program.slack()[c];
        }
        Ok(true)
    }

    /// The call whose QP budget ran out ([`super::FilterConfig::max_qp_iterations`]): the last
    /// call's inputs held, no row active or relaxed, the warm start forgotten, and the report
    /// says so ([`super::FilterReport::held`]).
    fn hold(&mut self, u_star: &[f64], counts: &Counts) {
        self.u.copy_from_slice(&self.u_prev);
        self.thrust.copy_from_slice(&self.thrust_prev);
        self.lambda.fill(0.0);
        self.slack.fill(0.0);
        self.guess.clear();
        self.program.forget();
        self.summarise(u_star, counts);
        self.report.shared_slack = false;
        self.report.held = true;
    }

    /// The report of the call just solved (with the rows' counts of the call).
    fn summarise(&mut self, u_star: &[f64], counts: &Counts) {
        let n = self.desc.n;
        let change = (0..n)
            .map(|i| (self.u[i] - u_star[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let lam = &self.lambda;
        let slack_rows = &self.slack;
        let mut slack = [0.0_f64; super::SLACK_CLASSES];
        let mut relaxed = 0;
        for (k, s) in slack_rows.iter().enumerate() {
            if *s > 0.0 {
                relaxed += 1;
                let c = self.desc.class[k] as usize;
                if c < super::SLACK_CLASSES {
                    slack[c] = slack[c].max(*s);
                }
            }
        }
        self.report = FilterReport {
            active_rows: lam.iter().filter(|l| **l > 0.0).count(),
            change,
            slack,
            thrust_change: self.thrust.iter().map(|v| v * v).sum::<f64>().sqrt(),
            relaxed_rows: relaxed,
            shared_slack: self.program.shared(),
            raised_alpha: counts.raised,
            outside: counts.outside,
            beyond_braking: counts.beyond_braking,
            no_capacity: self.no_capacity,
            observed_rows: self.observed,
            ..FilterReport::default()
        };
    }
}

/// What the rows of one call counted for the report.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Counts {
    pub(super) raised: usize,
    pub(super) outside: usize,
    pub(super) beyond_braking: usize,
}
