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

use super::{BaseMotion, FilterState};
use crate::BarrierWeights;
use aiauv_model::geometry::{Shape, link_contact};
use nalgebra::Vector3;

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

/// The row of collision pair `p`: `j_q` into `jq`.
pub(super) fn pair_row(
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

/// `[x]×` applied: `x × y`.
fn cross(x: &Vector3<f64>, y: &Vector3<f64>) -> Vector3<f64> {
    x.cross(y)
}

/// The row of obstacle `o` against link `link`: `j_q` into `jq`. With `p_b` the link's closest
/// point in base coordinates, `n` the world normal and `R` the base attitude,
/// `p̈_w = R (v̇ + ω̇×p_b + …)`, so `j_b = (Rᵀn, p_b × Rᵀn)`.
pub(super) fn obstacle_row(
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
    let (ca, cb, r) = w.obstacles.link_core(&w.chain, st.pose, ctx, link);
    let contact = link_contact(&ca, &cb, r, shape);
    let (r_w, nrm) = (ctx.base_r, contact.normal);
    let p_b = r_w.tr_mul(&(contact.point - ctx.base_p));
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
    let turning = match *shape {
        Shape::HalfSpace { .. } => 0.0,
        Shape::Sphere { radius, centre } => {
            let d = (contact.clearance + r + radius).max(1e-12);
            let s = aiauv_model::geometry::closest_on_segment(&centre, &ca, &cb);
            turning_of(d, &[link_axis(w, st, base, link, s), None])
        }
        Shape::Capsule {
            radius,
            a: c0,
            b: c1,
        } => {
            let d = (contact.clearance + r + radius).max(1e-12);
            let (s, t) = aiauv_model::geometry::closest_between_segments(&ca, &cb, &c0, &c1);
            // The obstacle translates: its axis keeps its direction.
            turning_of(
                d,
                &[
                    link_axis(w, st, base, link, s),
                    interior(t).then(|| (c0 - c1, Vector3::zeros())),
                ],
            )
        }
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

/// Whether a closest-point parameter lies strictly inside its segment (free to slide).
fn interior(s: f64) -> bool {
    s > 0.0 && s < 1.0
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
    if !interior(s) || w.obstacles.shape != aiauv_model::LinkShape::Capsule {
        return None;
    }
    let a0 = st.pose.origins[link];
    let b0 = a0 + st.pose.rotations[link].column(0) * w.chain.lengths()[link];
    let om = Vector3::new(base.twist[3], base.twist[4], base.twist[5]);
    let e = b0 - a0;
    let rate = cross(&om, &e) + st.pose.point_velocity(link, &b0, st.qdot)
        - st.pose.point_velocity(link, &a0, st.qdot);
    let r_w = w.context.base_r;
    Some((r_w * e, r_w * rate))
}

/// How much the sliding of closest points lowers ḧ below its value for the points held on their
/// bodies. With `r = r₀ + Σ_k σ_k G_k` over the parameters `σ_k` free inside their segments
/// (`free[k] = (G_k, Ġ_k)`), `Π = I − nnᵀ`, the distance's Hessian in σ is
/// `H_kl = (Π G_k)·(Π G_l) / d` and its rate `g_k = (Π ṙ)·G_k / d + n·Ġ_k`; the minimiser moves
/// at `σ̇ = −H⁻¹ g`, so `ḧ = ḧ_held − gᵀ H⁻¹ g` (returned: `gᵀ H⁻¹ g ≥ 0`). Two parallel axes
/// leave the minimiser a line and `H` singular: the second parameter's Schur complement is
/// regularised by 1e-12 of its diagonal.
fn sliding(
    nrm: &Vector3<f64>,
    d: f64,
    rdot: &Vector3<f64>,
    free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
) -> f64 {
    match Slide::of(nrm, d, rdot, free) {
        Slide::Held => 0.0,
        Slide::One { g, h, .. } => g * g / h,
        Slide::Two {
            g0, h00, e, schur, ..
        } => g0 * g0 / h00 + e * e / schur,
    }
}

/// The gradient of [`sliding`] in `ṙ`: the turning term `κ_t(ṙ) = ‖Πṙ‖²/d − gᵀH⁻¹g` is a
/// convex quadratic in `ṙ` (its Hessian `2(Π − P(PᵀP)⁻¹Pᵀ)/d ⪰ 0`, `P = [ΠG_k]`), so for a true
/// relative velocity `ṙ − δ`, `κ_t(ṙ − δ) ≥ κ_t(ṙ) − ‖∇κ_t‖‖δ‖` with `∇κ_t = 2Πṙ/d − ∇(gᵀH⁻¹g)`:
/// the obstacle row's bound over a velocity error `‖δ‖ ≤ δ̄`. `∇κ_t` lies in the tangent plane
/// (`κ_t` sees `ṙ` only through `Πṙ`), so only the tangential part of `δ` enters; it is within
/// `δ̄²/d` of the worst case (`δᵀ(Hessian/2)δ ≤ ‖δ‖²/d`).
fn sliding_gradient(
    nrm: &Vector3<f64>,
    d: f64,
    rdot: &Vector3<f64>,
    free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
) -> Vector3<f64> {
    // g = (Πṙ)·G/d + n·Ġ = ṙ·(ΠG)/d + n·Ġ: ∂g/∂ṙ = ΠG/d; H does not depend on ṙ.
    match Slide::of(nrm, d, rdot, free) {
        Slide::Held => Vector3::zeros(),
        Slide::One { p, g, h } => p * (2.0 * g / (h * d)),
        Slide::Two {
            p0,
            g0,
            h00,
            p1,
            h01,
            e,
            schur,
        } => {
            // ∂e/∂ṙ = (ΠG₁ − h01/h00 ΠG₀)/d.
            p0 * (2.0 * g0 / (h00 * d)) + (p1 - p0 * (h01 / h00)) * (2.0 * e / (d * schur))
        }
    }
}

/// The free closest-point parameters of [`sliding`], reduced: `p = ΠG` of each, its rate `g`
/// and Hessian `h`; a parameter whose `h` is not positive moves nothing and is dropped. Two
/// carry the Schur form `e = g₁ − h01 g₀/h00`, `schur` its complement regularised by 1e-12 of
/// the diagonal: exact (to rounding) for axes more than about 1e-5 rad from parallel, bounded
/// and continuous as they become parallel.
enum Slide {
    Held,
    One {
        p: Vector3<f64>,
        g: f64,
        h: f64,
    },
    Two {
        p0: Vector3<f64>,
        g0: f64,
        h00: f64,
        p1: Vector3<f64>,
        h01: f64,
        e: f64,
        schur: f64,
    },
}

impl Slide {
    fn of(
        nrm: &Vector3<f64>,
        d: f64,
        rdot: &Vector3<f64>,
        free: &[Option<(Vector3<f64>, Vector3<f64>)>; 2],
    ) -> Self {
        let proj = |x: &Vector3<f64>| x - nrm * nrm.dot(x);
        let prd = proj(rdot);
        let term = |(g, gd): &(Vector3<f64>, Vector3<f64>)| {
            let pg = proj(g);
            (pg, prd.dot(g) / d + nrm.dot(gd), pg.norm_squared() / d)
        };
        let one = |(p, g, h): (Vector3<f64>, f64, f64)| {
            if h > 0.0 {
                Slide::One { p, g, h }
            } else {
                Slide::Held
            }
        };
        match (free[0].as_ref().map(term), free[1].as_ref().map(term)) {
            (None, None) => Slide::Held,
            (Some(t), None) | (None, Some(t)) => one(t),
            (Some((p0, g0, h00)), Some(t1)) => {
                if h00 <= 0.0 {
                    return one(t1);
                }
                let (p1, g1, h11) = t1;
                let h01 = p0.dot(&p1) / d;
                let schur = (h11 - h01 * h01 / h00).max(0.0) + 1e-12 * h11;
                let e = g1 - h01 * g0 / h00;
                Slide::Two {
                    p0,
                    g0,
                    h00,
                    p1,
                    h01,
                    e,
                    schur,
                }
            }
        }
    }
}

/// What the distance screen keeps of an (obstacle, link) row: its exact `h`, lower bounds of `ḣ`
/// and of the held point's velocity terms of `ḧ`, and what bounds the rest (module `screen`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(super) struct Screen {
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
pub(super) struct LinkRates {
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
pub(super) fn obstacle_screen(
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
    let centre = match *shape {
        Shape::Sphere { centre, .. } => Some(centre),
        Shape::HalfSpace { .. } => None,
        Shape::Capsule { .. } => return None,
    };
    let (ca, cb, r) = w.obstacles.link_core(&w.chain, st.pose, ctx, link);
    let contact = link_contact(&ca, &cb, r, shape);
    let (r_w, nrm) = (ctx.base_r, contact.normal);
    let p_b = r_w.tr_mul(&(contact.point - ctx.base_p));
    let (v, om) = (
        Vector3::new(base.twist[0], base.twist[1], base.twist[2]),
        Vector3::new(base.twist[3], base.twist[4], base.twist[5]),
    );
    let h = contact.clearance - clearance;
    let n = levers.len();
    let dp = (p_b - st.pose.origins[link]).norm();
    let [ql, v1, b1, b2] = rates.sums[link];
    for (i, l) in levers.iter_mut().enumerate() {
        *l = if i < link.min(n) {
            rates.reach[link * n + i] + dp
        } else {
            0.0
        };
    }
    let (hdot, held, speed) = if exact {
        let pd_b = st.pose.point_velocity(link, &p_b, st.qdot);
        let pdot_w = r_w * (v + cross(&om, &p_b) + pd_b);
        let rel = pdot_w - base.obstacle_velocity[o];
        let bias_b = cross(&om, &v)
            + cross(&om, &cross(&om, &p_b))
            + 2.0 * cross(&om, &pd_b)
            + st.pose.point_bias(link, &p_b, st.qdot);
        (nrm.dot(&rel), nrm.dot(&(r_w * bias_b)), rel.norm())
    } else {
        let (wn, pn) = (om.norm(), p_b.norm());
        let vq = v1 + dp * ql;
        let speed = v.norm() + wn * pn + vq + base.obstacle_velocity[o].norm();
        let held = wn * v.norm() + wn * wn * pn + 2.0 * wn * vq + b1 + dp * b2;
        (-speed, -held, speed)
    };
    let slide = match (centre, shape) {
        (Some(centre), Shape::Sphere { radius, .. }) => {
            let d = (contact.clearance + r + *radius).max(1e-12);
            let s = aiauv_model::geometry::closest_on_segment(&centre, &ca, &cb);
            if interior(s) && w.obstacles.shape == aiauv_model::LinkShape::Capsule {
                let e = r_w * (st.pose.rotations[link].column(0) * w.chain.lengths()[link]);
                let pg = e - nrm * nrm.dot(&e);
                let spin = om.norm() + ql;
                let g = speed * e.norm() / d + spin * e.norm();
                let hh = pg.norm_squared() / d;
                if hh > 0.0 { g * g / hh } else { f64::INFINITY }
            } else {
                0.0
            }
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
