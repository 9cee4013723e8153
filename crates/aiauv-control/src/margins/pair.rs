//! A collision pair of (50): two links whose cores must stay `ρ_ij` apart.

use super::{Located, MarginEvent};
use crate::BarrierWeights;
use aiauv_model::{ChainPose, LinkShape, WorldContext};

/// Whether the pairs are poles of `w` (some `β^c_i ≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights) -> bool {
    w.beta_c.iter().any(|b| *b != 0.0)
}

/// `links 3 and 7` for the 0-based links `(i, j)`.
pub(super) fn name((i, j): (usize, usize)) -> String {
    format!("links {} and {}", i + 1, j + 1)
}

pub(super) fn say((i, j): (usize, usize), w: &BarrierWeights, event: MarginEvent) -> String {
    let links = name((i, j));
    match event {
        MarginEvent::Crossed => {
            let shapes = match w.collision.shape() {
                LinkShape::Sphere => "spheres",
                LinkShape::Capsule => "capsules",
            };
            format!("{links} collided (their {shapes} overlap)")
        }
        MarginEvent::XiCrossed | MarginEvent::XiNear => format!(
            "the ξ configuration ξ_q + q_d {} the collision barrier of {links} (the controller's weights pass a pole)",
            super::xi_verb(event)
        ),
        MarginEvent::Predicted => format!("predicted clearance of {links}"),
        MarginEvent::Sampled => format!("{links} overlap"),
    }
}

/// Midway between the pair's closest points, both links.
pub(super) fn locate(
    w: &BarrierWeights,
    pose: &ChainPose,
    ctx: &WorldContext,
    k: usize,
) -> Located {
    let (a, b) = w.collision.closest_points(pose, k);
    let p = w.collision.pairs()[k];
    Located {
        point: ctx.base_p + ctx.base_r * (0.5 * (a + b)),
        links: vec![p.i, p.j],
    }
}
