//! A joint's limit barrier (47): `|q_i|` must stay below `q_lim,i`. Its term `β^l_i g^l_i(q_i)`
//! of the weights (46), its value (the pole's argument `q_lim,i² - q_i²`, computed from `q`), its
//! messages, where it is crossed, and its rows of the safety filter (`h = limit_i ∓ q_i` against
//! the physical limit, of the joint alone).

use super::row::RowGeometry;
use super::{Located, MarginEvent, MarginId, MarginLayout};
use crate::filter_inputs::FilterState;
use crate::{BarrierCache, BarrierWeights};
use aiauv_model::{ChainPose, WorldContext, joint_limit, joint_limit_derivative};

/// One margin per joint, after the pairs.
pub(super) fn lay_out(w: &BarrierWeights, layout: &mut MarginLayout) {
    layout.joints = w.q_d.len();
    layout.ids.extend((0..layout.joints).map(MarginId::Joint));
}

/// `dg^l_i/dq_i` of every joint with `derivatives` (the values are taken in [`weight`]).
pub(super) fn evaluate(w: &BarrierWeights, c: &mut BarrierCache, derivatives: bool) {
    if derivatives {
        for i in 0..w.q_d.len() {
            c.dgl[i] = joint_limit_derivative(c.q[i], w.model.q_lim[i]);
        }
    }
}

/// `β^l_i g^l_i(q_i)`.
pub(super) fn weight(w: &BarrierWeights, c: &BarrierCache, i: usize) -> f64 {
    w.model.beta_l[i] * joint_limit(c.q[i], w.model.q_lim[i])
}

/// `j ↦ cot_j β^l_j dg^l_j/dq_j` (joint `j`'s barrier is of `q_j` alone).
pub(super) fn pullback<'a>(
    w: &'a BarrierWeights,
    c: &'a BarrierCache,
    cot: &'a [f64],
) -> impl Fn(usize) -> f64 + 'a {
    move |j| cot[j] * w.model.beta_l[j] * c.dgl[j]
}

/// `q_lim,i² - q_i²`, the argument of joint `i`'s pole at `q`.
pub(super) fn pole(w: &BarrierWeights, q: &[f64], i: usize) -> f64 {
    w.model.q_lim[i] * w.model.q_lim[i] - q[i] * q[i]
}

impl MarginLayout {
    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.joints
    }
}

/// Whether joint `i`'s limit is a pole of `w` (`β^l_i ≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights, i: usize) -> bool {
    w.model.beta_l[i] != 0.0
}

/// `joint 2` for the 0-based joint `i`.
pub(super) fn name(i: usize) -> String {
    format!("joint {}", i + 1)
}

pub(super) fn say(i: usize, w: &BarrierWeights, event: MarginEvent) -> String {
    let joint = name(i);
    match event {
        MarginEvent::Crossed => format!(
            "{joint} crossed its barrier limit ±{:.6} rad",
            w.model.q_lim[i]
        ),
        MarginEvent::XiCrossed | MarginEvent::XiNear => format!(
            "the ξ configuration of {joint} {} the barrier limit ±{:.6} rad (the controller's weights pass a pole)",
            super::xi_verb(event),
            w.model.q_lim[i]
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
    (i + 1 < w.model.chain.links()).then(|| Located {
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
