//! Thrust allocation: thruster forces `f` (one per thruster, `|f_k| ≤ f_max,k`) that produce a
//! commanded base wrench `τ_c` through the base rows `B_b(q)` (6 × m) of the thruster matrix of
//! (37).
//!
//! [`AllocationMethod::Qp`] solves, with the dense Goldfarb–Idnani solver ([`crate::qp`]):
//!
//! ```text
//! (A) minimise ½ Σ w_k f_k²   subject to B_b f = τ_c,   −f_max ≤ f ≤ f_max;
//! (B) if (A) is infeasible:
//!     minimise ½ ‖B_b f − τ_c‖² + ½ ε Σ w_k f_k²   subject to −f_max ≤ f ≤ f_max,
//! ```
//!
//! so the wrench is reproduced exactly (with the least weighted thrust) whenever the limits
//! allow it, and otherwise the residual is the bounded least-squares optimum (regularised by
//! `ε = 1e-9` on the thrust, which picks one thrust among the optimal ones). The forces are
//! within their limits always.
//!
//! Both are brought to the solver's form (a diagonal Hessian, inequality rows) by a change of
//! variables, without equality rows (which an active-set method meets only to rounding): with
//! `f̃ = W^½ f`, `B̃ = B_b W^-½`, (A) is `f̃ = f̃_p + N z` with `B̃ᵀ = [Q₁ Q₂] [R; 0]`
//! (Householder), `f̃_p = Q₁ R⁻ᵀ τ_c` the least-norm solution and `N = Q₂` an orthonormal basis
//! of the null space of `B̃`, so that `‖f̃‖² = ‖f̃_p‖² + ‖z‖²` and only the bounds remain (on
//! `f̃_p + N z`); (A) is infeasible when no `z` meets them (or `B̃` has rank < 6). (B) is
//! `y = Lᵀ f̃` with `L Lᵀ = B̃ᵀB̃ + ε I`: `½‖y‖² − (L⁻¹B̃ᵀτ_c)ᵀ y` under the bounds on `L⁻ᵀ y`.
//!
//! [`AllocationMethod::PseudoInverse`] is the classical baseline: the weighted pseudo-inverse
//! `f = W⁻¹ B_bᵀ (B_b W⁻¹ B_bᵀ)⁻¹ τ_c`, each force then clipped at its limit (which changes the
//! wrench produced wherever a force saturates).

use crate::ControlError;
use crate::qp::DenseQp;

mod solve;

/// How a base wrench becomes thruster forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AllocationMethod {
    /// The bounded program (A), then (B) when (A) is infeasible.
    Qp,
    /// The weighted pseudo-inverse, clipped at the limits.
    PseudoInverse,
}

/// What the last allocation achieved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AllocationReport {
    /// `B_b f − τ_c` (N, N·m).
    pub residual: [f64; 6],
    /// Whether program (A) was feasible (the wrench reproduced within rounding); always `false`
    /// for the pseudo-inverse.
    pub exact: bool,
    /// Forces at their limit (within 1e-9 relative).
    pub saturated: usize,
}

/// The regularisation of program (B) on the thrust, relative to the residual's weight.
pub const LS_REGULARISATION: f64 = 1e-9;

/// Workspace of the allocation for `m` thrusters. Allocates only in [`ThrustAllocator::new`].
#[derive(Debug, Clone)]
pub struct ThrustAllocator {
    method: AllocationMethod,
    max_force: Vec<f64>,
    weight: Vec<f64>,
    /// (A) in `z` (m − 6 variables, 2m rows), when m > 6.
    exact: Option<DenseQp>,
    /// (B) in `y` (m variables, 2m rows).
    ls: DenseQp,
    /// `B̃ᵀ` (m × 6) reduced to `R` in place; `Q` (m × m); the Householder vector.
    a: Vec<f64>,
    q: Vec<f64>,
    v: Vec<f64>,
    /// `f̃_p`, then the scaled forces.
    fp: Vec<f64>,
    /// `L` (m × m, lower), the rows of `L⁻ᵀ` (m × m).
    l: Vec<f64>,
    linv_t: Vec<f64>,
    h: Vec<f64>,
    lin: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    force: Vec<f64>,
    report: AllocationReport,
}

impl ThrustAllocator {
    /// An allocator for thrusters with limits `max_force` (N, each > 0) and cost weights `weight`
    /// (each > 0; the cost is `½ Σ w_k f_k²`).
    ///
    /// # Errors
    /// [`ControlError::WrongLength`] when the two lists differ in length or are empty,
    /// [`ControlError::BadSetting`] for a limit or weight that is not finite and positive.
    pub fn new(
        method: AllocationMethod,
        max_force: Vec<f64>,
        weight: Vec<f64>,
    ) -> Result<Self, ControlError> {
        let m = max_force.len();
        if m == 0 || weight.len() != m {
            return Err(ControlError::WrongLength {
                what: "thrust allocation weights (one per thruster, at least one thruster)",
                expected: m.max(1),
                found: weight.len(),
            });
        }
        for (field, list) in [
            ("allocation max_force", &max_force),
            ("allocation weight", &weight),
        ] {
            if let Some(v) = list.iter().find(|v| !(**v > 0.0 && v.is_finite())) {
                return Err(ControlError::BadSetting {
                    field,
                    value: *v,
                    valid: "a finite value > 0 for every thruster",
                });
            }
        }
        Ok(Self {
            method,
            exact: (m > 6).then(|| DenseQp::new(m - 6, 2 * m)),
            ls: DenseQp::new(m, 2 * m),
            a: vec![0.0; 6 * m],
            q: vec![0.0; m * m],
            v: vec![0.0; m],
            fp: vec![0.0; m],
            l: vec![0.0; m * m],
            linv_t: vec![0.0; m * m],
            h: vec![1.0; m],
            lin: vec![0.0; m],
            g: vec![0.0; 2 * m * m],
            b: vec![0.0; 2 * m],
            force: vec![0.0; m],
            report: AllocationReport::default(),
            max_force,
            weight,
        })
    }

    /// Number of thrusters.
    pub fn thrusters(&self) -> usize {
        self.max_force.len()
    }

    /// The method.
    pub fn method(&self) -> AllocationMethod {
        self.method
    }

    /// The limits (N).
    pub fn max_force(&self) -> &[f64] {
        &self.max_force
    }

    /// The forces of the last allocation (N).
    pub fn forces(&self) -> &[f64] {
        &self.force
    }

    /// What the last allocation achieved.
    pub fn report(&self) -> AllocationReport {
        self.report
    }

    /// Forces for the wrench `tau` through `b_base` (6 × m, row-major). Allocates nothing.
    ///
    /// # Errors
    /// [`ControlError::WrongLength`] for a matrix of the wrong size, [`ControlError::BadSetting`]
    /// for a non-finite wrench or matrix, [`ControlError::Allocation`] if the solver fails
    /// (never seen: (B) is always feasible).
    pub fn allocate(&mut self, b_base: &[f64], tau: &[f64; 6]) -> Result<&[f64], ControlError> {
        let m = self.thrusters();
        if b_base.len() != 6 * m {
            return Err(ControlError::WrongLength {
                what: "base rows of the thruster matrix (6 × thrusters)",
                expected: 6 * m,
                found: b_base.len(),
            });
        }
        for (field, list) in [
            ("commanded base wrench", &tau[..]),
            ("thruster matrix", b_base),
        ] {
            if let Some(v) = list.iter().find(|v| !v.is_finite()) {
                return Err(ControlError::BadSetting {
                    field,
                    value: *v,
                    valid: "finite numbers",
                });
            }
        }
        let exact = match self.method {
            AllocationMethod::Qp => self.qp(b_base, tau)?,
            AllocationMethod::PseudoInverse => {
                self.pseudo_inverse(b_base, tau);
                false
            }
        };
        let mut residual = [0.0; 6];
        for (r, out) in residual.iter_mut().enumerate() {
            *out = (0..m)
                .map(|k| b_base[r * m + k] * self.force[k])
                .sum::<f64>()
                - tau[r];
        }
        let saturated = (0..m)
            .filter(|&k| self.force[k].abs() >= self.max_force[k] * (1.0 - 1e-9))
            .count();
        self.report = AllocationReport {
            residual,
            exact,
            saturated,
        };
        Ok(&self.force)
    }
}
