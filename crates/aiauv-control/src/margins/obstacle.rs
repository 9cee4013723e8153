//! An (obstacle, link) pair of the obstacle barrier: a link's surface must stay off an
//! obstacle's.

use super::{Located, MarginEvent};
use crate::BarrierWeights;
use aiauv_model::geometry::{Shape, link_contact};
use aiauv_model::{ChainPose, WorldContext};

/// Whether obstacle `o` is a pole of `w` (some `β^o_i ≠ 0` and its weight `≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights, o: usize) -> bool {
    w.obstacles.has_pole(o)
}

/// `link 7 and obstacle "pipe"` for the 0-based `link`.
pub(super) fn name(link: usize, obstacle: &str) -> String {
    format!("link {} and obstacle {obstacle:?}", link + 1)
}

pub(super) fn say(link: usize, obstacle: &str, event: MarginEvent) -> String {
    let l = link + 1;
    match event {
        MarginEvent::Crossed => format!("link {l} hit obstacle {obstacle:?}"),
        MarginEvent::XiCrossed | MarginEvent::XiNear => format!(
            "the ξ configuration of link {l} {} the barrier of obstacle {obstacle:?} (the controller's weights pass a pole)",
            super::xi_verb(event)
        ),
        MarginEvent::Predicted => {
            format!("predicted clearance of link {l} to obstacle {obstacle:?}")
        }
        MarginEvent::Sampled => format!("link {l} touches obstacle {obstacle}"),
    }
}

/// The point of the link's surface nearest the obstacle `shape`, and the link.
pub(super) fn locate(
    w: &BarrierWeights,
    pose: &ChainPose,
    ctx: &WorldContext,
    shape: &Shape,
    link: usize,
) -> Located {
    let (a, b, rad) = w.obstacles.link_core(&w.chain, pose, ctx, link);
    let k = link_contact(&a, &b, rad, shape);
    Located {
        point: k.point - k.normal * rad,
        links: vec![link],
    }
}
