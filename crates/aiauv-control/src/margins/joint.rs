//! A joint's limit barrier (47): `|q_i|` must stay below `q_lim,i`. Its messages, where it is
//! crossed, and its rows of the safety filter (`h = limit_i ∓ q_i` against the physical limit,
//! of the joint alone).

use super::row::RowGeometry;
use super::{Located, MarginEvent};
use crate::BarrierWeights;
use crate::filter_inputs::FilterState;
use aiauv_model::{ChainPose, WorldContext};

/// Whether joint `i`'s limit is a pole of `w` (`β^l_i ≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights, i: usize) -> bool {
    w.beta_l[i] != 0.0
}

/// `joint 2` for the 0-based joint `i`.
pub(super) fn name(i: usize) -> String {
    format!("joint {}", i + 1)
}

pub(super) fn say(i: usize, w: &BarrierWeights, event: MarginEvent) -> String {
    let joint = name(i);
    match event {
        MarginEvent::Crossed => format!("{joint} crossed its barrier limit ±{:.6} rad", w.q_lim[i]),
        MarginEvent::XiCrossed | MarginEvent::XiNear => format!(
            "the ξ configuration of {joint} {} the barrier limit ±{:.6} rad (the controller's weights pass a pole)",
            super::xi_verb(event),
            w.q_lim[i]
        ),
        MarginEvent::Predicted => format!("predicted physical limit of {joint}"),
        MarginEvent::Sampled => format!("{joint} at its limit"),
    }
}

/// The joint's origin (that of the link after it), and the two links it joins; `None` for a
/// joint past the chain's last link.
pub(super) fn locate(
    w: &BarrierWeights,
    pose: &ChainPose,
    ctx: &WorldContext,
    i: usize,
) -> Option<Located> {
    (i + 1 < w.chain.links()).then(|| Located {
        point: ctx.base_p + ctx.base_r * pose.origins[i + 1],
        links: vec![i, i + 1],
    })
}

/// The row of joint `i`'s upper (`upper`) or lower limit `limit`: `j_q = ∓e_i` into `jq`,
/// no base part, no kinematic rest.
pub(crate) fn joint_row(
    st: &FilterState<'_>,
    i: usize,
    upper: bool,
    limit: f64,
    jq: &mut [f64],
) -> RowGeometry {
    let sign = if upper { -1.0 } else { 1.0 };
    jq.fill(0.0);
    jq[i] = sign;
    RowGeometry {
        base: [0.0; 6],
        kinematic: 0.0,
        hdot: sign * st.qdot[i],
        h: limit + sign * st.q[i],
    }
}
