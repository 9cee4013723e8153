//! The error type of the crate.

/// Everything that can go wrong when designing or evaluating the game controller.
///
/// Every variant carries the numbers that violated the condition, so a message can be
/// acted upon without a debugger.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum H2HinfError {
    /// γ ≤ 2/√3: the interval (22) for `k` is empty, Lemma 1 has no solution.
    #[error(
        "gamma = {gamma} is too small: Lemma 1 needs gamma > 2/sqrt(3) = {bound:.6} (eq. 24); \
         choose gamma with some margin above the bound (the paper uses 1.2)"
    )]
    GammaTooSmall {
        /// The attenuation level given.
        gamma: f64,
        /// The bound 2/√3.
        bound: f64,
    },
    /// A scalar design constant that must be positive and finite is not.
    #[error("{name} = {value} is invalid: it must be a finite number greater than zero")]
    NotPositive {
        /// Name of the constant (`b1`, `b2`, `kappa`).
        name: &'static str,
        /// The value given.
        value: f64,
    },
    /// A vector or matrix has the wrong size.
    #[error("{what} has {found} entries where {expected} are needed")]
    DimensionMismatch {
        /// What was measured.
        what: &'static str,
        /// Size required.
        expected: usize,
        /// Size found.
        found: usize,
    },
    /// A matrix that must be symmetric is not.
    #[error(
        "{which} must be symmetric, but its largest asymmetry |{which}[{row}][{col}] - {which}[{col}][{row}]| is {asymmetry:e}"
    )]
    NotSymmetric {
        /// Name of the matrix.
        which: &'static str,
        /// Row of the largest asymmetry.
        row: usize,
        /// Column of the largest asymmetry.
        col: usize,
        /// Size of the largest asymmetry.
        asymmetry: f64,
    },
    /// A condition of Theorem 1 on R1, R2 fails: a matrix that must be positive definite is not.
    #[error(
        "Theorem 1 needs {which} > 0, but its smallest eigenvalue is {min_eig:e}; \
         R1, R2 must satisfy R1 > 0, R2 > 0, R2 > R1 and R_i (R1 + R2) + (R1 + R2) R_i > 0"
    )]
    NotPositiveDefinite {
        /// The matrix expression, e.g. `R2 - R1`.
        which: &'static str,
        /// Its smallest eigenvalue.
        min_eig: f64,
    },
    /// Assumption 2 (eq. 15) fails at some state: `Q_i12ᵀ Q_i12 < b1 b2 I`.
    #[error(
        "Assumption 2 (eq. 15) fails for Q{player}12 at joint {joint}: Q{player}12² = {value:e} is not below b1·b2 = {bound:e}"
    )]
    AssumptionTwo {
        /// 1 or 2.
        player: u8,
        /// Joint index, 1-based.
        joint: usize,
        /// `Q_i12[joint]²`.
        value: f64,
        /// `b1 b2`.
        bound: f64,
    },
    /// A 2×2 per-joint block of Q_i is not positive semidefinite (or not finite).
    #[error(
        "Q{player} at joint {joint} is not a finite positive semidefinite weight: \
         (Q{player}11, Q{player}12, Q{player}22) = ({q11:e}, {q12:e}, {q22:e})"
    )]
    WeightNotPsd {
        /// 1 or 2.
        player: u8,
        /// Joint index, 1-based.
        joint: usize,
        /// Diagonal entry of the upper-left block.
        q11: f64,
        /// Diagonal entry of the off-diagonal block.
        q12: f64,
        /// Diagonal entry of the lower-right block.
        q22: f64,
    },
    /// A weight matrix couples different joints: the algebraic P̄ solution is implemented
    /// for weights whose four n×n blocks are diagonal (see the crate documentation).
    #[error(
        "{which}[{row}][{col}] = {value:e} couples two different joints; this implementation of Lemma 1 \
         needs each n×n block of the weights to be diagonal (a non-diagonal Cholesky factor P212 makes \
         the products of eq. (29) non-symmetric)"
    )]
    NonDiagonalWeight {
        /// Name of the matrix.
        which: &'static str,
        /// Row (0-based) of the offending entry.
        row: usize,
        /// Column (0-based) of the offending entry.
        col: usize,
        /// Its value.
        value: f64,
    },
}
