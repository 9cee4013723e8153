//! A collision pair of (50): two links whose cores must stay `ρ_ij` apart. Its term
//! `β^c_i g^c(q)` of the weights (46), its values (the pole's argument `d_ij - ρ_ij²` and the
//! surface clearance), its messages, where it is crossed, and its row of the safety filter (the
//! surface clearance of the two links' cores).

use super::row::{RowGeometry, interior};
use super::sliding::sliding;
use super::values::pose_of;
use super::{Located, MarginEvent, MarginId, MarginLayout, MarginValues};
use crate::filter_inputs::FilterState;
use crate::{BarrierCache, BarrierWeights};
use aiauv_model::{ChainPose, LinkShape, WorldContext};

/// The pairs' margins, first in the layout.
pub(super) fn lay_out(w: &BarrierWeights, layout: &mut MarginLayout) {
    layout.pairs = w
        .model
        .collision
        .pairs()
        .iter()
        .map(|p| (p.i, p.j))
        .collect();
    layout
        .ids
        .extend((0..layout.pairs.len()).map(MarginId::Pair));
}

/// `g^c(q)` at the cache's pose, and `∂g^c/∂q` with `derivatives`.
pub(super) fn evaluate(w: &BarrierWeights, c: &mut BarrierCache, derivatives: bool) {
    let grad = derivatives.then_some(&mut c.grad_gc[..]);
    c.gc = w.model.collision.value_grad(&c.pose, grad);
}

/// `β^c_i g^c(q)`.
pub(super) fn weight(w: &BarrierWeights, c: &BarrierCache, i: usize) -> f64 {
    w.model.beta_c[i] * c.gc
}

/// `j ↦ (Σ_k cot_k β^c_k) ∂g^c/∂q_j`.
pub(super) fn pullback<'a>(
    w: &BarrierWeights,
    c: &'a BarrierCache,
    cot: &[f64],
) -> impl Fn(usize) -> f64 + 'a {
    super::shared_barrier_pullback(&w.model.beta_c, &c.grad_gc, cot)
}

/// The pole's arguments and the clearances of every pair at `v`'s pose.
pub(super) fn values(w: &BarrierWeights, v: &mut MarginValues) {
    w.model
        .collision
        .margins_and_clearances(&v.pose, &mut v.pair_pole, &mut v.pair_clearance);
}

impl MarginId {
    /// The pair (0-based index into the pair list) of a collision-pair margin.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert_eq!(MarginId::Pair(4).pair(), Some(4));
    /// assert_eq!(MarginId::Joint(4).pair(), None);
    /// ```
    pub fn pair(&self) -> Option<usize> {
        match *self {
            MarginId::Pair(k) => Some(k),
            _ => None,
        }
    }
}

impl MarginLayout {
    /// Number of collision pairs.
    pub fn pairs(&self) -> usize {
        self.pairs.len()
    }
}

impl MarginValues {
    /// Surface clearance `√d_ij - ρ_ij` (m) of each collision pair at the joint error `q̃` into
    /// `out` (the values of [`MarginValues::pair_clearance`]), the pose taken from `known` when
    /// it is at that configuration, else evaluated into `pose` (`q` a buffer of `n`). Allocates
    /// nothing.
    pub fn pair_clearances_reusing(
        w: &BarrierWeights,
        q_tilde: &[f64],
        known: &BarrierCache,
        buffers: (&mut [f64], &mut ChainPose),
        out: &mut [f64],
    ) {
        let (q, pose) = buffers;
        for i in 0..q.len() {
            q[i] = q_tilde[i] + w.q_d[i];
        }
        let pose = pose_of(&w.model.chain, q, known, pose);
        w.model.collision.clearances(pose, out);
    }
}

/// Whether the pairs are poles of `w` (some `β^c_i ≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights) -> bool {
    w.model.beta_c.iter().any(|b| *b != 0.0)
}

/// `links 3 and 7` for the 0-based links `(i, j)`.
pub(super) fn name((i, j): (usize, usize)) -> String {
    format!("links {} and {}", i + 1, j + 1)
}

pub(super) fn say((i, j): (usize, usize), w: &BarrierWeights, event: MarginEvent) -> String {
    let links = name((i, j));
    match event {
        MarginEvent::Crossed => {
            let shapes = match w.model.collision.shape() {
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
    let (a, b) = w.model.collision.closest_points(pose, k);
    let p = w.model.collision.pairs()[k];
    Located {
        point: ctx.base_p + ctx.base_r * (0.5 * (a + b)),
        links: vec![p.i, p.j],
    }
}

/// The row of collision pair `p`: `j_q` into `jq`.
pub(crate) fn pair_row(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    p: usize,
    clearance: f64,
    jq: &mut [f64],
) -> RowGeometry {
    let pair = w.model.collision.pairs()[p];
    let (pa, pb) = w.model.collision.closest_points(st.pose, p);
    let r = pb - pa;
    let d = r.norm().max(1e-12);
    let nrm = r / d;
    let h = d - w.model.collision.radius_sq()[p].sqrt() - clearance;
    let (va, vb) = (
        st.pose.point_velocity(pair.i, &pa, st.qdot),
        st.pose.point_velocity(pair.j, &pb, st.qdot),
    );
    let dv = vb - va;
    let hdot = nrm.dot(&dv);
    let (ba, bb) = (
        st.pose.point_bias(pair.i, &pa, st.qdot),
        st.pose.point_bias(pair.j, &pb, st.qdot),
    );
    let tangential = dv - nrm * hdot;
    // Capsules: a closest point inside its segment slides along it (r = p_j(t) − p_i(s)).
    let slide = match w.model.collision.shape() {
        aiauv_model::LinkShape::Sphere => 0.0,
        aiauv_model::LinkShape::Capsule => {
            let (s, t) = w.model.collision.closest_parameters(st.pose, p);
            let axis = |link: usize, sign: f64| {
                let (a0, b0) = w.model.collision.core(st.pose, link);
                let rate = st.pose.point_velocity(link, &b0, st.qdot)
                    - st.pose.point_velocity(link, &a0, st.qdot);
                ((b0 - a0) * sign, rate * sign)
            };
            let free = [
                interior(s).then(|| axis(pair.i, -1.0)),
                interior(t).then(|| axis(pair.j, 1.0)),
            ];
            sliding(&nrm, d, &dv, &free)
        }
    };
    let kinematic = nrm.dot(&(bb - ba)) + tangential.norm_squared() / d - slide;
    for (k, jk) in jq.iter_mut().enumerate() {
        let col = st.pose.point_jacobian_column(pair.j, &pb, k)
            - st.pose.point_jacobian_column(pair.i, &pa, k);
        *jk = nrm.dot(&col);
    }
    RowGeometry {
        base: [0.0; 6],
        kinematic,
        hdot,
        h,
    }
}
