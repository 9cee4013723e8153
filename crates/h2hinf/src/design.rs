//! Design constants of the game controller and their validation (Theorem 1, eq. 24).

use crate::H2HinfError;
use nalgebra::{DMatrix, SymmetricEigen};

/// 2/√3: the lower bound on γ of eq. (24).
pub const GAMMA_BOUND: f64 = 1.154_700_538_379_251_5;

/// The design constants of the mixed H2/H∞ controller for a double integrator with `n` joints.
///
/// `R1`, `R2` act on the full extended state `x - ξ ∈ R^{2n}` (ordered `[q̃; q̇]`).
/// Construct with [`Design::new`], which checks every condition of Theorem 1 and Lemma 1.
#[derive(Debug, Clone, PartialEq)]
pub struct Design {
    n: usize,
    gamma: f64,
    b1: f64,
    b2: f64,
    kappa: f64,
    r1: DMatrix<f64>,
    r2: DMatrix<f64>,
    k: f64,
    a: f64,
}

/// Smallest eigenvalue of a symmetric matrix.
pub(crate) fn min_eigenvalue(m: &DMatrix<f64>) -> f64 {
    SymmetricEigen::new(m.clone()).eigenvalues.min()
}

fn check_symmetric(which: &'static str, m: &DMatrix<f64>) -> Result<(), H2HinfError> {
    let (mut worst, mut at) = (0.0_f64, (0, 0));
    for i in 0..m.nrows() {
        for j in 0..i {
            let d = (m[(i, j)] - m[(j, i)]).abs();
            if d > worst || d.is_nan() {
                worst = d;
                at = (i, j);
            }
        }
    }
    let scale = m.amax().max(1.0);
    if !(worst <= 1e-12 * scale) || m.iter().any(|v| !v.is_finite()) {
        return Err(H2HinfError::NotSymmetric {
            which,
            row: at.0,
            col: at.1,
            asymmetry: worst,
        });
    }
    Ok(())
}

fn check_pd(which: &'static str, m: &DMatrix<f64>) -> Result<(), H2HinfError> {
    let min_eig = min_eigenvalue(m);
    if !(min_eig > 0.0) {
        return Err(H2HinfError::NotPositiveDefinite { which, min_eig });
    }
    Ok(())
}

impl Design {
    /// Builds and validates a design.
    ///
    /// # Errors
    /// - [`H2HinfError::GammaTooSmall`] if `gamma ≤ 2/√3` (eq. 24);
    /// - [`H2HinfError::NotPositive`] if `b1`, `b2` or `kappa` is not a positive finite number;
    /// - [`H2HinfError::DimensionMismatch`] if `R1` or `R2` is not `2n × 2n`;
    /// - [`H2HinfError::NotSymmetric`] if `R1` or `R2` is not symmetric;
    /// - [`H2HinfError::NotPositiveDefinite`] if one of `R1 > 0`, `R2 > 0`, `R2 - R1 > 0`,
    ///   `R_i(R1+R2) + (R1+R2)R_i > 0` (Theorem 1) fails.
    ///
    /// ```
    /// use h2hinf::{Design, H2HinfError};
    /// use nalgebra::DMatrix;
    /// let r = |d: f64| DMatrix::from_row_slice(2, 2, &[d, -1.0, -1.0, d]);
    /// let design = Design::new(1, 1.2, 4.5, 1.5, 1.0, r(1.1), r(1.2)).unwrap();
    /// assert!((design.k() - (1.0 + 1.44 - (1.0f64 + 1.2f64.powi(4)).sqrt())).abs() < 1e-15);
    /// let err = Design::new(1, 1.1, 4.5, 1.5, 1.0, r(1.1), r(1.2)).unwrap_err();
    /// assert!(matches!(err, H2HinfError::GammaTooSmall { .. }));
    /// ```
    pub fn new(
        n: usize,
        gamma: f64,
        b1: f64,
        b2: f64,
        kappa: f64,
        r1: DMatrix<f64>,
        r2: DMatrix<f64>,
    ) -> Result<Self, H2HinfError> {
        if n == 0 {
            return Err(H2HinfError::DimensionMismatch {
                what: "the number of joints n",
                expected: 1,
                found: 0,
            });
        }
        if !(gamma > GAMMA_BOUND) || !gamma.is_finite() {
            return Err(H2HinfError::GammaTooSmall {
                gamma,
                bound: GAMMA_BOUND,
            });
        }
        for (name, value) in [("b1", b1), ("b2", b2), ("kappa", kappa)] {
            if !(value > 0.0 && value.is_finite()) {
                return Err(H2HinfError::NotPositive { name, value });
            }
        }
        for (what, m) in [("R1 (rows)", &r1), ("R2 (rows)", &r2)] {
            if m.nrows() != 2 * n {
                return Err(H2HinfError::DimensionMismatch {
                    what,
                    expected: 2 * n,
                    found: m.nrows(),
                });
            }
        }
        for (what, m) in [("R1 (columns)", &r1), ("R2 (columns)", &r2)] {
            if m.ncols() != 2 * n {
                return Err(H2HinfError::DimensionMismatch {
                    what,
                    expected: 2 * n,
                    found: m.ncols(),
                });
            }
        }
        check_symmetric("R1", &r1)?;
        check_symmetric("R2", &r2)?;
        check_pd("R1", &r1)?;
        check_pd("R2", &r2)?;
        check_pd("R2 - R1", &(&r2 - &r1))?;
        let s = &r1 + &r2;
        check_pd("R1 (R1 + R2) + (R1 + R2) R1", &(&r1 * &s + &s * &r1))?;
        check_pd("R2 (R1 + R2) + (R1 + R2) R2", &(&r2 * &s + &s * &r2))?;
        let g2 = gamma * gamma;
        // eq. (23): the root of 2k - 1 - k²/γ² = 1 - 2k/γ² inside the interval (22).
        let k = 1.0 + g2 - (1.0 + g2 * g2).sqrt();
        let a = 1.0 / (1.0 - 2.0 * k / g2);
        Ok(Self {
            n,
            gamma,
            b1,
            b2,
            kappa,
            r1,
            r2,
            k,
            a,
        })
    }

    /// Number of joints `n` (the state has dimension `2n`).
    pub fn n(&self) -> usize {
        self.n
    }
    /// Disturbance attenuation level γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
    /// Constant `b1` of Σ111, Σ211 (eq. 25).
    pub fn b1(&self) -> f64 {
        self.b1
    }
    /// Constant `b2` of Σ122, Σ222 (eq. 27).
    pub fn b2(&self) -> f64 {
        self.b2
    }
    /// Gain κ of the extension dynamics (11).
    pub fn kappa(&self) -> f64 {
        self.kappa
    }
    /// `R1` of the value function V1 (9).
    pub fn r1(&self) -> &DMatrix<f64> {
        &self.r1
    }
    /// `R2` of the value function V2 (9).
    pub fn r2(&self) -> &DMatrix<f64> {
        &self.r2
    }
    /// `k = 1 + γ² - √(1 + γ⁴)` (eq. 23), so that `P112 = -k P212`, `P122 = -k P222` (36).
    pub fn k(&self) -> f64 {
        self.k
    }
    /// `a = 1 / (1 - 2k/γ²)` (before eq. 25).
    pub fn a(&self) -> f64 {
        self.a
    }
}
