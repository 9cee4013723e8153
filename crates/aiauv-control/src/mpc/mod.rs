//! A linear model-predictive controller with obstacle constraints: the field's standard
//! optimisation-based avoidance baseline (the MPC of issue 24), a modifier of the game's `u*`.
//!
//! After (41) the joints obey `q̈ = v = u + w_inj + q̈_d` (the model exact). Over a horizon of
//! `N` steps of `Δt` the inputs `u_k = u* + δ_k` (held over step `k`, `u*` the nominal of the call
//! held too) give, from the measured `q₀`, `q̇₀`, the exact zero-order-hold prediction
//!
//! ```text
//! q_j = q̄_j + Δt² Σ_{k<j} (j − k − ½) δ_k,   q̄_j = q₀ + jΔt q̇₀ + ½ (jΔt)² a*,
//! ```
//!
//! `a* = u* + w_inj + q̈_d` the nominal acceleration and `q̄` the nominal trajectory. Every
//! (obstacle, link) clearance `ρ` (the obstacle barrier's geometry, [`crate::MarginLayout`]'s
//! obstacle rows) is linearised along it, `ρ(q_j) ≈ ρ(q̄_j) + ∂ρ/∂q (q_j − q̄_j)`, with
//! `∂ρ/∂q_k = nᵀ R J_k(p)` as in [`crate::potential`]. The obstacles move on with their measured
//! velocities; the floating base moves on as the base rows of (37) with the controller's
//! estimates say, `ν̇_b = A q̈ + a` (the filter's [`crate::filter::base_acceleration`]): its body
//! displacement `d_j = v t_j + ½ v̇* t_j²`, rotation `θ_j = ω t_j + ½ ω̇* t_j²` under the nominal
//! (`ν̇* = A a* + a`), and the input changes move it by `Δt² Σ_{k<j} (j − k − ½) A δ_k` more, which
//! enters each row through `∂ρ/∂d = n_b`, `∂ρ/∂θ = p_b × n_b` (`n_b`, `p_b` the contact's normal
//! and point in base coordinates). Without a model of the base (a double integrator) the base
//! stays where it is measured. The program, in `z = (δ_0 … δ_{N−1}, s_1 … s_N)`:
//!
//! ```text
//! minimise  ½ Σ_k γ^k ‖δ_k‖² + Σ_j (ρ_s s_j + ½ s_j²)
//! subject to  ρ(q̄_j) + ∂ρ/∂q (q_j − q̄_j) + Δt² s_j ≥ d_safe      (screened obstacle rows),
//!             L_i ∓ q_{j,i} + Δt² s_j ≥ 0                          (screened joint limits),
//!             |τ̄ + S δ_k| ≤ τ_max                                  (every step, hard),
//!             s_j ≥ 0,
//! ```
//!
//! `τ = S v + τ₀` the affine map of (41) at the measured state (held over the horizon), `τ̄` the
//! nominal's torques. The soft rows are divided by `Δt²` (their multipliers then of the size of
//! the accelerations). Each step's rows share one slack with an exact penalty `ρ_s`: while the
//! rows can hold, the slack is zero. A row is screened in when its nominal margin is below
//! [`MpcConfig::range`] (obstacles, m) or [`MpcConfig::limit_range`] (joints, rad); with none
//! screened in, the program's minimiser is `δ = 0` and the command is `u*` exactly (the torque
//! rows are then not imposed either: the MPC only acts to avoid).
//!
//! The linearisation is about the nominal trajectory of the call (a function of the measured
//! state alone), not about the last plan: the command is a function of the state, which the
//! continuous-time loop needs. The receding horizon applies `δ_0`; the active set of the last
//! solve warm-starts the next ([`DenseQp::solve_warm`], which verifies the optimality conditions
//! and repeats a failed warm solve cold, so the result is the cold solve's to rounding). The
//! program is a strictly convex QP with a diagonal Hessian, solved by the crate's dense dual
//! active-set solver ([`crate::qp`]).

mod config;
mod rows;

pub use config::{MAX_HORIZON, MpcConfig};

use crate::qp::{DenseQp, QpError};
use crate::{BarrierWeights, ControlError};
use aiauv_model::ChainPose;
use aiauv_model::geometry::Shape;
use nalgebra::Vector3;

/// What one call needs beside the weights (whose context holds the base pose and obstacles).
#[derive(Debug, Clone, Copy)]
pub struct MpcInput<'a> {
    /// Measured joint angles `q₀` (rad).
    pub q: &'a [f64],
    /// Measured joint rates `q̇₀` (rad/s).
    pub qdot: &'a [f64],
    /// `u*` of the call.
    pub u_star: &'a [f64],
    /// `w_inj + q̈_d`: the nominal acceleration is `a* = u* + offset`.
    pub offset: &'a [f64],
    /// The base's measured twist `(v, ω)` in base coordinates (m/s, rad/s).
    pub base_twist: [f64; 6],
    /// `A` (6 × n, row-major) and `a` of the base's acceleration `ν̇_b = A q̈ + a` (base
    /// coordinates), when the base floats under a model (`None`: the base held at its twist, no
    /// acceleration).
    pub base_acceleration: Option<(&'a [f64], [f64; 6])>,
    /// Every obstacle's measured velocity (m/s), in the weights' order.
    pub obstacle_velocity: &'a [Vector3<f64>],
    /// `S` (n × n, row-major) and `τ₀` of `τ = S v + τ₀`, when the torques are bounded.
    pub torque_map: Option<(&'a [f64], &'a [f64])>,
}

/// What the last call did.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MpcReport {
    /// Rows of the program (0: nothing screened in, the command is `u*`).
    pub rows: usize,
    /// Soft (obstacle and joint-limit) rows among them.
    pub soft_rows: usize,
    /// Iterations of the QP solver.
    pub iterations: usize,
    /// Whether the warm start was kept.
    pub warm: bool,
    /// The largest slack `s_j` of the solution (0: every screened row holds).
    pub max_slack: f64,
}

/// The MPC with its buffers. Allocates only in [`Mpc::new`].
#[derive(Debug, Clone)]
pub struct Mpc {
    config: MpcConfig,
    n: usize,
    /// Variables: `N n` input changes, `N` slacks.
    nv: usize,
    qp: DenseQp,
    pose: ChainPose,
    /// `q̄_j`, `j = 0..=N`, `(N + 1) n`.
    q_bar: Vec<f64>,
    q: Vec<f64>,
    accel: Vec<f64>,
    tau_bar: Vec<f64>,
    /// `∂ρ/∂q` of one row, with the base's response to the joints.
    grad: Vec<f64>,
    /// `ν̇*` of the nominal (base coordinates).
    base_acc: [f64; 6],
    shapes: Vec<Shape>,
    h: Vec<f64>,
    f: Vec<f64>,
    g: Vec<f64>,
    b: Vec<f64>,
    rows: usize,
    active: Vec<usize>,
    z: Vec<f64>,
    report: MpcReport,
}

impl Mpc {
    /// The MPC over the joints and obstacle pairs of `w`.
    ///
    /// # Errors
    /// [`MpcConfig::validate`].
    pub fn new(config: MpcConfig, w: &BarrierWeights) -> Result<Self, ControlError> {
        let n = w.q_d.len();
        config.validate(n)?;
        let nn = config.horizon;
        let nv = nn * n + nn;
        let pairs = w.model.obstacles.count() * w.model.obstacles.links.len();
        let joints = if config.joint_limit.is_empty() {
            0
        } else {
            2 * n
        };
        let torques = if config.torque_limit.is_some() {
            2 * n
        } else {
            0
        };
        let m = nn * (pairs + joints + torques + 1);
        Ok(Self {
            n,
            nv,
            qp: DenseQp::new(nv, m),
            pose: w.model.chain.new_pose(),
            q_bar: vec![0.0; (nn + 1) * n],
            q: vec![0.0; n],
            accel: vec![0.0; n],
            tau_bar: vec![0.0; n],
            grad: vec![0.0; n],
            base_acc: [0.0; 6],
            shapes: vec![
                Shape::Sphere {
                    centre: Vector3::zeros(),
                    radius: 0.0,
                };
                w.model.obstacles.count()
            ],
            h: vec![0.0; nv],
            f: vec![0.0; nv],
            g: vec![0.0; m * nv],
            b: vec![0.0; m],
            rows: 0,
            active: Vec::with_capacity(m),
            z: vec![0.0; nv],
            report: MpcReport::default(),
            config,
        })
    }

    /// Its settings.
    pub fn config(&self) -> &MpcConfig {
        &self.config
    }

    /// What the last call did.
    pub fn report(&self) -> MpcReport {
        self.report
    }

    /// The program of the last call as [`DenseQp::solve`] takes it: `h`, `f`, `g` (rows × nv,
    /// row-major) and `b`, for `minimise ½ zᵀ diag(h) z − fᵀ z` subject to `g z ≥ b`.
    pub fn program(&self) -> (&[f64], &[f64], &[f64], &[f64]) {
        let r = self.rows;
        (&self.h, &self.f, &self.g[..r * self.nv], &self.b[..r])
    }

    /// The solution `z = (δ_0 … δ_{N−1}, s_1 … s_N)` of the last call (zeros when nothing was
    /// screened in).
    pub fn solution(&self) -> &[f64] {
        &self.z
    }

    /// The multipliers of the rows of the last program.
    pub fn multipliers(&self) -> &[f64] {
        &self.qp.multipliers()[..self.rows]
    }

    /// The nominal trajectory `q̄_j` (`j = 0..=N`) of the last call.
    pub fn nominal(&self, j: usize) -> &[f64] {
        &self.q_bar[j * self.n..(j + 1) * self.n]
    }

    /// The planned `q_j` of the last call into `out` (n): `q̄_j + Δt² Σ_{k<j} (j − k − ½) δ_k`.
    pub fn predicted(&self, j: usize, out: &mut [f64]) {
        let (n, dt) = (self.n, self.config.dt);
        out.copy_from_slice(self.nominal(j));
        for k in 0..j {
            let c = dt * dt * (j as f64 - k as f64 - 0.5);
            for i in 0..n {
                out[i] += c * self.z[k * n + i];
            }
        }
    }

    /// The input change `δ_0` to add to `u*` (n), from the measurement and nominal of `input`
    /// and the base pose and obstacles of `w.context`. Allocates nothing.
    ///
    /// # Errors
    /// [`QpError`] when the program has no solution (the torque rows cannot hold together) or
    /// the solver's budget ran out; [`QpError::Size`] for inputs of the wrong length.
    pub fn solve(&mut self, w: &BarrierWeights, input: &MpcInput<'_>) -> Result<&[f64], QpError> {
        let (n, nn, dt) = (self.n, self.config.horizon, self.config.dt);
        self.nominal_of(input)?;
        self.rows = 0;
        self.z.fill(0.0);
        for j in 1..=nn {
            let slack = nn * n + j - 1;
            self.q.copy_from_slice(&self.q_bar[j * n..(j + 1) * n]);
            w.model.chain.pose_into(&self.q, &mut self.pose);
            self.shapes_at(w, input, j as f64 * dt);
            self.obstacle_rows(w, input, j, slack);
            self.limit_rows(j, slack);
        }
        let soft = self.rows;
        self.report = MpcReport {
            soft_rows: soft,
            ..MpcReport::default()
        };
        if soft == 0 {
            self.active.clear();
            return Ok(&self.z[..n]);
        }
        self.torque_rows(input)?;
        self.slack_rows_and_cost();
        let (iterations, warm) = self.solve_rounds()?;
        self.report = MpcReport {
            rows: self.rows,
            soft_rows: soft,
            iterations,
            warm,
            max_slack: self.z[nn * n..].iter().fold(0.0f64, |a, v| a.max(*v)),
        };
        Ok(&self.z[..n])
    }

    /// The nominal of the call: `a* = u* + w_inj + q̈_d`, the base's acceleration under it and
    /// the nominal trajectory `q̄_j` (the input's sizes checked).
    fn nominal_of(&mut self, input: &MpcInput<'_>) -> Result<(), QpError> {
        let (n, nn, dt) = (self.n, self.config.horizon, self.config.dt);
        for (what, found) in [
            ("joint angles", input.q.len()),
            ("joint rates", input.qdot.len()),
            ("nominal inputs", input.u_star.len()),
            ("offsets", input.offset.len()),
        ] {
            if found != n {
                return Err(QpError::Size {
                    what,
                    expected: n,
                    found,
                });
            }
        }
        for i in 0..n {
            self.accel[i] = input.u_star[i] + input.offset[i];
        }
        self.base_acc = [0.0; 6];
        if let Some((am, bias)) = input.base_acceleration {
            if am.len() != 6 * n {
                return Err(QpError::Size {
                    what: "base response entries",
                    expected: 6 * n,
                    found: am.len(),
                });
            }
            for r in 0..6 {
                self.base_acc[r] =
                    bias[r] + (0..n).map(|i| am[r * n + i] * self.accel[i]).sum::<f64>();
            }
        }
        for j in 0..=nn {
            let t = j as f64 * dt;
            for i in 0..n {
                self.q_bar[j * n + i] =
                    input.q[i] + t * input.qdot[i] + 0.5 * t * t * self.accel[i];
            }
        }
        Ok(())
    }

    /// The program solved (warm from the last active set), with the joint limits the plan
    /// crosses added and the program solved again; the iterations and whether it stayed warm.
    fn solve_rounds(&mut self) -> Result<(usize, bool), QpError> {
        let (n, nn, nv) = (self.n, self.config.horizon, self.nv);
        let mut warm = !self.active.is_empty();
        let mut iterations = 0;
        // Joint limits whose rows were not screened in are checked on the plan: any it crosses
        // gets its row and the program is solved again (the rows already there stay, warm), so
        // the plan keeps every joint limit (a linear constraint, exact) at every step.
        for _round in 0..=2 * n * nn {
            let rows = self.rows;
            let (g, b) = (&self.g[..rows * nv], &self.b[..rows]);
            let kept = if self.active.is_empty() {
                self.qp.solve(&self.h, &self.f, g, b)?;
                false
            } else {
                self.qp.solve_warm(&self.h, &self.f, g, b, &self.active)?
            };
            warm &= kept;
            iterations += self.qp.iterations();
            self.active.clear();
            self.active.extend_from_slice(self.qp.active_rows());
            self.z.copy_from_slice(self.qp.solution());
            if !self.cut_joint_limits() {
                break;
            }
        }
        Ok((iterations, warm))
    }

    /// Adds the row of every joint limit the plan `z` crosses at a predicted step (beyond
    /// rounding: a row in the program holds at its solution). Whether any was added.
    fn cut_joint_limits(&mut self) -> bool {
        let (n, nn, nv, dt) = (self.n, self.config.horizon, self.nv, self.config.dt);
        if self.config.joint_limit.is_empty() {
            return false;
        }
        let inv = 1.0 / (dt * dt);
        let mut added = false;
        for j in 1..=nn {
            for i in 0..n {
                let mut q = self.q_bar[j * n + i];
                for k in 0..j {
                    q += dt * dt * (j as f64 - k as f64 - 0.5) * self.z[k * n + i];
                }
                let l = self.config.joint_limit[i];
                if q.abs() <= l * (1.0 + 1e-12) || self.rows == self.b.len() {
                    continue;
                }
                let sign = if q > 0.0 { -1.0 } else { 1.0 };
                let qb = self.q_bar[j * n + i];
                let r = self.row();
                for k in 0..j {
                    self.g[r * nv + k * n + i] = sign * (j as f64 - k as f64 - 0.5);
                }
                self.g[r * nv + nn * n + j - 1] = 1.0;
                self.b[r] = -(l + sign * qb) * inv;
                added = true;
            }
        }
        added
    }
}
