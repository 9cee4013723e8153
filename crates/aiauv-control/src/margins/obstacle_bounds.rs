//! The distance screen's bounds of an (obstacle, link) row (module `screen`): its exact `h` and
//! lower bounds of the rest, evaluated without the Jacobian.

use super::obstacle::{NearestPoint, nearest_point};
use super::row::{cross, interior};
use crate::BarrierWeights;
use crate::filter_inputs::{BaseMotion, FilterState};
use aiauv_model::geometry::Turning;
use nalgebra::{Matrix3, Vector3};

/// What the distance screen keeps of an (obstacle, link) row: its exact `h`, lower bounds of `ḣ`
/// and of the held point's velocity terms of `ḧ`, and what bounds the rest (module `screen`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Screen {
    /// `h`.
    pub h: f64,
    /// `ḣ`, or a lower bound of it.
    pub hdot: f64,
    /// `n·R (ω×v + ω×(ω×p_b) + 2ω×ṗ_b + J̇_p q̇)` (the velocity terms of the held point), or a
    /// lower bound of it.
    pub held: f64,
    /// An upper bound of what the sliding of the closest point takes from `ḧ` (≥ 0; 0 where
    /// the point cannot slide).
    pub slide: f64,
    /// `j_b = (Rᵀn, p_b × Rᵀn)`.
    pub base: [f64; 6],
}

/// Per call, per link `ℓ`, what bounds the velocities of any point of the link without
/// evaluating them: with `D_ℓi = ‖o_ℓ − o_{i+1}‖` (`o` the frames' origins) and a point at
/// `d_p = ‖p − o_ℓ‖` from its link's origin, each lever `‖p − o_{i+1}‖ ≤ D_ℓi + d_p`; so
/// `‖J_p q̇‖ ≤ Σ_{i<ℓ} |q̇_i| (D_ℓi + d_p)` and (from the terms of
/// [`aiauv_model::ChainPose::point_bias`], `‖ω_k‖ ≤ Ω_k = Σ_{i<k} |q̇_i|`)
/// `‖J̇_p q̇‖ ≤ Σ_{k<ℓ} |q̇_k| (2Ω_k (D_ℓk + d_p) + Σ_{k≤i<ℓ} |q̇_i| (D_ℓi + d_p))`.
#[derive(Debug, Clone)]
pub(crate) struct LinkRates {
    n: usize,
    /// `D_ℓi` (links × n).
    pub reach: Vec<f64>,
    /// Per link: `Σ_{i<ℓ}|q̇_i|`, `Σ|q̇_i| D_ℓi`, and the bias bound's parts without and with `d_p`.
    sums: Vec<[f64; 4]>,
}

impl LinkRates {
    pub fn new(links: usize, n: usize) -> Self {
        Self {
            n,
            reach: vec![0.0; links * n],
            sums: vec![[0.0; 4]; links],
        }
    }

    /// The bounds at the pose and rates of `st`.
    pub fn update(&mut self, st: &FilterState<'_>) {
        let n = self.n;
        for (l, sum) in self.sums.iter_mut().enumerate() {
            let top = l.min(n);
            let reach = &mut self.reach[l * n..(l + 1) * n];
            let (mut q, mut v1, mut b1, mut b2, mut omega) = (0.0, 0.0, 0.0, 0.0, 0.0);
            for i in 0..n {
                reach[i] = if i < top {
                    (st.pose.origins[l] - st.pose.origins[i + 1]).norm()
                } else {
                    0.0
                };
            }
            for k in 0..top {
                let r = st.qdot[k].abs();
                q += r;
                v1 += r * reach[k];
                let (mut tail, mut tail_d) = (0.0, 0.0);
                for i in k..top {
                    tail += st.qdot[i].abs();
                    tail_d += st.qdot[i].abs() * reach[i];
                }
                b1 += r * (2.0 * omega * reach[k] + tail_d);
                b2 += r * (2.0 * omega + tail);
                omega += r;
            }
            *sum = [q, v1, b1, b2];
        }
    }
}

/// The distance screen of obstacle `o` against link `link` (a sphere or a half-space; `None`
/// for other shapes, whose rows are always built): the geometry of [`obstacle_row`] without
/// the Jacobian, its composition with the base's response, or the model-error terms. `exact`:
/// `ḣ` and the held point's velocity terms evaluated; otherwise bounded below through
/// [`LinkRates`] (`‖ṙ‖ ≤ ‖v‖ + ‖ω‖‖p_b‖ + ‖J_p q̇‖ + ‖v_o‖`, `|κ_held| ≤ ‖ω‖‖v‖ + ‖ω‖²‖p_b‖ +
/// 2‖ω‖‖J_p q̇‖ + ‖J̇_p q̇‖`), which needs no velocity of the chain.
///
/// The turning normal `κ_t = ‖Π ṙ‖²/d − gᵀH⁻¹g` (Π = I − nnᵀ, `ṙ` the relative velocity) is
/// bounded below: `‖Πṙ‖²/d ≥ 0`, and for a closest point free on the link's axis `G` (one
/// parameter) `g = (Πṙ)·G/d + n·Ġ`, `|Ġ| ≤ Ω|G|` with `Ω = |ω| + Σ_{k<link} |q̇_k|` (the link's
/// angular speed), so `gᵀH⁻¹g = g² d / ‖ΠG‖² ≤ (‖ṙ‖‖G‖/d + Ω‖G‖)² d / ‖ΠG‖²`. A half-space has
/// no turning term. `levers` (n) receives `D_ℓi + d_p ≥ ‖p_b − o_{i+1}‖` for the joints `i`
/// before the link (a bound of `‖J_p,i‖`), 0 beyond.
#[allow(clippy::too_many_arguments)]
pub(crate) fn obstacle_screen(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    base: &BaseMotion<'_>,
    rates: &LinkRates,
    o: usize,
    link: usize,
    clearance: f64,
    exact: bool,
    levers: &mut [f64],
) -> Option<Screen> {
    let ctx = &w.context;
    let shape = &ctx.obstacles[o];
    // The screen bounds the turning term by the sliding alone: a row with a velocity error
    // bound (its turning term lowered by ‖∇κ_t‖δ̄) is always built.
    if base
        .obstacle_velocity_error
        .get(o)
        .is_some_and(|e| *e > 0.0)
    {
        return None;
    }
    if shape.slides() {
        return None;
    }
    let NearestPoint {
        core: (ca, cb, r),
        contact,
        p_b,
    } = nearest_point(w, st.pose, shape, link);
    let (r_w, nrm) = (ctx.base_r, contact.normal);
    let om = Vector3::new(base.twist[3], base.twist[4], base.twist[5]);
    let h = contact.clearance - clearance;
    let n = levers.len();
    let dp = (p_b - st.pose.origins[link]).norm();
    let ql = rates.sums[link][0];
    for (i, l) in levers.iter_mut().enumerate() {
        *l = if i < link.min(n) {
            rates.reach[link * n + i] + dp
        } else {
            0.0
        };
    }
    let point = HeldPoint {
        link,
        p_b,
        dp,
        r_w,
        nrm,
    };
    let (hdot, held, speed) = held_terms(st, base, &rates.sums[link], o, &point, exact);
    let slide = match shape.turning(&ca, &cb, r, &contact) {
        Turning::About { d, s, free: None }
            if interior(s) && w.model.obstacles.shape == aiauv_model::LinkShape::Capsule =>
        {
            let e = r_w * (st.pose.rotations[link].column(0) * w.model.chain.lengths()[link]);
            let pg = e - nrm * nrm.dot(&e);
            let spin = om.norm() + ql;
            let g = speed * e.norm() / d + spin * e.norm();
            let hh = pg.norm_squared() / d;
            if hh > 0.0 { g * g / hh } else { f64::INFINITY }
        }
        _ => 0.0,
    };
    let nb = r_w.tr_mul(&nrm);
    let nw = cross(&p_b, &nb);
    Some(Screen {
        h,
        hdot,
        held,
        slide,
        base: [nb.x, nb.y, nb.z, nw.x, nw.y, nw.z],
    })
}

/// The link's point nearest the obstacle: `p_b` in base coordinates, `dp` its distance from
/// the link's origin, with the base attitude `r_w` and the world normal `nrm`.
struct HeldPoint {
    link: usize,
    p_b: Vector3<f64>,
    dp: f64,
    r_w: Matrix3<f64>,
    nrm: Vector3<f64>,
}

/// `ḣ`, the held point's velocity terms of `ḧ` and the relative speed `‖ṙ‖` of the screen of
/// obstacle `o`: evaluated (`exact`), else bounded below through the link's rate sums `sums`
/// ([`LinkRates`]).
fn held_terms(
    st: &FilterState<'_>,
    base: &BaseMotion<'_>,
    sums: &[f64; 4],
    o: usize,
    pt: &HeldPoint,
    exact: bool,
) -> (f64, f64, f64) {
    let (link, p_b, dp, r_w, nrm) = (pt.link, pt.p_b, pt.dp, pt.r_w, pt.nrm);
    let (v, om) = (
        Vector3::new(base.twist[0], base.twist[1], base.twist[2]),
        Vector3::new(base.twist[3], base.twist[4], base.twist[5]),
    );
    if exact {
        let pd_b = st.pose.point_velocity(link, &p_b, st.qdot);
        let pdot_w = r_w * (v + cross(&om, &p_b) + pd_b);
        let rel = pdot_w - base.obstacle_velocity[o];
        let bias_b = cross(&om, &v)
            + cross(&om, &cross(&om, &p_b))
            + 2.0 * cross(&om, &pd_b)
            + st.pose.point_bias(link, &p_b, st.qdot);
        (nrm.dot(&rel), nrm.dot(&(r_w * bias_b)), rel.norm())
    } else {
        let [ql, v1, b1, b2] = *sums;
        let (wn, pn) = (om.norm(), p_b.norm());
        let vq = v1 + dp * ql;
        let speed = v.norm() + wn * pn + vq + base.obstacle_velocity[o].norm();
        let held = wn * v.norm() + wn * wn * pn + 2.0 * wn * vq + b1 + dp * b2;
        (-speed, -held, speed)
    }
}
