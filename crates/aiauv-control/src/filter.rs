//! The safety filter: the input nearest the game's `u*` for which every barrier satisfies a
//! second-order control barrier function condition, within the joint torque limits.
//!
//! After (41) the joints obey `q̈ = v + w`, `v = u + w_inj + q̈_d` (w_inj: an injected
//! disturbance the controller knows, q̈_d the reference's feed-forward), `w` the model mismatch,
//! bounded by `w̄` per joint. For a margin `h` (≥ 0 admissible) with `ḧ = a_h q̈ + c_h`, the
//! exponential CBF condition of relative degree two,
//!
//! ```text
//! ḧ + (α₁ + α₂) ḣ + α₁ α₂ h ≥ |a_h|ᵀ w̄,
//! ```
//!
//! is affine in `u`: `a_h u ≥ |a_h|ᵀ w̄ − c_h − a_h (w_inj + q̈_d) − (α₁ + α₂) ḣ − α₁ α₂ h`.
//! The barriers (this stage): each joint's physical limits, `h = L_i ∓ q_i`; each self-collision
//! pair of (50), `h = clearance − d_safe`, a function of `q` only (both links move with the base,
//! a distance is invariant under it): with `p_a`, `p_b` the closest points held on their links,
//! `n = (p_b − p_a)/d`, `ḣ = n·(v_b − v_a)`, `ḧ = n·(a_b − a_a) + ‖(I − nnᵀ)(v_b − v_a)‖²/d`. The
//! torque limits enter through the affine map of (41), `τ = S v + τ₀`: `|τ_i| ≤ τ_max,i`.
//!
//! Each (obstacle, link) pair, `h = clearance − d_safe`, in the world: the link's point `p`
//! (sphere centre, or the closest point of the capsule's axis, held on the link) at
//! `p_w = P + R p_b`, the obstacle's closest point `c` moving with the obstacle's measured velocity
//! `v_o` (its acceleration taken as zero: only the present is known). With the base twist
//! `(v, ω)` and its acceleration `ν̇_b = A q̈ + a` (the base rows of (37) with the controller's
//! estimates, `ν̇_b = −M̂_bb⁻¹ (M̂_bq q̈ + n̂_b)`),
//!
//! ```text
//! p̈_w = R (v̇ + ω×v + ω̇×p_b + ω×(ω×p_b) + 2 ω×ṗ_b + p̈_b),   ṗ_b = J_p q̇,  p̈_b = J_p q̈ + J̇_p q̇,
//! ḣ = n·(ṗ_w − v_o),   ḧ = n·p̈_w + ‖(I − nnᵀ)(ṗ_w − v_o)‖² / d,
//! ```
//!
//! `n` the unit normal from `c` to `p`, `d = |p − c|` (a half-space: `n` its normal, no turning
//! term).
//!
//! Capsules: a closest point inside its segment is not a material point; it slides along the
//! axis as the bodies move, and ḧ of the distance is smaller than that of the two points held
//! (by `gᵀH⁻¹g`, see `sliding`): with `r = r₀ + Σ_k σ_k G_k` over the parameters free inside
//! their segments (`G_k` the signed axis), `Π = I − nnᵀ`, `H_kl = (ΠG_k)·(ΠG_l)/d` and
//! `g_k = (Πṙ)·G_k/d + n·Ġ_k`,
//!
//! ```text
//! ḧ = n·r̈ + ‖Π ṙ‖²/d − gᵀ H⁻¹ g.
//! ```
//!
//! Held points alone overstate ḧ by up to metres per second squared, and the filter then lets a
//! capsule link drift into a pipe or ball it believes it is turning away from.
//!
//! When the rows cannot all hold, slacks relax them by class with priorities, contacts before
//! limits before torques:
//!
//! ```text
//! minimise ½‖u − u*‖² + ½ w_δ ‖δ‖² + Σ_c (ρ_c s_c + ½ s_c²)
//! subject to   a_h u + t_h δ + s_{c(h)} ≥ b_h,   s ≥ 0,   |τ_thr,0 + δ| ≤ F,
//! ```
//!
//! `δ` the thrusters' forces beyond the nominal `τ_thr,0` when they are inputs too
//! ([`ThrusterInputs`]; absent otherwise): an obstacle row sees them through the base's response
//! `ν̇_b = A q̈ + a + E δ`, `E = M̂_bb⁻¹ B_b`, a torque row through `T` of (41); their bounds `F`
//! (`max_force`) have no slack.
//!
//! always feasible, solved by [`crate::qp::DenseQp`]. The penalty is exact (linear in `s`): while
//! a class's rows can hold with multipliers below `ρ_c`, its slack is zero and they hold exactly
//! (a quadratic penalty alone would relax every active row a little). When no row is active,
//! `u = u*` exactly.

use crate::margins::MarginId;
use crate::qp::{DenseQp, QpError};
use crate::{BarrierWeights, ControlError};
use aiauv_model::ChainPose;
use aiauv_model::Dynamics;
use aiauv_model::geometry::{Shape, link_contact};
use nalgebra::Vector3;

/// Settings of the safety filter.
#[derive(Debug, Clone, PartialEq)]
pub struct FilterConfig {
    /// `α₁`, `α₂` (1/s) of the exponential CBF condition.
    pub alpha: [f64; 2],
    /// `d_safe` (m): the clearance every pair keeps.
    pub clearance: f64,
    /// `w̄` per joint (rad/s²): the bound on the model mismatch the rows are robust to.
    pub w_bar: Vec<f64>,
    /// Physical joint limits `L_i` (rad): `|q_i| ≤ L_i`.
    pub physical_limit: Vec<f64>,
    /// Joint torque limits (N·m), for a controller that drives torques.
    pub torque_limit: Option<Vec<f64>>,
    /// Exact-penalty weights `ρ` of the slack classes: contacts, joint limits, torques (each
    /// larger than the multipliers its rows need, and ordered by priority).
    pub slack_weights: [f64; 3],
    /// The thrusters as inputs of the filter too, if given: their forces may depart from the
    /// nominal ones, within their limits, where the joints alone cannot keep a row.
    pub thrusters: Option<ThrusterInputs>,
}

/// The thrusters as inputs of the filter: `τ_thr = τ_thr,0 + δ`, `|τ_thr| ≤ max_force`, at the
/// cost `½ weight ‖δ‖²` beside `½‖u − u*‖²`. A floating base with no thrust cannot move its centre
/// of mass: a link near it barely moves when the joints do, and only the thrusters can take it
/// away from an obstacle.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrusterInputs {
    /// Each thruster's largest force (N).
    pub max_force: Vec<f64>,
    /// Weight of `‖δ‖²` ((rad/s²)²/N²): 0.01 makes 50 N cost what 5 rad/s² of joint
    /// acceleration costs.
    pub weight: f64,
}

impl FilterConfig {
    /// The defaults for `n` joints within `limit`: `α = (5, 5)` 1/s, `d_safe` = 0.02 m, `w̄ = 0`,
    /// `ρ = (1e6, 1e4, 1e2)`.
    pub fn new(limit: Vec<f64>) -> Self {
        Self {
            alpha: [5.0, 5.0],
            clearance: 0.02,
            w_bar: vec![0.0; limit.len()],
            physical_limit: limit,
            torque_limit: None,
            slack_weights: [1e6, 1e4, 1e2],
            thrusters: None,
        }
    }
}

/// What a row of the program stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowKind {
    /// A barrier margin: a pair, or a joint's upper (`upper = true`) or lower limit.
    Barrier {
        /// The margin.
        id: MarginId,
        /// For a joint: its upper limit.
        upper: bool,
    },
    /// A joint's torque limit, upper or lower.
    Torque {
        /// Joint (0-based).
        joint: usize,
        /// The upper limit.
        upper: bool,
    },
    /// A thruster's force limit, upper or lower (always kept: no slack).
    Thrust {
        /// Thruster (0-based).
        thruster: usize,
        /// The upper limit.
        upper: bool,
    },
    /// A slack's bound `s_c ≥ 0`.
    Slack(usize),
}

/// The outcome of the last [`SafetyFilter::apply`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FilterReport {
    /// Rows active at the optimum (slack bounds excluded).
    pub active_rows: usize,
    /// `‖u − u*‖`.
    pub change: f64,
    /// Slack of each class (contacts, limits, torques): how far its rows were relaxed.
    pub slack: [f64; 3],
    /// `‖δ‖` (N): how far the thrusters depart from their nominal forces.
    pub thrust_change: f64,
}

/// Slack classes.
const CONTACT: usize = 0;
const LIMIT: usize = 1;
const TORQUE: usize = 2;

/// The safety filter's workspace. Allocates only in [`SafetyFilter::new`].
#[derive(Debug, Clone)]
pub struct SafetyFilter {
    cfg: FilterConfig,
    n: usize,
    /// Thrusters among the inputs (0 without [`FilterConfig::thrusters`]).
    m: usize,
    qp: DenseQp,
    kinds: Vec<RowKind>,
    h: Vec<f64>,
    f: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    rows: usize,
    u: Vec<f64>,
    thrust: Vec<f64>,
    report: FilterReport,
}

/// The state a row is built at: the measured configuration and rates, and the known part of
/// the joint acceleration besides `u`.
#[derive(Debug, Clone, Copy)]
pub struct FilterState<'a> {
    /// Absolute joint angles (rad).
    pub q: &'a [f64],
    /// Absolute joint rates (rad/s).
    pub qdot: &'a [f64],
    /// `w_inj + q̈_d`: the joint acceleration added to `u` (rad/s²).
    pub offset: &'a [f64],
    /// The pose of the chain at `q` (base frame).
    pub pose: &'a ChainPose,
    /// The base's motion and the obstacles' velocities (needed by obstacle rows).
    pub base: Option<BaseMotion<'a>>,
    /// The nominal thruster forces `τ_thr,0` (N), when the thrusters are inputs.
    pub thrust: &'a [f64],
}

/// The floating base as the filter needs it: twist, the affine map of its acceleration, and the
/// obstacles' measured velocities.
#[derive(Debug, Clone, Copy)]
pub struct BaseMotion<'a> {
    /// `(v, ω)` in base coordinates.
    pub twist: [f64; 6],
    /// `A` of `ν̇_b = A q̈ + a`, 6 × n row-major.
    pub acc_map: &'a [f64],
    /// `a`.
    pub acc_bias: [f64; 6],
    /// `E` of `ν̇_b = A q̈ + a + E δ` (6 × thrusters, row-major; empty without thruster inputs).
    pub thrust_map: &'a [f64],
    /// Each obstacle's velocity (m/s), world frame.
    pub obstacle_velocity: &'a [nalgebra::Vector3<f64>],
}

/// `τ = S v + τ₀`: the affine map of (41) from the virtual input to the joint torques.
#[derive(Debug, Clone, Copy)]
pub struct TorqueMap<'a> {
    /// `S`, n × n row-major.
    pub s: &'a [f64],
    /// `τ₀`.
    pub tau0: &'a [f64],
    /// `T` of `τ = S v + τ₀ + T δ` (n × thrusters; empty without thruster inputs).
    pub thrust: &'a [f64],
}

impl SafetyFilter {
    /// A filter for the weights' barriers (pairs, joints) and, if limited, torques.
    pub fn new(cfg: FilterConfig, w: &BarrierWeights) -> Self {
        let n = w.q_d.len();
        let mut kinds: Vec<RowKind> = (0..w.collision.pairs().len())
            .map(|k| RowKind::Barrier {
                id: MarginId::Pair(k),
                upper: false,
            })
            .collect();
        for i in 0..n {
            for upper in [true, false] {
                kinds.push(RowKind::Barrier {
                    id: MarginId::Joint(i),
                    upper,
                });
            }
        }
        for obstacle in 0..w.obstacles.count() {
            for &link in &w.obstacles.links {
                kinds.push(RowKind::Barrier {
                    id: MarginId::Obstacle { obstacle, link },
                    upper: false,
                });
            }
        }
        if cfg.torque_limit.is_some() {
            for joint in 0..n {
                for upper in [true, false] {
                    kinds.push(RowKind::Torque { joint, upper });
                }
            }
        }
        let mt = cfg.thrusters.as_ref().map_or(0, |t| t.max_force.len());
        for thruster in 0..mt {
            for upper in [true, false] {
                kinds.push(RowKind::Thrust { thruster, upper });
            }
        }
        kinds.extend((0..3).map(RowKind::Slack));
        let (nz, m) = (n + mt + 3, kinds.len());
        let mut h = vec![1.0; nz];
        if let Some(t) = &cfg.thrusters {
            h[n..n + mt].fill(t.weight);
        }
        Self {
            qp: DenseQp::new(nz, m),
            g: vec![0.0; m * nz],
            b: vec![0.0; m],
            f: vec![0.0; nz],
            u: vec![0.0; n],
            thrust: vec![0.0; mt],
            m: mt,
            rows: m,
            report: FilterReport::default(),
            kinds,
            h,
            n,
            cfg,
        }
    }

    /// The rows, in order.
    pub fn rows(&self) -> &[RowKind] {
        &self.kinds
    }

    /// The settings.
    pub fn config(&self) -> &FilterConfig {
        &self.cfg
    }

    /// The outcome of the last call.
    pub fn report(&self) -> FilterReport {
        self.report
    }

    /// The filtered input of the last call.
    pub fn input(&self) -> &[f64] {
        &self.u
    }

    /// `δ` of the last call: the thruster forces less their nominal ones (N; empty without
    /// thruster inputs).
    pub fn thrust_change(&self) -> &[f64] {
        &self.thrust
    }

    /// The multiplier of every row at the last solution (positive: the row bound).
    pub fn multipliers(&self) -> &[f64] {
        &self.qp.multipliers()[..self.rows]
    }

    /// The row coefficients `a_h` (over `u`, n entries) and right-hand side of row `k` of the
    /// last call: `a_h u + t_h δ + s ≥ b`.
    pub fn row(&self, k: usize) -> (&[f64], f64) {
        let nz = self.n + self.m + 3;
        (&self.g[k * nz..k * nz + self.n], self.b[k])
    }

    /// The coefficients `t_h` of row `k` over the thrusters' `δ` (empty without thruster inputs).
    pub fn thrust_row(&self, k: usize) -> &[f64] {
        let nz = self.n + self.m + 3;
        &self.g[k * nz + self.n..k * nz + self.n + self.m]
    }

    /// The input nearest `u_star` meeting every row at state `st` (and the torque limits through
    /// `torques`, when given). Allocates nothing.
    ///
    /// # Errors
    /// [`QpError`] only for sizes that do not match (the slacks make every program feasible).
    pub fn apply(
        &mut self,
        w: &BarrierWeights,
        u_star: &[f64],
        st: &FilterState<'_>,
        torques: Option<TorqueMap<'_>>,
    ) -> Result<&[f64], QpError> {
        let (n, mt) = (self.n, self.m);
        let nz = n + mt + 3;
        self.f[..n].copy_from_slice(u_star);
        self.f[n..n + mt].fill(0.0);
        for c in 0..3 {
            self.f[n + mt + c] = -self.cfg.slack_weights[c];
        }
        self.g.fill(0.0);
        let [a1, a2] = self.cfg.alpha;
        let (k1, k0) = (a1 + a2, a1 * a2);
        for k in 0..self.rows {
            let row = &mut self.g[k * nz..(k + 1) * nz];
            let (a, rest) = row.split_at_mut(n);
            let (t, rest) = rest.split_at_mut(mt);
            let (class, drift, hdot, h) = match self.kinds[k] {
                RowKind::Barrier {
                    id: MarginId::Pair(p),
                    ..
                } => {
                    let (c, hd, hh) = pair_row(w, st, p, self.cfg.clearance, a);
                    (CONTACT, c, hd, hh)
                }
                RowKind::Barrier {
                    id: MarginId::Joint(i),
                    upper,
                } => {
                    let sign = if upper { -1.0 } else { 1.0 };
                    a[i] = sign;
                    let h = self.cfg.physical_limit[i] + sign * st.q[i];
                    (LIMIT, 0.0, sign * st.qdot[i], h)
                }
                RowKind::Barrier {
                    id: MarginId::Obstacle { obstacle, link },
                    ..
                } => match st.base {
                    Some(base) => {
                        let (c, hd, hh) =
                            obstacle_row(w, st, &base, obstacle, link, self.cfg.clearance, a, t);
                        (CONTACT, c, hd, hh)
                    }
                    // Without the base's motion the row is void: 0 ≥ −1.
                    None => {
                        self.b[k] = -1.0;
                        continue;
                    }
                },
                RowKind::Torque { joint, upper } => {
                    let (Some(tm), Some(lim)) = (torques, &self.cfg.torque_limit) else {
                        // Without a torque map the row is void: 0 ≥ −1.
                        self.b[k] = -1.0;
                        continue;
                    };
                    // ±τ_i ≤ τ_max  ⇔  ∓S_i u ≥ −τ_max ± (S_i offset + τ₀_i).
                    let sign = if upper { -1.0 } else { 1.0 };
                    let si = &tm.s[joint * n..(joint + 1) * n];
                    let mut t_off = tm.tau0[joint];
                    for c in 0..n {
                        a[c] = sign * si[c];
                        t_off += si[c] * st.offset[c];
                    }
                    if mt > 0 && !tm.thrust.is_empty() {
                        for c in 0..mt {
                            t[c] = sign * tm.thrust[joint * mt + c];
                        }
                    }
                    rest[TORQUE] = 1.0;
                    self.b[k] = -lim[joint] - sign * t_off;
                    continue;
                }
                RowKind::Thrust { thruster, upper } => {
                    // ∓δ ≥ −(F ∓ τ_thr,0): the force within ±F, no slack.
                    let max = self
                        .cfg
                        .thrusters
                        .as_ref()
                        .map_or(0.0, |c| c.max_force[thruster]);
                    let nominal = st.thrust.get(thruster).copied().unwrap_or(0.0);
                    let sign = if upper { -1.0 } else { 1.0 };
                    t[thruster] = sign;
                    self.b[k] = -max - sign * nominal;
                    continue;
                }
                RowKind::Slack(c) => {
                    rest[c] = 1.0;
                    self.b[k] = 0.0;
                    continue;
                }
            };
            rest[class] = 1.0;
            let mut known = drift + k1 * hdot + k0 * h;
            for c in 0..n {
                known += a[c] * st.offset[c] - a[c].abs() * self.cfg.w_bar[c];
            }
            self.b[k] = -known;
        }
        let z = self.qp.solve(&self.h, &self.f, &self.g, &self.b)?;
        self.u.copy_from_slice(&z[..n]);
        self.thrust.copy_from_slice(&z[n..n + mt]);
        let slack = [z[n + mt], z[n + mt + 1], z[n + mt + 2]];
        let change = (0..n)
            .map(|i| (self.u[i] - u_star[i]).powi(2))
            .sum::<f64>()
            .sqrt();
        let lam = self.qp.multipliers();
        let active_rows = (0..self.rows)
            .filter(|&k| lam[k] > 0.0 && !matches!(self.kinds[k], RowKind::Slack(_)))
            .count();
        self.report = FilterReport {
            active_rows,
            change,
            slack,
            thrust_change: self.thrust.iter().map(|v| v * v).sum::<f64>().sqrt(),
        };
        Ok(&self.u)
    }
}

/// The row of collision pair `p` into `a` (over q̈); returns `(c_h, ḣ, h)`.
fn pair_row(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    p: usize,
    clearance: f64,
    a: &mut [f64],
) -> (f64, f64, f64) {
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
    let drift = nrm.dot(&(bb - ba)) + tangential.norm_squared() / d - slide;
    for (k, ak) in a.iter_mut().enumerate() {
        let col = st.pose.point_jacobian_column(pair.j, &pb, k)
            - st.pose.point_jacobian_column(pair.i, &pa, k);
        *ak = nrm.dot(&col);
    }
    (drift, hdot, h)
}

/// `[x]×` applied: `x × y`.
fn cross(x: &Vector3<f64>, y: &Vector3<f64>) -> Vector3<f64> {
    x.cross(y)
}

/// The row of obstacle `o` against link `link` into `a` (over q̈) and `t` (over the thrusters'
/// `δ`, when they are inputs); returns `(c_h, ḣ, h)`.
fn obstacle_row(
    w: &BarrierWeights,
    st: &FilterState<'_>,
    base: &BaseMotion<'_>,
    o: usize,
    link: usize,
    clearance: f64,
    a: &mut [f64],
    t: &mut [f64],
) -> (f64, f64, f64) {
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
    // what the closest points' sliding along a capsule's axis takes back.
    let turning = match *shape {
        Shape::HalfSpace { .. } => 0.0,
        Shape::Sphere { radius, centre } => {
            let d = (contact.clearance + r + radius).max(1e-12);
            let s = aiauv_model::geometry::closest_on_segment(&centre, &ca, &cb);
            let free = [link_axis(w, st, base, link, s), None];
            (rel - nrm * hdot).norm_squared() / d - sliding(&nrm, d, &rel, &free)
        }
        Shape::Capsule {
            radius,
            a: c0,
            b: c1,
        } => {
            let d = (contact.clearance + r + radius).max(1e-12);
            let (s, t) = aiauv_model::geometry::closest_between_segments(&ca, &cb, &c0, &c1);
            // The obstacle translates: its axis keeps its direction.
            let free = [
                link_axis(w, st, base, link, s),
                interior(t).then(|| (c0 - c1, Vector3::zeros())),
            ];
            (rel - nrm * hdot).norm_squared() / d - sliding(&nrm, d, &rel, &free)
        }
    };
    let (av, aw) = (
        Vector3::new(base.acc_bias[0], base.acc_bias[1], base.acc_bias[2]),
        Vector3::new(base.acc_bias[3], base.acc_bias[4], base.acc_bias[5]),
    );
    let bias_b = av + cross(&om, &v) - cross(&p_b, &aw)
        + cross(&om, &cross(&om, &p_b))
        + 2.0 * cross(&om, &pd_b)
        + st.pose.point_bias(link, &p_b, st.qdot);
    let drift = nrm.dot(&(r_w * bias_b)) + turning;
    let n = a.len();
    let m = base.acc_map;
    for (k, ak) in a.iter_mut().enumerate() {
        let col_v = Vector3::new(m[k], m[n + k], m[2 * n + k]);
        let col_w = Vector3::new(m[3 * n + k], m[4 * n + k], m[5 * n + k]);
        let col = col_v - cross(&p_b, &col_w) + st.pose.point_jacobian_column(link, &p_b, k);
        *ak = nrm.dot(&(r_w * col));
    }
    let (e, mt) = (base.thrust_map, t.len());
    if mt > 0 && e.len() == 6 * mt {
        for (k, tk) in t.iter_mut().enumerate() {
            let col_v = Vector3::new(e[k], e[mt + k], e[2 * mt + k]);
            let col_w = Vector3::new(e[3 * mt + k], e[4 * mt + k], e[5 * mt + k]);
            *tk = nrm.dot(&(r_w * (col_v - cross(&p_b, &col_w))));
        }
    }
    (drift, hdot, h)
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
    let proj = |x: &Vector3<f64>| x - nrm * nrm.dot(x);
    let prd = proj(rdot);
    let term = |(g, gd): &(Vector3<f64>, Vector3<f64>)| {
        let pg = proj(g);
        (pg, prd.dot(g) / d + nrm.dot(gd), pg.norm_squared() / d)
    };
    match (free[0].as_ref().map(term), free[1].as_ref().map(term)) {
        (None, None) => 0.0,
        (Some((_, g, h)), None) | (None, Some((_, g, h))) => {
            if h > 0.0 {
                g * g / h
            } else {
                0.0
            }
        }
        (Some((p0, g0, h00)), Some((p1, g1, h11))) => {
            if h00 <= 0.0 {
                return if h11 > 0.0 { g1 * g1 / h11 } else { 0.0 };
            }
            let h01 = p0.dot(&p1) / d;
            let schur = (h11 - h01 * h01 / h00).max(0.0);
            let e = g1 - h01 * g0 / h00;
            // Regularised by 1e-12 of the diagonal: exact (to rounding) for axes more than
            // about 1e-5 rad from parallel, bounded and continuous as they become parallel.
            g0 * g0 / h00 + e * e / (schur + 1e-12 * h11)
        }
    }
}

/// The base's acceleration `ν̇_b = A q̈ + a` from the base rows of (37) with the controller's
/// estimates: `M̂_bb ν̇_b + M̂_bq q̈ + n̂_b = (B τ_thr)_b`, so `A = −M̂_bb⁻¹ M̂_bq` (into `acc_map`,
/// 6 × n row-major) and `a = −M̂_bb⁻¹ (n̂_b − (B τ_thr)_b)` (returned), `n̂ = Ĉζ + D̂ζ + g`, at the
/// model's last evaluation; `b` holds the thruster matrix (dof × thrusters). With a `thrust_map`
/// of 6 × thrusters entries (empty: not wanted), also `E = M̂_bb⁻¹ B_b` of `ν̇_b = A q̈ + a + E δ`
/// for thrust `δ` beyond `thrust`. Allocates nothing.
///
/// # Errors
/// [`ControlError::Model`] when the base block of `M̂` is not positive definite.
pub fn base_acceleration(
    model: &mut Dynamics,
    thrust: &[f64],
    b: &mut [f64],
    acc_map: &mut [f64],
    thrust_map: &mut [f64],
) -> Result<[f64; 6], ControlError> {
    // The thruster matrix is dof × (the vehicle's thrusters); `thrust` is empty or one a thruster.
    let (n, dof, mt) = (model.n(), model.dof(), model.vehicle().thrusters.len());
    let mm = model.m();
    let mbb = nalgebra::Matrix6::from_fn(|r, c| mm[r * dof + c]);
    let chol = mbb.cholesky().ok_or_else(|| {
        ControlError::Model(aiauv_model::ModelError::NotPositive {
            field: "base block of the estimated mass matrix".into(),
            value: 0.0,
        })
    })?;
    for k in 0..n {
        let col = nalgebra::Vector6::from_fn(|r, _| mm[r * dof + 6 + k]);
        let z = chol.solve(&col);
        for r in 0..6 {
            acc_map[r * n + k] = -z[r];
        }
    }
    let thrusting = thrust.iter().any(|f| *f != 0.0);
    let mapping = !thrust_map.is_empty() && thrust_map.len() == 6 * mt;
    if thrusting || mapping {
        model.thruster_matrix(b);
    }
    if mapping {
        for k in 0..mt {
            let col = nalgebra::Vector6::from_fn(|r, _| b[r * mt + k]);
            let z = chol.solve(&col);
            for r in 0..6 {
                thrust_map[r * mt + k] = z[r];
            }
        }
    }
    let nb = nalgebra::Vector6::from_fn(|r, _| {
        let mut s = model.c_zeta()[r] + model.d_zeta()[r] + model.g()[r];
        if thrusting {
            for (k, f) in thrust.iter().enumerate() {
                s -= b[r * mt + k] * f;
            }
        }
        s
    });
    let a = -chol.solve(&nb);
    Ok([a[0], a[1], a[2], a[3], a[4], a[5]])
}
