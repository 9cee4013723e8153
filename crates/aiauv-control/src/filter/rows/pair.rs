//! The row of a collision pair of (50): the surface clearance of two links' cores.

use super::sliding::sliding;
use super::{RowGeometry, interior};
use crate::BarrierWeights;
use crate::filter::FilterState;

/// The row of collision pair `p`: `j_q` into `jq`.
pub(in crate::filter) fn pair_row(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    p: usize,
    clearance: f64,
    jq: &mut [f64],
) -> RowGeometry {
    let pair = w.collision.pairs()[p];
    let (pa, pb) = w.collision.closest_points(st.pose, p);
    let r = pb - pa;
    let d = r.norm().max(1e-12);
    let nrm = r / d;
    let h = d - w.collision.radius_sq()[p].sqrt() - clearance;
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
    let slide = match w.collision.shape() {
        aiauv_model::LinkShape::Sphere => 0.0,
        aiauv_model::LinkShape::Capsule => {
            let (s, t) = w.collision.closest_parameters(st.pose, p);
            let axis = |link: usize, sign: f64| {
                let (a0, b0) = w.collision.core(st.pose, link);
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
