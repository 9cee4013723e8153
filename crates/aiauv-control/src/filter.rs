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
//! When the rows cannot all hold, slacks relax them by class with priorities, contacts before
//! limits before torques:
//!
//! ```text
//! minimise ½‖u − u*‖² + Σ_c (ρ_c s_c + ½ s_c²)   subject to   a_h u + s_{c(h)} ≥ b_h,  s ≥ 0,
//! ```
//!
//! always feasible, solved by [`crate::qp::DenseQp`]. The penalty is exact (linear in `s`): while
//! a class's rows can hold with multipliers below `ρ_c`, its slack is zero and they hold exactly
//! (a quadratic penalty alone would relax every active row a little). When no row is active,
//! `u = u*` exactly.

use crate::BarrierWeights;
use crate::margins::MarginId;
use crate::qp::{DenseQp, QpError};
use aiauv_model::ChainPose;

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
    qp: DenseQp,
    kinds: Vec<RowKind>,
    h: Vec<f64>,
    f: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    rows: usize,
    u: Vec<f64>,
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
}

/// `τ = S v + τ₀`: the affine map of (41) from the virtual input to the joint torques.
#[derive(Debug, Clone, Copy)]
pub struct TorqueMap<'a> {
    /// `S`, n × n row-major.
    pub s: &'a [f64],
    /// `τ₀`.
    pub tau0: &'a [f64],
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
        if cfg.torque_limit.is_some() {
            for joint in 0..n {
                for upper in [true, false] {
                    kinds.push(RowKind::Torque { joint, upper });
                }
            }
        }
        kinds.extend((0..3).map(RowKind::Slack));
        let (nz, m) = (n + 3, kinds.len());
        let h = vec![1.0; nz];
        Self {
            qp: DenseQp::new(nz, m),
            g: vec![0.0; m * nz],
            b: vec![0.0; m],
            f: vec![0.0; nz],
            u: vec![0.0; n],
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

    /// The multiplier of every row at the last solution (positive: the row bound).
    pub fn multipliers(&self) -> &[f64] {
        &self.qp.multipliers()[..self.rows]
    }

    /// The row coefficients `a_h` (over `u`, n entries) and right-hand side of row `k` of the
    /// last call: `a_h u + s ≥ b`.
    pub fn row(&self, k: usize) -> (&[f64], f64) {
        let nz = self.n + 3;
        (&self.g[k * nz..k * nz + self.n], self.b[k])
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
        let (n, nz) = (self.n, self.n + 3);
        self.f[..n].copy_from_slice(u_star);
        for c in 0..3 {
            self.f[n + c] = -self.cfg.slack_weights[c];
        }
        self.g.fill(0.0);
        let [a1, a2] = self.cfg.alpha;
        let (k1, k0) = (a1 + a2, a1 * a2);
        for k in 0..self.rows {
            let row = &mut self.g[k * nz..(k + 1) * nz];
            let (a, rest) = row.split_at_mut(n);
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
                    id: MarginId::Obstacle { .. },
                    ..
                } => (CONTACT, 0.0, 0.0, 0.0),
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
                    rest[TORQUE] = 1.0;
                    self.b[k] = -lim[joint] - sign * t_off;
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
        let slack = [z[n], z[n + 1], z[n + 2]];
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
    let drift = nrm.dot(&(bb - ba)) + tangential.norm_squared() / d;
    for (k, ak) in a.iter_mut().enumerate() {
        let col = st.pose.point_jacobian_column(pair.j, &pb, k)
            - st.pose.point_jacobian_column(pair.i, &pa, k);
        *ak = nrm.dot(&col);
    }
    (drift, hdot, h)
}
