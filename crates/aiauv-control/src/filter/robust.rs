//! The model error a filter is told, and rows that hold for every plant in it.
//!
//! The controller's model is `M̂ ζ̇ + Ĉζ + D̂ζ + ĝ = Sᵀτ + B τ_thr` (its estimates); the plant's is
//! `M ζ̇ + Cζ + Dζ + g = Sᵀτ + B (1 + ε) τ_thr`. The family the filter is told
//! ([`Uncertainty`]): `M = μ M̂` with `μ ∈ [μ₋, μ₊]` (every link inertia, rigid and added, in one
//! ratio, so `C = μ Ĉ`: C is linear in the inertias), `D = δ D̂` with `δ ∈ [δ₋, δ₊]`, the restoring
//! forces known, each thruster's force off by a fraction `|ε| ≤ ε̄` of its command, and whatever
//! remains bounded per joint by `w̄` (rad/s²). Subtracting the model from the plant at the same
//! torques and state:
//!
//! ```text
//! ζ̇ = θ (ζ̇̂ + c + d) − c − θδ d + θ M̂⁻¹ B ε τ_thr,      θ = 1/μ,   c = M̂⁻¹Ĉζ,   d = M̂⁻¹D̂ζ,
//! ```
//!
//! `ζ̇̂ = (A v + a + E δ_thr, v)` the model's acceleration under (41) — the whole input part of it,
//! joints and base alike, scaled by the same `θ`. A row `ḧ = j·ζ̇ + κ` therefore reads, with
//! `y = a_h u + t_h δ_thr` its input part and `P` the model's rest of `j·ζ̇̂`,
//! `ḧ = θ (y + P + jc + jd) − jc − θδ jd + …`, and the CBF condition `ḧ + k₁ḣ + k₀h ≥ W` must hold
//! for every `(μ, δ)` of the box. Dividing by `θ > 0` isolates `y`:
//!
//! ```text
//! y ≥ −P − jc − jd + μ (jc − K) + δ jd,    K = κ + k₁ḣ + k₀h − W,
//! ```
//!
//! affine in `μ` and in `δ` separately, so the worst case over the box is at its corners and
//! separable: `b = −P − K + (μ* − 1)(jc − K) + (δ* − 1) jd`, with `μ* = μ₊` where `jc > K` (else
//! `μ₋`) and `δ* = δ₊` where `jd > 0` (else `δ₋`). One row per barrier, exact over the whole box
//! (not a bound of it): every plant of the family keeps the row when `y` does. With the box a
//! point at `μ = δ = 1` it is the nominal row `y ≥ −P − K`. The thrust error and `w̄` enter
//! `W` as worst cases: `W = Σ_i |a_h,i| w̄_i + θ₊ Σ_k |(j M̂⁻¹B)_k| ε̄ F_k`, `F_k` the thruster's
//! largest force when the filter steers it (its nominal force otherwise), `θ₊ = 1/μ₋`.

/// The model error the filter's rows are robust to (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uncertainty {
    /// `[μ₋, μ₊]`: the range of the true inertia relative to the controller's `M̂` (1, 1: exact;
    /// the paper's case 2, `M̂ = 0.5 M`, is `μ = 2`).
    pub inertia: [f64; 2],
    /// `[δ₋, δ₊]`: the range of the true drag relative to `D̂`.
    pub drag: [f64; 2],
    /// `ε̄`: each thruster's force may be off its command by this fraction.
    pub thrust: f64,
}

impl Default for Uncertainty {
    /// The exact model: the nominal rows.
    fn default() -> Self {
        Self {
            inertia: [1.0, 1.0],
            drag: [1.0, 1.0],
            thrust: 0.0,
        }
    }
}

impl Uncertainty {
    /// A model whose inertia and drag are known only within these ratios.
    pub fn ratios(inertia: [f64; 2], drag: [f64; 2]) -> Self {
        Self {
            inertia,
            drag,
            thrust: 0.0,
        }
    }

    /// Whether the inertia and drag are exact (no model-error terms are needed).
    pub fn is_exact(&self) -> bool {
        self.inertia == [1.0, 1.0] && self.drag == [1.0, 1.0]
    }

    /// The first setting that is not a valid range, as `(field, value, what is valid)`.
    pub fn invalid(&self) -> Option<(&'static str, f64, &'static str)> {
        let range =
            |r: [f64; 2]| r[0] > 0.0 && r[0].is_finite() && r[1].is_finite() && r[0] <= r[1];
        if !range(self.inertia) {
            return Some((
                "uncertainty.inertia",
                if self.inertia[0] > 0.0 {
                    self.inertia[1]
                } else {
                    self.inertia[0]
                },
                "a finite range [lo, hi] with 0 < lo ≤ hi",
            ));
        }
        if !(range(self.drag)
            || (self.drag[0] == 0.0 && self.drag[1].is_finite() && self.drag[1] >= 0.0))
        {
            return Some((
                "uncertainty.drag",
                if self.drag[0] >= 0.0 {
                    self.drag[1]
                } else {
                    self.drag[0]
                },
                "a finite range [lo, hi] with 0 ≤ lo ≤ hi",
            ));
        }
        if !(self.thrust >= 0.0 && self.thrust < 1.0) {
            return Some(("uncertainty.thrust", self.thrust, "a fraction in [0, 1)"));
        }
        None
    }

    /// The robust right-hand side `b` of `y ≥ b` (module docs): `p` the model's non-input part
    /// of `j·ζ̇̂`, `k` = `K`, `jc = j·c`, `jd = j·d`.
    pub(super) fn rhs(&self, p: f64, k: f64, jc: f64, jd: f64) -> f64 {
        let mu = if jc > k {
            self.inertia[1]
        } else {
            self.inertia[0]
        };
        let delta = if jd > 0.0 { self.drag[1] } else { self.drag[0] };
        -p - k + (mu - 1.0) * (jc - k) + (delta - 1.0) * jd
    }
}
