//! How a [`SafetyFilter`] solves (its switches and reset) and what its last call left, read
//! back: the input, the report, the rows with their multipliers and slacks, the observer.

use super::{FilterConfig, FilterReport, RowKind, SafetyFilter};

impl SafetyFilter {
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
        &self.desc.kinds
    }

    /// The settings.
    pub fn config(&self) -> &FilterConfig {
        &self.desc.cfg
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
        let RowKind::Barrier { id, .. } = self.desc.kinds[k] else {
            return None;
        };
        if id.obstacle().is_some() && self.gains[k] == [0.0; 2] {
            return None;
        }
        let g = &self.geometry[k];
        Some(super::RowTerms {
            base: g.base,
            joints: &self.joints[k * self.desc.n..(k + 1) * self.desc.n],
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
        for (k, a) in self.desc.kinds.iter().zip(&mut self.alpha1) {
            *a = k.alpha(&self.desc.cfg)[0];
        }
    }

    /// The row coefficients `a_h` (over `u`, n entries) and right-hand side of row `k` of the
    /// last call: `a_h u + t_h δ (+ s_k) ≥ b` (`0 ≥ −1` for a row the distance screen left out;
    /// [`SafetyFilter::set_screening`] builds every row).
    pub fn row(&self, k: usize) -> (&[f64], f64) {
        let nin = self.desc.n + self.desc.m;
        (&self.g[k * nin..k * nin + self.desc.n], self.b[k])
    }

    /// The coefficients `t_h` of row `k` over the thrusters' `δ` (empty without thruster inputs).
    pub fn thrust_row(&self, k: usize) -> &[f64] {
        let nin = self.desc.n + self.desc.m;
        &self.g[k * nin + self.desc.n..(k + 1) * nin]
    }
}
