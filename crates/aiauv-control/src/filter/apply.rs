//! Building the rows of one call and solving the program.

use super::program::HARD;
use super::rows::{self, RowGeometry};
use super::{
    CONTACT, FilterConfig, FilterReport, FilterState, LIMIT, RowKind, SafetyFilter, TORQUE,
    TorqueMap,
};
use crate::BarrierWeights;
use crate::margins::MarginId;
use crate::qp::QpError;

impl SafetyFilter {
    /// A filter for the weights' barriers (pairs, joints, obstacles) and, if limited, torques.
    pub fn new(cfg: FilterConfig, w: &BarrierWeights) -> Self {
        let n = w.q_d.len();
        let mut kinds: Vec<RowKind> = (0..w.collision.pairs().len())
            .map(|k| RowKind::Barrier {
                id: MarginId::Pair(k),
                upper: false,
            })
            .collect();
        for i in 0..n {
            for upper in [true, false] {
                kinds.push(RowKind::Barrier {
                    id: MarginId::Joint(i),
                    upper,
                });
            }
        }
        for obstacle in 0..w.obstacles.count() {
            for &link in &w.obstacles.links {
                kinds.push(RowKind::Barrier {
                    id: MarginId::Obstacle { obstacle, link },
                    upper: false,
                });
            }
        }
        if cfg.torque_limit.is_some() {
            for joint in 0..n {
                for upper in [true, false] {
                    kinds.push(RowKind::Torque { joint, upper });
                }
            }
        }
        let mt = cfg.thrusters.as_ref().map_or(0, |t| t.max_force.len());
        for thruster in 0..mt {
            for upper in [true, false] {
                kinds.push(RowKind::Thrust { thruster, upper });
            }
        }
        let class = kinds
            .iter()
            .map(|k| match k {
                RowKind::Barrier {
                    id: MarginId::Joint(_),
                    ..
                } => LIMIT,
                RowKind::Barrier { .. } => CONTACT,
                RowKind::Torque { .. } if !cfg.hard_torque => TORQUE,
                _ => HARD,
            })
            .collect();
        let alpha1 = kinds
            .iter()
            .map(|k| match k {
                RowKind::Barrier {
                    id: MarginId::Joint(_),
                    ..
                } => cfg.limit_alpha[0],
                _ => cfg.alpha[0],
            })
            .collect();
        let (nin, m) = (n + mt, kinds.len());
        let mut h = vec![1.0; nin];
        if let Some(t) = &cfg.thrusters {
            h[n..].fill(t.weight);
        }
        Self {
            program: super::program::Program::new(nin, m),
            g: vec![0.0; m * nin],
            b: vec![0.0; m],
            f: vec![0.0; nin],
            jq: vec![0.0; n],
            geometry: vec![
                RowGeometry {
                    base: [0.0; 6],
                    kinematic: 0.0,
                    hdot: 0.0,
                    h: 0.0,
                };
                m
            ],
            gains: vec![[0.0; 2]; m],
            braking: super::braking::Braking::new(n),
            no_capacity: 0,
            joints: vec![0.0; m * n],
            u: vec![0.0; n],
            thrust: vec![0.0; mt],
            m: mt,
            rows: m,
            report: FilterReport::default(),
            screening: true,
            screens: vec![
                rows::Screen {
                    h: 0.0,
                    hdot: 0.0,
                    held: 0.0,
                    slide: 0.0,
                    base: [0.0; 6],
                };
                m
            ],
            levers: vec![0.0; m * n],
            fixed: vec![(0.0, 0.0); m],
            rates: rows::LinkRates::new(w.chain.links(), n),
            deferred: Vec::with_capacity(m),
            is_deferred: vec![false; m],
            live: Vec::with_capacity(m),
            place: vec![usize::MAX; m],
            g_live: vec![0.0; m * nin],
            b_live: vec![0.0; m],
            class_live: vec![0; m],
            guess: Vec::with_capacity(nin),
            lambda: vec![0.0; m],
            slack: vec![0.0; m],
            abar: vec![0.0; 6 + n],
            built: 0,
            solves: 0,
            observer: cfg
                .observer
                .map(|o| super::DisturbanceObserver::new(o, 6 + n)),
            obs_zeta: vec![0.0; 6 + n],
            obs_pred: vec![0.0; 6 + n],
            obs_bound: vec![0.0; 6 + n],
            obs_initial: vec![0.0; 6 + n],
            obs_base: false,
            u_prev: vec![0.0; n],
            thrust_prev: vec![0.0; mt],
            observed: 0,
            kinds,
            class,
            alpha1,
            started: false,
            h,
            n,
            cfg,
        }
    }

    /// Whether rows that cannot bind are left out (the distance screen, on by default; module
    /// docs): `false` builds every row at every call, as before the screen. The commands are the
    /// same to the QP's tolerance either way.
    pub fn set_screening(&mut self, on: bool) {
        self.screening = on;
    }

    /// Whether the QP starts from the last call's active set (on by default): `false` solves
    /// every call from the unconstrained minimum, as before warm starts. The commands are the
    /// same to the QP's tolerance either way.
    pub fn set_warm_start(&mut self, on: bool) {
        self.program.set_warm_start(on);
        self.guess.clear();
    }

    /// Rows built at the last call (the rest were left out by the screen, and held).
    pub fn rows_built(&self) -> usize {
        self.built
    }

    /// Solves of the program at the last call (more than one when deferred rows had to be built
    /// after all).
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// QP iterations of the last [`SafetyFilter::apply`] in all: every solve of the hard and
    /// the relaxed program, warm attempts given up included (the call's QP work).
    pub fn qp_work(&self) -> usize {
        self.program.work()
    }

    /// Whether the last call's last solve kept its warm start.
    pub fn warm_kept(&self) -> bool {
        self.program.warm_kept()
    }

    /// The rows, in order.
    pub fn rows(&self) -> &[RowKind] {
        &self.kinds
    }

    /// The settings.
    pub fn config(&self) -> &FilterConfig {
        &self.cfg
    }

    /// The outcome of the last call.
    pub fn report(&self) -> FilterReport {
        self.report
    }

    /// The filtered input of the last call.
    pub fn input(&self) -> &[f64] {
        &self.u
    }

    /// `δ` of the last call: the thruster forces less their nominal ones (N; empty without
    /// thruster inputs).
    pub fn thrust_change(&self) -> &[f64] {
        &self.thrust
    }

    /// The multiplier of every row at the last solution (positive: the row bound).
    pub fn multipliers(&self) -> &[f64] {
        &self.lambda
    }

    /// Each row's slack at the last solution (0: it held exactly).
    pub fn slacks(&self) -> &[f64] {
        &self.slack
    }

    /// What barrier row `k` was built from at the last call (`None` for torque and thrust rows,
    /// for an obstacle row without the base's motion, and for a row the distance screen left out
    /// at that call, [`SafetyFilter::screen_margin`]).
    pub fn row_terms(&self, k: usize) -> Option<super::RowTerms<'_>> {
        let RowKind::Barrier { id, .. } = self.kinds[k] else {
            return None;
        };
        if matches!(id, MarginId::Obstacle { .. }) && self.gains[k] == [0.0; 2] {
            return None;
        }
        let g = &self.geometry[k];
        Some(super::RowTerms {
            base: g.base,
            joints: &self.joints[k * self.n..(k + 1) * self.n],
            kinematic: g.kinematic,
            hdot: g.hdot,
            h: g.h,
            gains: self.gains[k],
        })
    }

    /// `α₁` of each row (1/s): the class's, or what the first call raised it to.
    pub fn row_alpha(&self) -> &[f64] {
        &self.alpha1
    }

    /// The disturbance observer ([`super::FilterConfig::observer`]).
    pub fn observer(&self) -> Option<&super::DisturbanceObserver> {
        self.observer.as_ref()
    }

    /// The observer's bound `ε` of the last call (dof; zeros without an observer or before its
    /// first sample).
    pub fn observer_bound(&self) -> &[f64] {
        &self.obs_bound
    }

    /// Forgets the first call: the next one checks `ψ₁(0) ≥ 0` again, from the configured α,
    /// and the observer starts again.
    pub fn reset(&mut self) {
        self.started = false;
        if let Some(o) = &mut self.observer {
            o.reset();
        }
        self.program.forget();
        self.guess.clear();
        for (k, a) in self.kinds.iter().zip(&mut self.alpha1) {
            *a = match k {
                RowKind::Barrier {
                    id: MarginId::Joint(_),
                    ..
                } => self.cfg.limit_alpha[0],
                _ => self.cfg.alpha[0],
            };
        }
    }

    /// The row coefficients `a_h` (over `u`, n entries) and right-hand side of row `k` of the
    /// last call: `a_h u + t_h δ (+ s_k) ≥ b` (`0 ≥ −1` for a row the distance screen left out;
    /// [`SafetyFilter::set_screening`] builds every row).
    pub fn row(&self, k: usize) -> (&[f64], f64) {
        let nin = self.n + self.m;
        (&self.g[k * nin..k * nin + self.n], self.b[k])
    }

    /// The coefficients `t_h` of row `k` over the thrusters' `δ` (empty without thruster inputs).
    pub fn thrust_row(&self, k: usize) -> &[f64] {
        let nin = self.n + self.m;
        &self.g[k * nin + self.n..(k + 1) * nin]
    }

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
        let (n, mt) = (self.n, self.m);
        let nin = n + mt;
        self.f[..n].copy_from_slice(u_star);
        self.f[n..].fill(0.0);
        self.g.fill(0.0);
        let first = !self.started;
        self.started = true;
        let mut counts = Counts::default();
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
        for k in 0..self.rows {
            let kind = self.kinds[k];
            match kind {
                RowKind::Torque { joint, upper } => self.torque_row(k, joint, upper, st, torques),
                RowKind::Thrust { thruster, upper } => {
                    // ∓δ ≥ −(F ∓ τ_thr,0): the force within ±F.
                    let max = self
                        .cfg
                        .thrusters
                        .as_ref()
                        .map_or(0.0, |c| c.max_force[thruster]);
                    let nominal = st.thrust.get(thruster).copied().unwrap_or(0.0);
                    let sign = if upper { -1.0 } else { 1.0 };
                    self.g[k * nin + n + thruster] = sign;
                    self.b[k] = -max - sign * nominal;
                }
                RowKind::Barrier {
                    id: MarginId::Obstacle { obstacle, link },
                    ..
                } if screening && self.defer(k, w, st, torques, obstacle, link) => {
                    self.b[k] = -1.0;
                    self.gains[k] = [0.0; 2];
                }
                RowKind::Barrier { .. } => self.barrier_row(k, w, st, torques, first, &mut counts),
            }
        }
        self.built = self.rows - self.deferred.len();
        let rho = self.cfg.slack_weights;
        self.solves = 0;
        self.program.reset_work();
        // The first call checks ψ₁(0) on every row and has no last command to hold: unbounded.
        let budget = if first {
            None
        } else {
            self.cfg.max_qp_iterations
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
                self.built = self.rows;
                continue;
            }
            // Every deferred row must hold at this solution, for every plant: those the bound
            // cannot show to hold are built, and the program solved again with them.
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
                    self.barrier_row(k, w, st, torques, first, &mut counts);
                    added = true;
                }
            }
            self.deferred.truncate(kept);
            self.built = self.rows - kept;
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

    /// A sample of the disturbance observer ([`super::FilterConfig::observer`]; nothing without
    /// one): the measured base twist and joint rates at time `t`, the end of the span the last
    /// command was given over. [`crate::Controller`] samples at each period's start and at each
    /// observation, never within an evaluation of the law, so that a continuous-time simulation
    /// sees the observer change only between its steps. Allocates nothing.
    pub fn sample(&mut self, t: f64, base_twist: &[f64; 6], qdot: &[f64]) {
        let Some(obs) = &mut self.observer else {
            return;
        };
        let z = &mut self.obs_zeta;
        if self.obs_base {
            z[..6].copy_from_slice(base_twist);
        } else {
            z[..6].fill(0.0);
        }
        z[6..].copy_from_slice(qdot);
        obs.measure(t, z);
    }

    /// The last input kept for the observer rows' `y₀`, and the bound `ε` of the call.
    fn observe(&mut self, st: &FilterState<'_>) {
        let Some(obs) = &self.observer else {
            return;
        };
        if obs.ready() {
            obs.bound_into(st.time, &mut self.obs_bound);
        } else {
            self.obs_bound.fill(0.0);
        }
    }

    /// The model's acceleration `ζ̇̂` of the command just chosen, to the observer; at its first
    /// call also `E`, the worst error over the box there (module `observer`).
    fn commanded(&mut self, st: &FilterState<'_>) {
        let Some(obs) = &self.observer else {
            return;
        };
        let (n, mt) = (self.n, self.m);
        let (u, a) = (&self.u[..n], &mut self.obs_pred);
        match &st.base {
            Some(base) => base.stacked_acceleration(u, st.offset, &self.thrust[..mt], a),
            None => {
                for i in 0..n {
                    a[6 + i] = u[i] + st.offset[i];
                }
                a[..6].fill(0.0);
            }
        }
        let starting = obs.starting();
        if starting {
            self.initial_error(st);
            // ζ(t₀): the base's twist where the rows see the base (obstacle rows), else zeros.
            self.obs_base = st.base.is_some();
            let z = &mut self.obs_zeta;
            match &st.base {
                Some(b) => z[..6].copy_from_slice(&b.twist),
                None => z[..6].fill(0.0),
            }
            z[6..].copy_from_slice(st.qdot);
        }
        let initial = starting.then_some(&self.obs_initial[..]);
        if let Some(obs) = &mut self.observer {
            obs.commanded(st.time, &self.obs_pred, initial, &self.obs_zeta);
        }
    }

    /// `E_r`: the largest `|e_r|` over the box's corners at the command of `obs_pred`, with
    /// `e = (θ − 1)(ζ̇̂ + c) + θ(1 − δ) d`, plus `w̄` (through `A` for the base) and the thrust
    /// error's worst case.
    fn initial_error(&mut self, st: &FilterState<'_>) {
        let n = self.n;
        let dof = 6 + n;
        let unc = &self.cfg.uncertainty;
        let out = &mut self.obs_initial;
        for r in 0..dof {
            let (c, d) = st.error.as_ref().map_or((0.0, 0.0), |e| (e.c[r], e.d[r]));
            let mut worst = 0.0_f64;
            for mu in unc.inertia {
                let theta = 1.0 / mu;
                for delta in unc.drag {
                    let v = (theta - 1.0) * (self.obs_pred[r] + c) + theta * (1.0 - delta) * d;
                    worst = worst.max(v.abs());
                }
            }
            out[r] = worst;
        }
        for i in 0..n {
            let wb = self.cfg.w_bar[i];
            out[6 + i] += wb;
            if let Some(base) = &st.base {
                for r in 0..6 {
                    out[r] += base.acc_map[r * n + i].abs() * wb;
                }
            }
        }
        if let Some(err) = &st.error {
            let m = err.thrust_force.len();
            if unc.thrust > 0.0 && m > 0 && err.thrust_gain.len() == dof * m {
                let theta = 1.0 / unc.inertia[0];
                for r in 0..dof {
                    let s: f64 = (0..m)
                        .map(|kk| err.thrust_gain[r * m + kk].abs() * err.thrust_force[kk].abs())
                        .sum();
                    out[r] += theta * unc.thrust * s;
                }
            }
        }
    }

    /// The program over the rows not deferred (the rows left out hold, and need no place in
    /// it), from the last active set mapped onto them; multipliers and slacks back to every row.
    ///
    /// With rows deferred only the hard program is solved: `false` when it would relax rows
    /// (the caller builds every row and solves again; which rows get slacks depends on all).
    fn solve_live(&mut self, rho: &[f64; 3]) -> Result<bool, QpError> {
        let nin = self.n + self.m;
        self.live.clear();
        for k in 0..self.rows {
            if self.is_deferred[k] {
                self.place[k] = usize::MAX;
            } else {
                let c = self.live.len();
                self.place[k] = c;
                self.live.push(k);
                self.g_live[c * nin..(c + 1) * nin]
                    .copy_from_slice(&self.g[k * nin..(k + 1) * nin]);
                self.b_live[c] = self.b[k];
                self.class_live[c] = self.class[k];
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
                .solve(&self.h, &self.f, g, b, &self.class_live[..l], rho)?;
        } else if !self.program.solve_hard(&self.h, &self.f, g, b)? {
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

    /// Barrier row `k` built: its geometry, gains (with `ψ₁(0)` checked at the first call),
    /// coefficients and robust, braking right-hand side.
    fn barrier_row(
        &mut self,
        k: usize,
        w: &BarrierWeights,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
        first: bool,
        counts: &mut Counts,
    ) {
        let n = self.n;
        let nin = n + self.m;
        let kind = self.kinds[k];
        let geometry = match kind {
            RowKind::Barrier {
                id: MarginId::Pair(p),
                ..
            } => rows::pair_row(w, st, p, self.cfg.clearance, &mut self.jq),
            RowKind::Barrier {
                id: MarginId::Joint(i),
                upper,
            } => {
                let sign = if upper { -1.0 } else { 1.0 };
                self.jq.fill(0.0);
                self.jq[i] = sign;
                RowGeometry {
                    base: [0.0; 6],
                    kinematic: 0.0,
                    hdot: sign * st.qdot[i],
                    h: self.cfg.physical_limit[i] + sign * st.q[i],
                }
            }
            RowKind::Barrier {
                id: MarginId::Obstacle { obstacle, link },
                ..
            } => match &st.base {
                Some(base) => rows::obstacle_row(
                    w,
                    st,
                    base,
                    obstacle,
                    link,
                    self.cfg.clearance,
                    &mut self.jq,
                ),
                // Without the base's motion the row is void: 0 ≥ −1.
                None => {
                    self.g[k * nin..(k + 1) * nin].fill(0.0);
                    self.b[k] = -1.0;
                    self.gains[k] = [0.0; 2];
                    return;
                }
            },
            RowKind::Torque { .. } | RowKind::Thrust { .. } => return,
        };
        let limit = matches!(
            kind,
            RowKind::Barrier {
                id: MarginId::Joint(_),
                ..
            }
        );
        let alpha2 = if limit {
            self.cfg.limit_alpha[1]
        } else {
            self.cfg.alpha[1]
        };
        if first {
            let psi1 = geometry.hdot + self.alpha1[k] * geometry.h;
            let needed = (-geometry.hdot / geometry.h).min(self.cfg.max_alpha);
            if psi1 < 0.0 && geometry.h > 0.0 && needed > self.alpha1[k] {
                self.alpha1[k] = needed;
                counts.raised += 1;
            }
        }
        if geometry.h < -1e-9 {
            counts.outside += 1;
        }
        let (k1, k0) = (self.alpha1[k] + alpha2, self.alpha1[k] * alpha2);
        self.geometry[k] = geometry;
        self.gains[k] = [k1, k0];
        self.joints[k * n..(k + 1) * n].copy_from_slice(&self.jq);
        let model = self.barrier_rhs(k, &geometry, st, k1, k0);
        let (b, beyond) = self.braking_rhs(k, &geometry, &model, st, torques);
        self.b[k] = b;
        counts.beyond_braking += usize::from(beyond);
    }

    /// Row `k`'s coefficients (from `jq` and the geometry, through the base's response) and its
    /// robust right-hand side.
    fn barrier_rhs(
        &mut self,
        k: usize,
        geo: &RowGeometry,
        st: &FilterState<'_>,
        k1: f64,
        k0: f64,
    ) -> RowModel {
        let (n, mt) = (self.n, self.m);
        let nin = n + mt;
        let row = &mut self.g[k * nin..(k + 1) * nin];
        let (a, t) = row.split_at_mut(n);
        a.copy_from_slice(&self.jq);
        // P: the model's part of j·ζ̇̂ besides the inputs (the offset, the base's bias).
        let mut p = 0.0;
        // Pairs and joints have no base part (j_b = 0): nothing to compose.
        if let Some(base) = &st.base
            && geo.base != [0.0; 6]
        {
            let am = base.acc_map;
            for (c, ac) in a.iter_mut().enumerate() {
                *ac += (0..6).map(|r| geo.base[r] * am[r * n + c]).sum::<f64>();
            }
            p += (0..6).map(|r| geo.base[r] * base.acc_bias[r]).sum::<f64>();
            let e = base.thrust_map;
            if mt > 0 && e.len() == 6 * mt {
                for (c, tc) in t.iter_mut().enumerate() {
                    *tc = (0..6).map(|r| geo.base[r] * e[r * mt + c]).sum();
                }
            }
        }
        let mut w_margin = 0.0;
        for c in 0..n {
            p += a[c] * st.offset[c];
            w_margin += a[c].abs() * self.cfg.w_bar[c];
        }
        let unc = &self.cfg.uncertainty;
        let (mut jc, mut jd) = (0.0, 0.0);
        if let Some(e) = &st.error {
            let full = |v: &[f64]| -> f64 {
                (0..6).map(|r| geo.base[r] * v[r]).sum::<f64>()
                    + (0..n).map(|c| self.jq[c] * v[6 + c]).sum::<f64>()
            };
            if !unc.is_exact() {
                jc = full(e.c);
                jd = full(e.d);
            }
            let m = e.thrust_force.len();
            if unc.thrust > 0.0 && m > 0 && e.thrust_gain.len() == (6 + n) * m {
                let theta_max = 1.0 / unc.inertia[0];
                for (kk, force) in e.thrust_force.iter().enumerate() {
                    let gain = (0..6)
                        .map(|r| geo.base[r] * e.thrust_gain[r * m + kk])
                        .sum::<f64>()
                        + (0..n)
                            .map(|c| self.jq[c] * e.thrust_gain[(6 + c) * m + kk])
                            .sum::<f64>();
                    w_margin += theta_max * gain.abs() * unc.thrust * force.abs();
                }
            }
        }
        let kk = geo.kinematic + k1 * geo.hdot + k0 * geo.h - w_margin;
        let mut b = unc.rhs(p, kk, jc, jd);
        if let Some(obs) = &self.observer
            && obs.ready()
        {
            // The observer's form (module `observer`): y ≥ y₀ − μ* R.
            let (est, eps) = (obs.estimate(), &self.obs_bound);
            let (mut je, mut jeps) = (0.0, 0.0);
            for r in 0..6 {
                je += geo.base[r] * est[r];
                jeps += geo.base[r].abs() * eps[r];
            }
            for c in 0..n {
                je += self.jq[c] * est[6 + c];
                jeps += self.jq[c].abs() * eps[6 + c];
            }
            let y0 = (0..n).map(|c| a[c] * self.u_prev[c]).sum::<f64>()
                + (0..mt).map(|c| t[c] * self.thrust_prev[c]).sum::<f64>();
            let r = y0 + p + geo.kinematic + k1 * geo.hdot + k0 * geo.h + je - jeps;
            let mu = if r > 0.0 {
                unc.inertia[0]
            } else {
                unc.inertia[1]
            };
            let b_obs = y0 - mu * r;
            if b_obs < b {
                b = b_obs;
                self.observed += 1;
            }
        }
        RowModel {
            p,
            jc,
            jd,
            w: w_margin,
            b,
        }
    }

    /// The braking form of row `k` (module `braking`): its right-hand side if stricter than
    /// `model.b`, and whether the row is beyond its braking distance.
    fn braking_rhs(
        &mut self,
        k: usize,
        geo: &RowGeometry,
        model: &RowModel,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
    ) -> (f64, bool) {
        let (n, nin) = (self.n, self.n + self.m);
        let (Some(beta), Some(tm), Some(limit)) =
            (self.cfg.braking, torques, self.cfg.torque_limit.as_ref())
        else {
            return (model.b, false);
        };
        let alpha1 = self.alpha1[k];
        let closing = -geo.hdot;
        if !(closing > 0.5 * alpha1 * geo.h.max(0.0)) {
            return (model.b, false);
        }
        let row = &self.g[k * nin..(k + 1) * nin];
        let Some(y_max) = self.braking.input_max(
            &row[..n],
            &row[n..],
            &tm,
            limit,
            st.offset,
            self.cfg.thrusters.as_ref(),
            st.thrust,
        ) else {
            return (model.b, false);
        };
        let unc = &self.cfg.uncertainty;
        let mut capacity = f64::INFINITY;
        for mu in unc.inertia {
            for delta in unc.drag {
                let c =
                    (y_max + model.p + model.jc + model.jd) / mu - model.jc - delta / mu * model.jd
                        + geo.kinematic
                        - model.w;
                capacity = capacity.min(c);
            }
        }
        if !(capacity > 0.0) {
            self.no_capacity += 1;
            return (model.b, false);
        }
        let a_b = beta * capacity;
        let h_b = geo.h - closing * closing / (2.0 * a_b);
        let required = a_b * (1.0 - alpha1 * h_b / closing);
        let kk = geo.kinematic - required - model.w;
        (
            model.b.max(unc.rhs(model.p, kk, model.jc, model.jd)),
            h_b < 0.0,
        )
    }

    /// Torque row `k`: `±τ_i ≤ τ_max ⇔ ∓(S_i u + T_i δ) ≥ −τ_max ± (S_i offset + τ₀_i)`; void
    /// (`0 ≥ −1`) without a torque map.
    fn torque_row(
        &mut self,
        k: usize,
        joint: usize,
        upper: bool,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
    ) {
        let (n, mt) = (self.n, self.m);
        let nin = n + mt;
        let (Some(tm), Some(lim)) = (torques, &self.cfg.torque_limit) else {
            self.b[k] = -1.0;
            return;
        };
        let sign = if upper { -1.0 } else { 1.0 };
        let si = &tm.s[joint * n..(joint + 1) * n];
        let row = &mut self.g[k * nin..(k + 1) * nin];
        let mut t_off = tm.tau0[joint];
        for c in 0..n {
            row[c] = sign * si[c];
            t_off += si[c] * st.offset[c];
        }
        if mt > 0 && !tm.thrust.is_empty() {
            for c in 0..mt {
                row[n + c] = sign * tm.thrust[joint * mt + c];
            }
        }
        self.b[k] = -lim[joint] - sign * t_off;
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
        let n = self.n;
        let change = (0..n)
            .map(|i| (self.u[i] - u_star[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let lam = &self.lambda;
        let slack_rows = &self.slack;
        let mut slack = [0.0_f64; 3];
        let mut relaxed = 0;
        for (k, s) in slack_rows.iter().enumerate() {
            if *s > 0.0 {
                relaxed += 1;
                let c = self.class[k] as usize;
                if c < 3 {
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
struct Counts {
    raised: usize,
    outside: usize,
    beyond_braking: usize,
}

/// What a barrier row's right-hand side was made of: `P`, `j·c`, `j·d`, the worst-case margin
/// `W`, and the exponential condition's `b`.
#[derive(Debug, Clone, Copy)]
struct RowModel {
    p: f64,
    jc: f64,
    jd: f64,
    w: f64,
    b: f64,
}
