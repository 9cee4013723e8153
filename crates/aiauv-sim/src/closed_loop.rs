//! The closed loops: the game controller on the double integrator (13) (the paper's case 1 as
//! stated in Sec. II), and on the full AIAUV plant through the feedback linearisation (41)
//! (Sec. III-B, IV).

use crate::ode::OdeSystem;
use crate::plant::base_kinematics;
use crate::weights::BarrierWeights;
use aiauv_model::dynamics::quat_to_matrix;
use aiauv_model::{Dynamics, ModelError};
use h2hinf::{GameController, H2HinfError};

/// Why a closed-loop right-hand side could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// The game controller refused (weights at a pole, say).
    #[error(transparent)]
    Controller(#[from] H2HinfError),
    /// The model refused (a mass matrix that lost definiteness).
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// What the generic simulation needs from a closed loop.
pub trait ClosedLoop: OdeSystem<Error = LoopError> {
    /// The controller.
    fn controller(&self) -> &GameController<BarrierWeights>;
    /// The controller, mutably.
    fn controller_mut(&mut self) -> &mut GameController<BarrierWeights>;
    /// The state at t = 0 for the error state `x0 = [q̃; q̇]` and extension `ξ(0)`.
    fn initial_state(&self, x0: &[f64], xi0: &[f64]) -> Vec<f64>;
    /// The error state `x = [q̃; q̇]` in `y`.
    fn error_state(&self, y: &[f64], x: &mut [f64]);
    /// Where ξ starts in `y`.
    fn xi_offset(&self) -> usize;
    /// Index of `∫‖u‖²` in `y` (`∫‖w_injected‖²` follows).
    fn effort_index(&self) -> usize;
    /// Where `q̈` starts in `ẏ`.
    fn qdd_offset(&self) -> usize;
    /// Name of component `i` of `y` (for error messages).
    fn component_name(&self, i: usize) -> String;
    /// Sets the weights' world context (time, measured base pose) for the state `y` at time `t`.
    fn set_context(&mut self, t: f64, y: &[f64]);
    /// Extra output columns of this loop.
    fn extra_columns(&self) -> Vec<String>;
    /// Values of the extra columns, after a right-hand-side evaluation at `y`.
    fn extra_values(&self, y: &[f64], out: &mut Vec<f64>);
    /// Joint torques of the last right-hand-side evaluation, where the loop has actuators.
    fn actuator_torques(&self) -> Option<&[f64]> {
        None
    }
}

/// Case 1 as in Sec. II: `x' = [q̇; u* + w]`, `ξ'` from (11). State `[q̃, q̇, ξ, ∫‖u‖², ∫‖w‖²]`.
pub struct DoubleIntegratorLoop<'a> {
    /// The controller.
    pub ctrl: &'a mut GameController<BarrierWeights>,
    /// Inject `w = w*`.
    pub worst_case: bool,
}

impl OdeSystem for DoubleIntegratorLoop<'_> {
    type Error = LoopError;
    fn dim(&self) -> usize {
        4 * self.ctrl.n() + 2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopError> {
        self.ctrl.weights_mut().context.t = t;
        let n = self.ctrl.n();
        let (x, rest) = y.split_at(2 * n);
        self.ctrl.evaluate(x, &rest[..2 * n])?;
        let (u, w) = (self.ctrl.u(), self.ctrl.w());
        let (mut uu, mut ww) = (0.0, 0.0);
        for i in 0..n {
            let wi = if self.worst_case { w[i] } else { 0.0 };
            dy[i] = x[n + i];
            dy[n + i] = u[i] + wi;
            uu += u[i] * u[i];
            ww += wi * wi;
        }
        dy[2 * n..4 * n].copy_from_slice(self.ctrl.xi_dot());
        dy[4 * n] = uu;
        dy[4 * n + 1] = ww;
        Ok(())
    }
}

impl ClosedLoop for DoubleIntegratorLoop<'_> {
    fn controller(&self) -> &GameController<BarrierWeights> {
        self.ctrl
    }
    fn controller_mut(&mut self) -> &mut GameController<BarrierWeights> {
        self.ctrl
    }
    fn initial_state(&self, x0: &[f64], xi0: &[f64]) -> Vec<f64> {
        let mut y = x0.to_vec();
        y.extend_from_slice(xi0);
        y.extend_from_slice(&[0.0, 0.0]);
        y
    }
    fn error_state(&self, y: &[f64], x: &mut [f64]) {
        x.copy_from_slice(&y[..x.len()]);
    }
    fn xi_offset(&self) -> usize {
        2 * self.ctrl.n()
    }
    fn effort_index(&self) -> usize {
        4 * self.ctrl.n()
    }
    fn qdd_offset(&self) -> usize {
        self.ctrl.n()
    }
    fn component_name(&self, i: usize) -> String {
        let n = self.ctrl.n();
        match i {
            i if i < n => format!("q{}", i + 1),
            i if i < 2 * n => format!("qdot{}", i - n + 1),
            i if i < 4 * n => format!("xi{}", i - 2 * n + 1),
            i if i == 4 * n => "control effort".into(),
            _ => "disturbance energy".into(),
        }
    }
    fn set_context(&mut self, t: f64, _y: &[f64]) {
        self.ctrl.weights_mut().context.t = t;
    }
    fn extra_columns(&self) -> Vec<String> {
        Vec::new()
    }
    fn extra_values(&self, _y: &[f64], _out: &mut Vec<f64>) {}
}

/// The game controller on the AIAUV through the feedback linearisation (41), corrected sign
/// (MODEL.md): `τ_q = M̂_inv,q⁻¹ (v - [0 I] M̂⁻¹ (B τ_thr - Ĉζ - D̂ζ - g))`, `v = u* (+ w*)`,
/// with the estimates `M̂ = s_M M` (hence `Ĉ = s_M C`, C being linear in the inertias),
/// `D̂ = s_D D`, and `g`, `B` known exactly (Remark 3).
///
/// One evaluation and one factorisation of the plant serve both: `M̂⁻¹ r = M⁻¹ r / s_M`, and
/// `M̂_inv,q⁻¹ = s_M S` with `S = M_qq - M_qb M_bb⁻¹ M_bq = L_qq L_qqᵀ` from the Cholesky factor.
///
/// State `[p (3), Q (4), q (n), ζ (6 + n), ξ (2n), ∫‖u‖², ∫‖w_injected‖²]`.
pub struct PlantLoop<'a> {
    /// The controller.
    pub ctrl: &'a mut GameController<BarrierWeights>,
    /// The plant.
    pub plant: Dynamics,
    /// `s_M` of `M̂ = s_M M`.
    pub inertia_estimate: f64,
    /// `s_D` of `D̂ = s_D D`.
    pub drag_estimate: f64,
    /// Inject `w = w*` into the virtual input.
    pub worst_case: bool,
    /// Constant thruster forces.
    pub thrust: Vec<f64>,
    q_d: Vec<f64>,
    x: Vec<f64>,
    v: Vec<f64>,
    r: Vec<f64>,
    tmp_q: Vec<f64>,
    tau_q: Vec<f64>,
    tau: Vec<f64>,
    b: Vec<f64>,
    quat: [f64; 4],
}

impl<'a> PlantLoop<'a> {
    /// A closed loop with estimates `M̂ = s_M M`, `D̂ = s_D D` (1, 1: exact linearisation).
    pub fn new(
        ctrl: &'a mut GameController<BarrierWeights>,
        plant: Dynamics,
        inertia_estimate: f64,
        drag_estimate: f64,
        worst_case: bool,
        thrust: Vec<f64>,
    ) -> Self {
        let (n, dof, m) = (plant.n(), plant.dof(), plant.vehicle().thrusters.len());
        let q_d = ctrl.weights().q_d.clone();
        Self {
            ctrl,
            inertia_estimate,
            drag_estimate,
            worst_case,
            thrust,
            q_d,
            x: vec![0.0; 2 * n],
            v: vec![0.0; n],
            r: vec![0.0; dof],
            tmp_q: vec![0.0; n],
            tau_q: vec![0.0; n],
            tau: vec![0.0; dof],
            b: vec![0.0; dof * m],
            quat: [1.0, 0.0, 0.0, 0.0],
            plant,
        }
    }

    fn n(&self) -> usize {
        self.plant.n()
    }

    /// Joint torques of the last evaluation.
    pub fn joint_torques(&self) -> &[f64] {
        &self.tau_q
    }

    /// The torques (41) for the virtual input `v` at the plant's last evaluation (factorised).
    fn linearising_torques(&mut self) -> Result<(), LoopError> {
        let (n, dof, m) = (self.plant.n(), self.plant.dof(), self.thrust.len());
        let (sm, sd) = (self.inertia_estimate, self.drag_estimate);
        let e = &self.plant;
        for i in 0..dof {
            let mut s = -sm * e.c_zeta()[i] - sd * e.d_zeta()[i] - e.g()[i];
            for k in 0..m {
                s += self.b[i * m + k] * self.thrust[k];
            }
            self.r[i] = s;
        }
        e.solve(&mut self.r); // M⁻¹ r; M̂⁻¹ r = M⁻¹ r / s_M
        for i in 0..n {
            self.tmp_q[i] = self.v[i] - self.r[6 + i] / sm;
        }
        e.apply_joint_schur(&self.tmp_q[..n], &mut self.tau_q);
        for t in self.tau_q.iter_mut() {
            *t *= sm;
        }
        Ok(())
    }
}

impl OdeSystem for PlantLoop<'_> {
    type Error = LoopError;
    fn dim(&self) -> usize {
        15 + 4 * self.n()
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopError> {
        self.set_context(t, y);
        let n = self.n();
        let dof = 6 + n;
        let (zi, xo) = (7 + n, 13 + 2 * n);
        let qt = &y[3..7];
        let norm = qt.iter().map(|v| v * v).sum::<f64>().sqrt();
        for k in 0..4 {
            self.quat[k] = qt[k] / norm;
        }
        let (q, zeta) = (&y[7..7 + n], &y[zi..zi + dof]);
        for i in 0..n {
            self.x[i] = q[i] - self.q_d[i];
            self.x[n + i] = zeta[6 + i];
        }
        self.ctrl.evaluate(&self.x, &y[xo..xo + 2 * n])?;
        let (mut uu, mut ww) = (0.0, 0.0);
        for i in 0..n {
            let (u, w) = (
                self.ctrl.u()[i],
                if self.worst_case {
                    self.ctrl.w()[i]
                } else {
                    0.0
                },
            );
            self.v[i] = u + w;
            uu += u * u;
            ww += w * w;
        }
        self.plant.evaluate(&self.quat, q, zeta);
        self.plant.factorize()?;
        if self.thrust.iter().any(|f| *f != 0.0) {
            self.plant.thruster_matrix(&mut self.b);
        } else {
            self.b.iter_mut().for_each(|v| *v = 0.0);
        }
        self.linearising_torques()?;
        let m = self.thrust.len();
        for i in 0..dof {
            let mut s = if i >= 6 { self.tau_q[i - 6] } else { 0.0 };
            for k in 0..m {
                s += self.b[i * m + k] * self.thrust[k];
            }
            self.tau[i] = s - self.plant.c_zeta()[i] - self.plant.d_zeta()[i] - self.plant.g()[i];
        }
        base_kinematics(qt, zeta, &mut dy[..7]);
        dy[7..7 + n].copy_from_slice(&zeta[6..]);
        dy[zi..zi + dof].copy_from_slice(&self.tau);
        self.plant.solve(&mut dy[zi..zi + dof]);
        dy[xo..xo + 2 * n].copy_from_slice(self.ctrl.xi_dot());
        dy[xo + 2 * n] = uu;
        dy[xo + 2 * n + 1] = ww;
        Ok(())
    }
}

impl ClosedLoop for PlantLoop<'_> {
    fn controller(&self) -> &GameController<BarrierWeights> {
        self.ctrl
    }
    fn controller_mut(&mut self) -> &mut GameController<BarrierWeights> {
        self.ctrl
    }
    fn initial_state(&self, x0: &[f64], xi0: &[f64]) -> Vec<f64> {
        let n = self.n();
        let mut y = vec![0.0; self.dim()];
        y[3] = 1.0;
        for i in 0..n {
            y[7 + i] = x0[i] + self.q_d[i];
            y[7 + n + 6 + i] = x0[n + i];
        }
        y[13 + 2 * n..13 + 4 * n].copy_from_slice(xi0);
        y
    }
    fn error_state(&self, y: &[f64], x: &mut [f64]) {
        let n = self.n();
        for i in 0..n {
            x[i] = y[7 + i] - self.q_d[i];
            x[n + i] = y[13 + n + i];
        }
    }
    fn xi_offset(&self) -> usize {
        13 + 2 * self.n()
    }
    fn effort_index(&self) -> usize {
        13 + 4 * self.n()
    }
    fn qdd_offset(&self) -> usize {
        13 + self.n()
    }
    fn component_name(&self, i: usize) -> String {
        let n = self.n();
        match i {
            0..3 => ["base x", "base y", "base z"][i].into(),
            3..7 => format!("quaternion[{}]", i - 3),
            i if i < 7 + n => format!("q{}", i - 6),
            i if i < 13 + n => {
                ["v_x", "v_y", "v_z", "omega_x", "omega_y", "omega_z"][i - 7 - n].into()
            }
            i if i < 13 + 2 * n => format!("qdot{}", i - 12 - n),
            i if i < 13 + 4 * n => format!("xi{}", i - 12 - 2 * n),
            i if i == 13 + 4 * n => "control effort".into(),
            _ => "disturbance energy".into(),
        }
    }
    fn set_context(&mut self, t: f64, y: &[f64]) {
        let ctx = &mut self.ctrl.weights_mut().context;
        ctx.t = t;
        ctx.base_p = nalgebra::Vector3::new(y[0], y[1], y[2]);
        ctx.base_r = quat_to_matrix(&y[3..7]);
    }
    fn extra_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = (1..=self.n()).map(|i| format!("tau{i}")).collect();
        for s in [
            "base_x", "base_y", "base_z", "quat_w", "quat_x", "quat_y", "quat_z", "roll", "pitch",
            "yaw",
        ] {
            c.push(s.into());
        }
        c
    }
    fn actuator_torques(&self) -> Option<&[f64]> {
        Some(&self.tau_q)
    }
    fn extra_values(&self, y: &[f64], out: &mut Vec<f64>) {
        out.extend_from_slice(&self.tau_q);
        out.extend_from_slice(&y[..3]);
        out.extend_from_slice(&self.quat);
        let r = quat_to_matrix(&self.quat);
        out.push(r[(2, 1)].atan2(r[(2, 2)]));
        out.push((-r[(2, 0)]).clamp(-1.0, 1.0).asin());
        out.push(r[(1, 0)].atan2(r[(0, 0)]));
    }
}
