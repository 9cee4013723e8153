//! One row of the program built: a barrier row (its geometry, gains with `ψ₁(0)` checked at the
//! first call, coefficients, and the robust, braking right-hand side) or a torque bound.

use super::apply::Counts;
use super::{FilterState, RowKind, SafetyFilter, TorqueMap};
use crate::BarrierWeights;
use crate::margins::{self, RowGeometry};

impl SafetyFilter {
    /// Barrier row `k` built: its geometry, gains (with `ψ₁(0)` checked at the first call),
    /// coefficients and robust, braking right-hand side.
    pub(super) fn barrier_row(
        &mut self,
        k: usize,
        w: &BarrierWeights,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
        first: bool,
        counts: &mut Counts,
    ) {
        let n = self.desc.n;
        let nin = n + self.desc.m;
        let kind = self.desc.kinds[k];
        let RowKind::Barrier { id, upper } = kind else {
            return;
        };
        let (limits, clearance) = (&self.desc.cfg.physical_limit, self.desc.cfg.clearance);
        let Some(geometry) =
            margins::row_geometry(id, upper, w, st, limits, clearance, &mut self.jq)
        else {
            // Without the base's motion an obstacle's row is void: 0 ≥ −1.
            self.g[k * nin..(k + 1) * nin].fill(0.0);
            self.b[k] = -1.0;
            self.gains[k] = [0.0; 2];
            return;
        };
        let alpha2 = kind.alpha(&self.desc.cfg)[1];
        if first {
            let psi1 = geometry.hdot + self.alpha1[k] * geometry.h;
            let needed = (-geometry.hdot / geometry.h).min(self.desc.cfg.max_alpha);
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
        // P: the model's part of j·ζ̇̂ besides the inputs (the offset, the base's bias).
        let mut p = self.row_coefficients(k, geo, st);
        let (n, nin) = (self.desc.n, self.desc.n + self.desc.m);
        let a = &self.g[k * nin..k * nin + n];
        let mut w_margin = 0.0;
        for c in 0..n {
            p += a[c] * st.offset[c];
            w_margin += a[c].abs() * self.desc.cfg.w_bar[c];
        }
        let (jc, jd) = self.error_terms(geo, st, &mut w_margin);
        let kk = geo.kinematic + k1 * geo.hdot + k0 * geo.h - w_margin;
        let mut b = self.desc.cfg.uncertainty.rhs(p, kk, jc, jd);
        if let Some(b_obs) = self.observer_rhs(k, geo, p, k1, k0)
            && b_obs < b
        {
            b = b_obs;
            self.observed += 1;
        }
        RowModel {
            p,
            jc,
            jd,
            w: w_margin,
            b,
        }
    }

    /// Row `k`'s coefficients of the joints' inputs (`j_q`, and `j_b` through the base's
    /// response `A`) and of the thrusts (`j_b E`) into the program's row; returns `j_b·a`, the
    /// base bias's part of the model's `j·ζ̇̂`.
    fn row_coefficients(&mut self, k: usize, geo: &RowGeometry, st: &FilterState<'_>) -> f64 {
        let (n, mt) = (self.desc.n, self.desc.m);
        let nin = n + mt;
        let row = &mut self.g[k * nin..(k + 1) * nin];
        let (a, t) = row.split_at_mut(n);
        a.copy_from_slice(&self.jq);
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
        p
    }

    /// The model error's terms of a row (module `robust`): `j·c` and `j·d` of the bias and drag
    /// errors, and each thruster's gain error added to `w_margin`.
    fn error_terms(
        &self,
        geo: &RowGeometry,
        st: &FilterState<'_>,
        w_margin: &mut f64,
    ) -> (f64, f64) {
        let n = self.desc.n;
        let unc = &self.desc.cfg.uncertainty;
        let (mut jc, mut jd) = (0.0, 0.0);
        let Some(e) = &st.error else {
            return (jc, jd);
        };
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
                *w_margin += theta_max * gain.abs() * unc.thrust * force.abs();
            }
        }
        (jc, jd)
    }

    /// The observer's form of row `k` (module `observer`), `y ≥ y₀ − μ* R`, once the observer
    /// is ready: its right-hand side, with `p` the model's part of `j·ζ̇̂`.
    fn observer_rhs(&self, k: usize, geo: &RowGeometry, p: f64, k1: f64, k0: f64) -> Option<f64> {
        let obs = self.observer.as_ref().filter(|o| o.ready())?;
        let (n, mt) = (self.desc.n, self.desc.m);
        let nin = n + mt;
        let (a, t) = self.g[k * nin..(k + 1) * nin].split_at(n);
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
            self.desc.cfg.uncertainty.inertia[0]
        } else {
            self.desc.cfg.uncertainty.inertia[1]
        };
        Some(y0 - mu * r)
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
        let (n, nin) = (self.desc.n, self.desc.n + self.desc.m);
        let (Some(beta), Some(tm), Some(limit)) = (
            self.desc.cfg.braking,
            torques,
            self.desc.cfg.torque_limit.as_ref(),
        ) else {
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
            self.desc.cfg.thrusters.as_ref(),
            st.thrust,
        ) else {
            return (model.b, false);
        };
        let unc = &self.desc.cfg.uncertainty;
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
    pub(super) fn torque_row(
        &mut self,
        k: usize,
        joint: usize,
        upper: bool,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
    ) {
        let (n, mt) = (self.desc.n, self.desc.m);
        let nin = n + mt;
        let (Some(tm), Some(lim)) = (torques, &self.desc.cfg.torque_limit) else {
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
