//! The geometry of each margin's row in the safety filter: `h`, `ḣ`, and `ḧ` split into the part
//! linear in the acceleration `ζ̇ = (ν̇_b, q̈)` and the kinematic rest,
//!
//! ```text
//! ḧ = j_b·ν̇_b + j_q·q̈ + κ,
//! ```
//!
//! `j_b` (6) the coefficients of the base's acceleration (zero for a pair or a joint: both links
//! move with the base, and a distance is invariant under it), `j_q` (n) those of the joints, `κ`
//! the terms of the velocities alone (the turning normal, `J̇ζ`, the sliding of capsule points).
//! The program ([`crate::SafetyFilter`]) then composes them with the base's response
//! `ν̇_b = A q̈ + a + E δ` and with the model error ([`crate::filter::Uncertainty`]).
//!
//! Each kind's row is in the kind's own file, beside its messages ([`super::row_geometry`]
//! dispatches); the sliding of closest points both kinds of distance share is in `sliding.rs`,
//! the obstacle rows' distance screen in `obstacle_bounds.rs`.

use nalgebra::Vector3;

/// A row's geometry at the present state; `j_q` is written into the caller's slice.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct RowGeometry {
    /// `j_b`: coefficients of `ν̇_b = (v̇, ω̇)` (base coordinates) in `ḧ`.
    pub base: [f64; 6],
    /// `κ`: the part of `ḧ` that needs no acceleration.
    pub kinematic: f64,
    /// `ḣ`.
    pub hdot: f64,
    /// `h`.
    pub h: f64,
}

/// `[x]×` applied: `x × y`.
pub(super) fn cross(x: &Vector3<f64>, y: &Vector3<f64>) -> Vector3<f64> {
    x.cross(y)
}

/// Whether a closest-point parameter lies strictly inside its segment (free to slide).
pub(super) fn interior(s: f64) -> bool {
    s > 0.0 && s < 1.0
}
