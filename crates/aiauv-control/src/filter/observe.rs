//! The disturbance observer's part in a call of the filter: its samples, the bound `ε` the rows
//! use, the model's acceleration of the command chosen and, at its start, the worst error `E`.

use super::{FilterState, SafetyFilter};

impl SafetyFilter {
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

    /// The observer's bound `ε` for the rows of the call at `st.time` (zeros until it is ready;
    /// the last input, the rows' `y₀`, is kept by the call's start).
    pub(super) fn observe(&mut self, st: &FilterState<'_>) {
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
    pub(super) fn commanded(&mut self, st: &FilterState<'_>) {
        let Some(obs) = &self.observer else {
            return;
        };
        let (n, mt) = (self.desc.n, self.desc.m);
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
        let n = self.desc.n;
        let dof = 6 + n;
        let unc = &self.desc.cfg.uncertainty;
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
            let wb = self.desc.cfg.w_bar[i];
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
}
