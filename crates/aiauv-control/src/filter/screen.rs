//! The distance screen: (obstacle, link) rows that cannot bind are not built.
//!
//! A row's condition, for every plant `P` of the model error (module `robust`), is
//!
//! ```text
//! ḧ_P + k₁ḣ + k₀h ≥ W,    ḧ_P = j·ζ̇_P + κ,    κ = κ_held + κ_t,
//! ```
//!
//! `j = (j_b, j_q)` the row's coefficients over `ζ̇ = (ν̇_b, q̈)`, `κ_held` the velocity terms of
//! the held point and `κ_t ≥ −s̄` the turning normal less the sliding of the closest point (its
//! bound `s̄` in [`crate::margins::obstacle_screen`]). The realised acceleration of every plant is
//! bounded per coordinate by a vector `ā` (dof) computed once for an input `z = (u, δ)`:
//!
//! ```text
//! ā = θ₊ |ζ̇̂ + c + d| + |c| + θ₊ δ₊ |d| + (|A| w̄, w̄) + θ₊ ε̄ Σ_k |M̂⁻¹B_k| F_k,
//! ζ̇̂ = (A q̈̂ + a + E δ, q̈̂),   q̈̂ = u + offset,
//! ```
//!
//! (`θ₊ = 1/μ₋`; `c = d = 0` for an exact model), which bounds `|ζ̇_P|` and the worst-case `W`
//! together: `|j·ζ̇_P| + W ≤ Σ_r |j_b,r| ā_r + Σ_{i<link} ‖p_b − o_{i+1}‖ ā_{6+i}` (a joint's
//! column of the point's Jacobian is `a_i × (p_b − o_{i+1})`, `‖a_i‖ = 1`). So the row holds at
//! `z` for every plant when
//!
//! ```text
//! σ̲ = k₀h + k₁ḣ + κ_held − s̄ − Σ_r |j_b,r| ā_r − Σ_{i<link} ‖p_b − o_{i+1}‖ ā_{6+i} > 0,
//! ```
//!
//! which needs `h`, `ḣ`, `κ_held` and `j_b` (a distance, velocities and one bias term) but no
//! Jacobian, no composition with the base's response, no model-error term. A row is deferred
//! (left out, void) when `σ̲ > 0` at the last call's input, `h > 0`, and its braking form does
//! not apply (it is not closing faster than `α₁h/2`); the program is solved without it; then
//! every deferred row is checked again at the new solution, and those with `σ̲ ≤ 0` are built
//! and the program solved again, until every deferred row holds. The result is the full
//! program's: its minimiser meets every row, and the program without the deferred rows has a
//! larger feasible set. When a solve relaxes a row (slacks), every deferred row is built and the
//! program solved whole (which rows get slacks depends on all of them). Spheres and half-spaces
//! are screened; capsule obstacles (two sliding parameters) are always built. The screen is
//! re-evaluated at every call: no row is carried over from one period to the next.

use super::{FilterState, SafetyFilter, TorqueMap};
use crate::BarrierWeights;
use crate::margins::{self, Screen};

impl SafetyFilter {
    /// Whether row `k` (obstacle `o`, link `link`) is deferred at this call (its screen kept).
    pub(super) fn defer(
        &mut self,
        k: usize,
        w: &BarrierWeights,
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
        o: usize,
        link: usize,
    ) -> bool {
        let Some(base) = &st.base else {
            return false;
        };
        let n = self.desc.n;
        let braking = self.desc.cfg.braking.is_some()
            && torques.is_some()
            && self.desc.cfg.torque_limit.is_some();
        // The bound without the chain's velocities first, then with them.
        for exact in [false, true] {
            let levers = &mut self.levers[k * n..(k + 1) * n];
            let Some(sc) = margins::obstacle_screen(
                w,
                st,
                base,
                &self.rates,
                o,
                link,
                self.desc.cfg.clearance,
                exact,
                levers,
            ) else {
                return false;
            };
            if !(sc.h > 0.0) {
                return false;
            }
            if braking && exact && -sc.hdot > 0.5 * self.alpha1[k] * sc.h {
                return false;
            }
            let (k1, k0) = (
                self.alpha1[k] + self.desc.cfg.alpha[1],
                self.alpha1[k] * self.desc.cfg.alpha[1],
            );
            self.fixed[k] = (
                k0 * sc.h + k1 * sc.hdot + sc.held - sc.slide,
                k0 * sc.h + (k1 * sc.hdot).abs() + sc.held.abs() + sc.slide,
            );
            self.screens[k] = Screen {
                base: sc.base.map(f64::abs),
                ..sc
            };
            // A lower bound of ḣ above −α₁h/2 rules the braking form out as well.
            let no_braking = !braking || -sc.hdot <= 0.5 * self.alpha1[k] * sc.h;
            if no_braking && self.screen_holds(k) {
                break;
            }
            if exact {
                return false;
            }
        }
        self.deferred.push(k);
        self.is_deferred[k] = true;
        true
    }

    /// Whether row `k` holds by its screen at the input the present `ā` was computed for:
    /// `σ̲ > 0`, with a margin for rounding.
    pub(super) fn screen_holds(&self, k: usize) -> bool {
        let (sigma, size) = self.sigma(k);
        sigma > 1e-9 * (1.0 + size)
    }

    /// `σ̲` of row `k` (module docs) and the size of its terms.
    fn sigma(&self, k: usize) -> (f64, f64) {
        let n = self.desc.n;
        let (fixed, size) = self.fixed[k];
        let base = &self.screens[k].base;
        let mut bound = 0.0;
        for r in 0..6 {
            bound += base[r] * self.abar[r];
        }
        for (l, a) in self.levers[k * n..(k + 1) * n].iter().zip(&self.abar[6..]) {
            bound += l * a;
        }
        (fixed - bound, size + bound)
    }

    /// `σ̲` of row `k` at the last call's solution when the screen left it out (`None`: built):
    /// a lower bound of its CBF condition `ḧ + k₁ḣ + k₀h − W` over every plant of the model
    /// error, so at most `θ₊ (y − b)` of its row `y ≥ b` (module docs).
    pub fn screen_margin(&self, k: usize) -> Option<f64> {
        self.is_deferred[k].then(|| self.sigma(k).0)
    }

    /// `ā` (module docs) for the input `u` (n), `d` (thrusters).
    pub(super) fn bound_acceleration(&mut self, st: &FilterState<'_>, u: &[f64], d: &[f64]) {
        let Some(base) = &st.base else {
            return;
        };
        let (n, mt) = (self.desc.n, self.desc.m);
        let a = &mut self.abar;
        let d = if d.len() == mt { d } else { &[] };
        base.stacked_acceleration(&u[..n], st.offset, d, a);
        let unc = &self.desc.cfg.uncertainty;
        let theta = 1.0 / unc.inertia[0];
        let dof = 6 + n;
        match &st.error {
            Some(err) if !unc.is_exact() => {
                for r in 0..dof {
                    let (c, dd) = (err.c[r], err.d[r]);
                    a[r] = theta * (a[r] + c + dd).abs() + c.abs() + theta * unc.drag[1] * dd.abs();
                }
            }
            _ => {
                for v in a.iter_mut() {
                    *v = theta * v.abs();
                }
            }
        }
        for i in 0..n {
            let wb = self.desc.cfg.w_bar[i];
            if wb != 0.0 {
                a[6 + i] += wb;
                for r in 0..6 {
                    a[r] += base.acc_map[r * n + i].abs() * wb;
                }
            }
        }
        if let Some(err) = &st.error {
            let m = err.thrust_force.len();
            if unc.thrust > 0.0 && m > 0 && err.thrust_gain.len() == dof * m {
                for r in 0..dof {
                    let s: f64 = (0..m)
                        .map(|kk| err.thrust_gain[r * m + kk].abs() * err.thrust_force[kk].abs())
                        .sum();
                    a[r] += theta * unc.thrust * s;
                }
            }
        }
    }
}
