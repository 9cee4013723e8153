//! # h2hinf — mixed H2/H∞ control of double integrators as a differential game
//!
//! The general method of Sec. II of *Collision Avoidance using Mixed H2/H∞ Control for an
//! Articulated Intervention-AUV*, for the double integrator (13)
//!
//! ```text
//! ẋ = [0 I; 0 0] x + [0; I] w + [0; I] u,     x = [q̃; q̇] ∈ R^{2n},  u, w ∈ R^n
//! ```
//!
//! with state-dependent performance weights `h_iᵀ h_i = xᵀ Q_i(x) x` supplied through the
//! [`StateWeights`] trait. The crate knows nothing about robots: any system that feedback
//! linearisation brings to double-integrator form can use it.
//!
//! ## The construction
//! - **Lemma 1** ([`PJoint`], [`DensePBar`]): the algebraic P̄ solution `P1(x) < 0`, `P2(x) > 0` of
//!   the matrix equations (16), with `k = 1 + γ² - √(1 + γ⁴)` (23), `a = 1/(1 - 2k/γ²)`,
//!   `P212 P212ᵀ = a (Q111 + Q211 + b1 I)` (25), `P222² = a (Q122 + Q222 + b2 I + P212ᵀ + P212)`
//!   (28), `P211 = -P111 = P212 P222 / a` (29), `P112 = -k P212`, `P122 = -k P222` (36).
//! - **Extended value functions** (9): `V1 = ½ xᵀP1(ξ)x - ½ (x-ξ)ᵀR1(x-ξ)`,
//!   `V2 = ½ xᵀP2(ξ)x + ½ (x-ξ)ᵀR2(x-ξ)`, with the P̄ solution frozen at the extension ξ.
//! - **Extension dynamics** (11): `ξ̇ = -κ (∂V2/∂ξ - ∂V1/∂ξ)ᵀ`.
//! - **Strategies** (12): `u* = -g2ᵀ ∂V2/∂xᵀ`, `w* = -(1/γ²) g1ᵀ ∂V1/∂xᵀ`.
//! - **Certificate** (10): `HJI1 ≥ 0`, `HJI2 ≤ 0`, in the form derived from the Hamiltonians
//!   (consistent with (16)) and in the form printed in the paper ([`Certificate`]).
//!
//! ## Scope
//! The n×n blocks of the weights must be diagonal (the paper's weights are): then every block of
//! the P̄ solution is diagonal, the products of (29) are symmetric and (16) holds exactly. A
//! non-diagonal weight is refused by [`BlockDiag::from_dense`] with
//! [`H2HinfError::NonDiagonalWeight`]. `R1`, `R2` may be any matrices meeting Theorem 1.

mod controller;
mod design;
mod error;
mod pbar;
mod weights;

pub use controller::{Certificate, GameController};
pub use design::{Design, GAMMA_BOUND};
pub use error::H2HinfError;
pub use pbar::{DensePBar, PJoint};
pub use weights::{BlockDiag, ConstantWeights, StateWeights, WeightBlocks};
