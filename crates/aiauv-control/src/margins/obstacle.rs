//! An (obstacle, link) pair of the obstacle barrier: a link's surface must stay off an
//! obstacle's. Its term `β^o_i g^o(q)` of the weights (46), its value (the clearance), its
//! messages, where it is crossed, and its row of the safety filter (the clearance with the
//! base's motion and the sliding of capsule points); the row's distance screen is in
//! `obstacle_bounds.rs`.

use super::row::{RowGeometry, cross, interior};
use super::sliding::{sliding, sliding_gradient};
use super::{Located, MarginEvent, MarginId, MarginLayout, MarginValues};
use crate::filter_inputs::{BaseMotion, FilterState};
use crate::{BarrierCache, BarrierWeights};
use aiauv_model::geometry::{Shape, Turning, link_contact};
use aiauv_model::{ChainPose, WorldContext};
use nalgebra::Vector3;

/// Every (obstacle, link) pair, obstacle-major, after the joints; `names` name the obstacles in
/// messages (`#k` where absent).
pub(super) fn lay_out(w: &BarrierWeights, names: &[String], layout: &mut MarginLayout) {
    for obstacle in 0..w.model.obstacles.count() {
        for &link in &w.model.obstacles.links {
            layout.ids.push(MarginId::Obstacle { obstacle, link });
        }
    }
    layout.obstacle_names = (0..w.model.obstacles.count())
        .map(|o| {
            names
                .get(o)
                .cloned()
                .unwrap_or_else(|| format!("#{}", o + 1))
        })
        .collect();
    layout.obstacle_links = w.model.obstacles.links.clone();
}

/// The checked links' cores in the world and `g^o(q)` at the cache's pose, and `∂g^o/∂q` with
/// `derivatives`; `g^o = 0` without obstacles.
pub(super) fn evaluate(w: &BarrierWeights, c: &mut BarrierCache, derivatives: bool) {
    c.go = if w.context.obstacles.is_empty() {
        0.0
    } else {
        let ctx = &w.context;
        // Sized by `new_cache`; only a change of the checked links after it reallocates.
        let links = w.model.obstacles.links.len();
        if c.cores.len() != links {
            c.cores
                .resize(links, (Default::default(), Default::default(), 0.0));
        }
        w.model
            .obstacles
            .link_cores(&w.model.chain, &c.pose, ctx, &mut c.cores);
        if derivatives {
            w.model
                .obstacles
                .value_grad(&c.pose, ctx, &c.cores, &mut c.grad_go)
        } else {
            w.model.obstacles.value(ctx, &c.cores)
        }
    };
}

/// `β^o_i g^o(q)`.
pub(super) fn weight(w: &BarrierWeights, c: &BarrierCache, i: usize) -> f64 {
    w.model.obstacles.beta_o[i] * c.go
}

/// `j ↦ (Σ_k cot_k β^o_k) ∂g^o/∂q_j`.
pub(super) fn pullback<'a>(
    w: &BarrierWeights,
    c: &'a BarrierCache,
    cot: &[f64],
) -> impl Fn(usize) -> f64 + 'a {
    super::shared_barrier_pullback(&w.model.obstacles.beta_o, &c.grad_go, cot)
}

/// The clearance of every (obstacle, link) pair at `v`'s pose, with the obstacles of
/// `w.context`.
pub(super) fn values(w: &BarrierWeights, v: &mut MarginValues) {
    w.model.obstacles.clearances(
        &w.model.chain,
        &v.pose,
        &w.context,
        &mut v.obstacle_clearance,
    );
}

/// The position of the layout's margin `k`, an (obstacle, link) pair, in
/// [`MarginValues::obstacle_clearance`].
pub(super) fn value_index(layout: &MarginLayout, k: usize) -> usize {
    k - layout.pairs.len() - layout.joints
}

impl MarginId {
    /// The obstacle and the link (both 0-based) of an (obstacle, link) margin.
    ///
    /// ```
    /// use aiauv_control::MarginId;
    /// assert_eq!(MarginId::Obstacle { obstacle: 1, link: 6 }.obstacle(), Some((1, 6)));
    /// assert_eq!(MarginId::Pair(0).obstacle(), None);
    /// ```
    pub fn obstacle(&self) -> Option<(usize, usize)> {
        match *self {
            MarginId::Obstacle { obstacle, link } => Some((obstacle, link)),
            _ => None,
        }
    }
}

impl MarginLayout {
    /// Number of obstacles.
    pub fn obstacles(&self) -> usize {
        self.obstacle_names.len()
    }

    /// The links checked against the obstacles (0-based).
    pub fn obstacle_links(&self) -> &[usize] {
        &self.obstacle_links
    }

    /// Name of obstacle `o`.
    pub fn obstacle_name(&self, o: usize) -> &str {
        &self.obstacle_names[o]
    }
}

impl MarginValues {
    /// Smallest clearance over the links of obstacle `o`, and the link (0-based) where it occurs.
    pub fn nearest_link(&self, layout: &MarginLayout, o: usize) -> (f64, usize) {
        let nl = layout.obstacle_links.len();
        (0..nl)
            .map(|k| {
                (
                    self.obstacle_clearance[o * nl + k],
                    layout.obstacle_links[k],
                )
            })
            .fold(
                (
                    f64::INFINITY,
                    layout.obstacle_links.first().copied().unwrap_or(0),
                ),
                |a, b| if b.0 < a.0 { b } else { a },
            )
    }
}

/// Whether obstacle `o` is a pole of `w` (some `β^o_i ≠ 0` and its weight `≠ 0`).
pub(super) fn has_pole(w: &BarrierWeights, o: usize) -> bool {
    w.model.obstacles.has_pole(o)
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
    let (a, b, rad) = w.model.obstacles.link_core(&w.model.chain, pose, ctx, link);
    let k = link_contact(&a, &b, rad, shape);
    Located {
        point: k.point - k.normal * rad,
        links: vec![link],
    }
}

/// Link `link`'s core (in the world), its contact with the obstacle `shape`, and the contact's
/// point of the link in base coordinates `p_b`, at the pose `pose` and the world of `w.context`:
/// what the obstacle's row and its distance screen are built from.
pub(super) struct NearestPoint {
    pub core: aiauv_model::LinkCore,
    pub contact: aiauv_model::geometry::Contact,
    pub p_b: Vector3<f64>,
}

/// [`NearestPoint`] of link `link` to `shape`.
pub(super) fn nearest_point(
    w: &BarrierWeights,
    pose: &ChainPose,
    shape: &Shape,
    link: usize,
) -> NearestPoint {
    let ctx = &w.context;
    let core = w.model.obstacles.link_core(&w.model.chain, pose, ctx, link);
    let contact = link_contact(&core.0, &core.1, core.2, shape);
    let p_b = ctx.base_r.tr_mul(&(contact.point - ctx.base_p));
    NearestPoint { core, contact, p_b }
}

/// The row of obstacle `o` against link `link`: `j_q` into `jq`. With `p_b` the link's closest
/// point in base coordinates, `n` the world normal and `R` the base attitude,
/// `p̈_w = R (v̇ + ω̇×p_b + …)`, so `j_b = (Rᵀn, p_b × Rᵀn)`.
pub(crate) fn obstacle_row(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    base: &BaseMotion<'_>,
    o: usize,
    link: usize,
    clearance: f64,
    jq: &mut [f64],
) -> RowGeometry {
    let ctx = &w.context;
    let shape = &ctx.obstacles[o];
    let NearestPoint {
        core: (ca, cb, r),
        contact,
        p_b,
    } = nearest_point(w, st.pose, shape, link);
    let (r_w, nrm) = (ctx.base_r, contact.normal);
    let (v, om) = (
        Vector3::new(base.twist[0], base.twist[1], base.twist[2]),
        Vector3::new(base.twist[3], base.twist[4], base.twist[5]),
    );
    let pd_b = st.pose.point_velocity(link, &p_b, st.qdot);
    let pdot_w = r_w * (v + cross(&om, &p_b) + pd_b);
    let rel = pdot_w - base.obstacle_velocity[o];
    let h = contact.clearance - clearance;
    let hdot = nrm.dot(&rel);
    // The turning normal of a sphere or capsule (d the distance between the two cores), less
    // what the closest points' sliding along a capsule's axis takes back; and with a velocity
    // error bound δ̄, less its worst case over the obstacle's true velocities.
    let error = base.obstacle_velocity_error.get(o).copied().unwrap_or(0.0);
    let turning_of = |d: f64, free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2]| {
        let tangential = rel - nrm * hdot;
        let t = tangential.norm_squared() / d - sliding(&nrm, d, &rel, free);
        if error > 0.0 {
            let grad = tangential * (2.0 / d) - sliding_gradient(&nrm, d, &rel, free);
            t - grad.norm() * error
        } else {
            t
        }
    };
    let turning = match shape.turning(&ca, &cb, r, &contact) {
        Turning::Fixed => 0.0,
        // The obstacle translates: its axis keeps its direction.
        Turning::About { d, s, free } => turning_of(
            d,
            &[
                link_axis(w, st, base, link, s),
                free.map(|axis| (axis, Vector3::zeros())),
            ],
        ),
    };
    let bias_b = cross(&om, &v)
        + cross(&om, &cross(&om, &p_b))
        + 2.0 * cross(&om, &pd_b)
        + st.pose.point_bias(link, &p_b, st.qdot);
    let kinematic = nrm.dot(&(r_w * bias_b)) + turning;
    for (k, jk) in jq.iter_mut().enumerate() {
        *jk = nrm.dot(&(r_w * st.pose.point_jacobian_column(link, &p_b, k)));
    }
    let nb = r_w.tr_mul(&nrm);
    let nw = cross(&p_b, &nb);
    RowGeometry {
        base: [nb.x, nb.y, nb.z, nw.x, nw.y, nw.z],
        kinematic,
        hdot,
        h,
    }
}

/// The axis of link `link`'s capsule core in the world and its rate, when the obstacle's closest
/// point lies at parameter `s` strictly inside it (`None` for sphere links and at an end).
fn link_axis(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    base: &BaseMotion<'_>,
    link: usize,
    s: f64,
) -> Option<(Vector3<f64>, Vector3<f64>)> {
    if !interior(s) || w.model.obstacles.shape != aiauv_model::LinkShape::Capsule {
        return None;
    }
    let a0 = st.pose.origins[link];
    let b0 = a0 + st.pose.rotations[link].column(0) * w.model.chain.lengths()[link];
    let om = Vector3::new(base.twist[3], base.twist[4], base.twist[5]);
    let e = b0 - a0;
    let rate = cross(&om, &e) + st.pose.point_velocity(link, &b0, st.qdot)
        - st.pose.point_velocity(link, &a0, st.qdot);
    let r_w = w.context.base_r;
    Some((r_w * e, r_w * rate))
}
