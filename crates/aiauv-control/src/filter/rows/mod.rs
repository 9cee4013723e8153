//! The geometry of each barrier row: `h`, `ḣ`, and `ḧ` split into the part linear in the
//! acceleration `ζ̇ = (ν̇_b, q̈)` and the kinematic rest,
//!
//! ```text
//! ḧ = j_b·ν̇_b + j_q·q̈ + κ,
//! ```
//!
//! `j_b` (6) the coefficients of the base's acceleration (zero for a pair or a joint: both links
//! move with the base, and a distance is invariant under it), `j_q` (n) those of the joints, `κ`
//! the terms of the velocities alone (the turning normal, `J̇ζ`, the sliding of capsule points).
//! The program ([`super::SafetyFilter`]) then composes them with the base's response
//! `ν̇_b = A q̈ + a + E δ` and with the model error ([`super::Uncertainty`]).
//!
//! One file per kind of barrier: `pair.rs` (the collision pairs of (50)), `joint.rs` (the limits
//! (47)), `obstacle.rs` (an (obstacle, link) pair) with the obstacle rows' distance screen in
//! `obstacle_bounds.rs`, and the sliding of closest points both kinds of distance share in
//! `sliding.rs`; this file holds the row's geometry type, the one dispatch from a margin to its
//! kind's row ([`geometry`]), and the cross product.

mod joint;
mod obstacle;
mod obstacle_bounds;
mod pair;
mod sliding;

pub(super) use obstacle_bounds::{LinkRates, Screen, obstacle_screen};

use super::FilterState;
use crate::BarrierWeights;
use crate::margins::MarginId;
use nalgebra::Vector3;

/// The geometry of the row of margin `id` (its side `upper`, for a joint's limit) at the state
/// `st`, its `j_q` into `jq`: the collision pair's, the joint's against its physical limit in
/// `limits`, the (obstacle, link) pair's; the distances less `clearance`. `None` for an
/// obstacle's row without the base's motion (the row is then void).
pub(super) fn geometry(
    id: MarginId,
    upper: bool,
    w: &BarrierWeights,
    st: &FilterState<'_>,
    limits: &[f64],
    clearance: f64,
    jq: &mut [f64],
) -> Option<RowGeometry> {
    Some(match id {
        MarginId::Pair(p) => pair::pair_row(w, st, p, clearance, jq),
        MarginId::Joint(i) => joint::joint_row(st, i, upper, limits[i], jq),
        MarginId::Obstacle { obstacle, link } => {
            obstacle::obstacle_row(w, st, st.base.as_ref()?, obstacle, link, clearance, jq)
        }
    })
}

/// A row's geometry at the present state; `j_q` is written into the caller's slice.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct RowGeometry {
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
fn cross(x: &Vector3<f64>, y: &Vector3<f64>) -> Vector3<f64> {
    x.cross(y)
}

/// Whether a closest-point parameter lies strictly inside its segment (free to slide).
fn interior(s: f64) -> bool {
    s > 0.0 && s < 1.0
}
