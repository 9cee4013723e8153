//! Rows that know how hard the inputs can brake.
//!
//! The second-order condition lets a link approach at `ḣ ≈ −α₁h` and then asks for whatever
//! deceleration that takes, which the torque and thrust limits may not give: the program turns
//! infeasible exactly when it matters. A row's *capacity* is the largest `ḧ` its inputs can
//! produce within the limits, for the worst plant of the model error:
//!
//! ```text
//! C = min over the box of  θ (y_max + P + jc + jd) − jc − θδ jd + κ − W,
//! y_max = max { a_h u + t_h δ : |τ(u, δ)| ≤ τ_max, |τ_thr,0 + δ| ≤ F },
//! ```
//!
//! and with `τ = S v + τ₀ + T δ`, `v = u + offset` (S of (41), positive definite) the maximum is
//! separable: `y_max = Σ_j |r_j| τ_max,j − r·τ₀ − a_h·offset + Σ_k (|c_k| F_k − c_k τ_thr,0,k)`,
//! `r = a_h S⁻¹`, `c = t_h − r T`. Braking at `a_b = β C` (β ≤ 1, [`super::FilterConfig::braking`])
//! from the approach speed `−ḣ` needs the distance `ḣ²/(2a_b)`; the braking margin
//!
//! ```text
//! h_b = h − ḣ² / (2 a_b)   (ḣ < 0),     h_b = h   (ḣ ≥ 0),
//! ```
//!
//! kept by the first-order condition `ḣ_b + α₁ h_b ≥ 0`, is, with `a_b` held over the instant,
//! `ḧ ≥ a_b (1 − α₁ h_b / |ḣ|)`: never more than `a_b ≤ C` while `h_b ≥ 0`. The row keeps the
//! stricter of this and the exponential condition. Within `{h_b ≥ 0, ψ₁ ≥ 0}` a single row can
//! always be kept within the limits; the assumptions are that the capacity changes slowly
//! against the braking time `|ḣ|/a_b`, and that rows braking at once do not ask the same inputs
//! for more than they have (not checked: such rows relax, by priority). A row with `h_b < 0` has
//! left the set ([`super::FilterReport::beyond_braking`]).

use super::{ThrusterInputs, TorqueMap};

/// `S⁻¹` of the call and scratch; allocates only in [`Braking::new`].
#[derive(Debug, Clone)]
pub(super) struct Braking {
    n: usize,
    chol: Vec<f64>,
    s_inv: Vec<f64>,
    r: Vec<f64>,
    /// Whether `S⁻¹` is that of the present call.
    ready: bool,
}

impl Braking {
    pub fn new(n: usize) -> Self {
        Self {
            n,
            chol: vec![0.0; n * n],
            s_inv: vec![0.0; n * n],
            r: vec![0.0; n],
            ready: false,
        }
    }

    /// Forgets the last call's `S⁻¹`.
    pub fn invalidate(&mut self) {
        self.ready = false;
    }

    /// `S⁻¹` by Cholesky (computed once a call); `false` if `S` is not positive definite.
    fn prepare(&mut self, s: &[f64]) -> bool {
        if self.ready {
            return true;
        }
        let n = self.n;
        self.chol.copy_from_slice(s);
        let l = &mut self.chol;
        for j in 0..n {
            let mut d = l[j * n + j];
            for k in 0..j {
                d -= l[j * n + k] * l[j * n + k];
            }
            if !(d > 0.0) {
                return false;
            }
            let d = d.sqrt();
            l[j * n + j] = d;
            for i in j + 1..n {
                let mut v = l[i * n + j];
                for k in 0..j {
                    v -= l[i * n + k] * l[j * n + k];
                }
                l[i * n + j] = v / d;
            }
        }
        // Columns of S⁻¹: L Lᵀ x = e_c.
        for c in 0..n {
            for i in 0..n {
                let mut v = if i == c { 1.0 } else { 0.0 };
                for k in 0..i {
                    v -= l[i * n + k] * self.r[k];
                }
                self.r[i] = v / l[i * n + i];
            }
            for i in (0..n).rev() {
                let mut v = self.r[i];
                for k in i + 1..n {
                    v -= l[k * n + i] * self.s_inv[k * n + c];
                }
                self.s_inv[i * n + c] = v / l[i * n + i];
            }
        }
        self.ready = true;
        true
    }

    /// `y_max` of a row with coefficients `a` (over u) and `t` (over δ): the most the inputs can
    /// give it within the torque limits `limit` and thrust bounds (`None`: no torque map, no
    /// capacity known).
    #[allow(clippy::too_many_arguments)]
    pub fn input_max(
        &mut self,
        a: &[f64],
        t: &[f64],
        tm: &TorqueMap<'_>,
        limit: &[f64],
        offset: &[f64],
        thrusters: Option<&ThrusterInputs>,
        nominal: &[f64],
    ) -> Option<f64> {
        let n = self.n;
        if !self.prepare(tm.s) {
            return None;
        }
        for j in 0..n {
            self.r[j] = (0..n).map(|i| a[i] * self.s_inv[i * n + j]).sum();
        }
        let mut y = 0.0;
        for j in 0..n {
            y += self.r[j].abs() * limit[j] - self.r[j] * tm.tau0[j];
            y -= a[j] * offset[j];
        }
        let mt = t.len();
        if let Some(th) = thrusters
            && mt > 0
            && tm.thrust.len() == n * mt
        {
            for k in 0..mt {
                let rt: f64 = (0..n).map(|j| self.r[j] * tm.thrust[j * mt + k]).sum();
                let c = t[k] - rt;
                let nom = nominal.get(k).copied().unwrap_or(0.0);
                y += c.abs() * th.max_force[k] - c * nom;
            }
        }
        Some(y)
    }
}
