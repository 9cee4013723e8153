//! The program's rows at each step of the horizon: the obstacle clearances linearised about the
//! nominal trajectory, the joint limits, the torque limits, and the slacks with their cost.

use super::{Mpc, MpcInput};
use crate::BarrierWeights;
use crate::qp::QpError;
use aiauv_model::geometry::link_contact;
use nalgebra::{Rotation3, Vector3};

impl Mpc {
    /// The obstacles of `w` at time `t` ahead, moved on with their velocities, in the frame of the
    /// base as it is now (the base's nominal motion over `t` undone): `x' = P + M (x − P − R d)`,
    /// `M = R Rot(θ)ᵀ Rᵀ`, normals turned by `M`.
    pub(super) fn shapes_at(&mut self, w: &BarrierWeights, input: &MpcInput<'_>, t: f64) {
        let (v, a) = (&input.base_twist, &self.base_acc);
        let d = Vector3::new(
            v[0] * t + 0.5 * a[0] * t * t,
            v[1] * t + 0.5 * a[1] * t * t,
            v[2] * t + 0.5 * a[2] * t * t,
        );
        let theta = Vector3::new(
            v[3] * t + 0.5 * a[3] * t * t,
            v[4] * t + 0.5 * a[4] * t * t,
            v[5] * t + 0.5 * a[5] * t * t,
        );
        let r = &w.context.base_r;
        let m = r * Rotation3::new(theta).matrix().transpose() * r.transpose();
        let (p, rd) = (w.context.base_p, r * d);
        let map = |x: Vector3<f64>| p + m * (x - p - rd);
        for (o, s) in w.context.obstacles.iter().enumerate() {
            let vo = input
                .obstacle_velocity
                .get(o)
                .copied()
                .unwrap_or_else(Vector3::zeros);
            let moved = vo * t;
            self.shapes[o] = s.moved(|x| map(x + moved), |n| (m * n).normalize());
        }
    }

    /// A fresh row (zeroed), its index.
    pub(super) fn row(&mut self) -> usize {
        let r = self.rows;
        self.g[r * self.nv..(r + 1) * self.nv].fill(0.0);
        self.rows += 1;
        r
    }

    /// Step `j`'s screened (obstacle, link) rows at the nominal pose `self.pose`, sharing the
    /// step's slack column `slack`.
    pub(super) fn obstacle_rows(
        &mut self,
        w: &BarrierWeights,
        input: &MpcInput<'_>,
        j: usize,
        slack: usize,
    ) {
        let (n, nv, dt) = (self.n, self.nv, self.config.dt);
        let inv = 1.0 / (dt * dt);
        let ctx = &w.context;
        for o in 0..self.shapes.len() {
            for li in 0..w.model.obstacles.links.len() {
                let link = w.model.obstacles.links[li];
                let (a, b, r) = w
                    .model
                    .obstacles
                    .link_core(&w.model.chain, &self.pose, ctx, link);
                let contact = link_contact(&a, &b, r, &self.shapes[o]);
                let margin = contact.clearance - self.config.clearance;
                if margin >= self.config.range {
                    continue;
                }
                let nb = ctx.base_r.tr_mul(&contact.normal);
                let p_b = ctx.base_r.tr_mul(&(contact.point - ctx.base_p));
                let pn = p_b.cross(&nb);
                for i in 0..n {
                    let mut d = nb.dot(&self.pose.point_jacobian_column(link, &p_b, i));
                    if let Some((am, _)) = input.base_acceleration {
                        for c in 0..3 {
                            d += nb[c] * am[c * n + i] + pn[c] * am[(3 + c) * n + i];
                        }
                    }
                    self.grad[i] = d;
                }
                let r = self.row();
                for i in 0..n {
                    for k in 0..j {
                        self.g[r * nv + k * n + i] = (j as f64 - k as f64 - 0.5) * self.grad[i];
                    }
                }
                self.g[r * nv + slack] = 1.0;
                self.b[r] = -margin * inv;
            }
        }
    }

    /// Step `j`'s screened joint-limit rows at the nominal joints `self.q`.
    pub(super) fn limit_rows(&mut self, j: usize, slack: usize) {
        let (n, nv, dt) = (self.n, self.nv, self.config.dt);
        let inv = 1.0 / (dt * dt);
        for i in 0..self.config.joint_limit.len() {
            let (l, qb) = (self.config.joint_limit[i], self.q[i]);
            for (sign, margin) in [(-1.0, l - qb), (1.0, l + qb)] {
                if margin >= self.config.limit_range {
                    continue;
                }
                let r = self.row();
                for k in 0..j {
                    self.g[r * nv + k * n + i] = sign * (j as f64 - k as f64 - 0.5);
                }
                self.g[r * nv + slack] = 1.0;
                self.b[r] = -margin * inv;
            }
        }
    }

    /// The hard torque rows `|τ̄ + S δ_k| ≤ τ_max` of every step (with a torque limit and a map).
    pub(super) fn torque_rows(&mut self, input: &MpcInput<'_>) -> Result<(), QpError> {
        let (n, nn, nv) = (self.n, self.config.horizon, self.nv);
        if let (Some(limit), Some((s, tau0))) = (&self.config.torque_limit, input.torque_map) {
            if s.len() != n * n || tau0.len() != n {
                return Err(QpError::Size {
                    what: "torque map entries",
                    expected: n * n + n,
                    found: s.len() + tau0.len(),
                });
            }
            for i in 0..n {
                let row = &s[i * n..(i + 1) * n];
                self.tau_bar[i] =
                    tau0[i] + row.iter().zip(&self.accel).map(|(a, b)| a * b).sum::<f64>();
            }
            for k in 0..nn {
                for i in 0..n {
                    for sign in [1.0, -1.0] {
                        let r = self.rows;
                        self.rows += 1;
                        self.g[r * nv..(r + 1) * nv].fill(0.0);
                        for c in 0..n {
                            self.g[r * nv + k * n + c] = sign * s[i * n + c];
                        }
                        self.b[r] = -limit[i] - sign * self.tau_bar[i];
                    }
                }
            }
        }
        Ok(())
    }

    /// `s_j ≥ 0`, and the cost: `γ^k` on each step's input change, the slacks' exact penalty.
    pub(super) fn slack_rows_and_cost(&mut self) {
        let (n, nn, nv) = (self.n, self.config.horizon, self.nv);
        for j in 0..nn {
            let r = self.row();
            self.g[r * nv + nn * n + j] = 1.0;
            self.b[r] = 0.0;
        }
        let mut weight = 1.0;
        for k in 0..nn {
            self.h[k * n..(k + 1) * n].fill(weight);
            self.f[k * n..(k + 1) * n].fill(0.0);
            weight *= self.config.discount;
        }
        self.h[nn * n..].fill(1.0);
        self.f[nn * n..].fill(-self.config.slack_weight);
    }
}
