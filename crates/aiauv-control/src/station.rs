//! Station-keeping: the base held at a pose by the thrusters while the joints move.
//!
//! With the base twist `ν_b = (v, ω)` (base coordinates), the pose `(p, R)` in the world and the
//! hold pose `(p_h, R_h)`, the desired base acceleration is a PD law on the pose error,
//!
//! ```text
//! p̈_d = −k_p (p − p_h) − k_d R v                           (world),
//! v̇_d = Rᵀ p̈_d − ω × v,                                   (so that p̈ = R (v̇ + ω × v) = p̈_d)
//! ω̇_d = −k_R e_R − k_ω ω,   e_R = 2 sgn(η_e) ε_e,  (η_e, ε_e) = Q_h⁻¹ ⊗ Q,
//! ```
//!
//! and the base wrench that gives it, from the base rows of (37) with the controller's estimates
//! and the arm's reaction fed forward through the joint acceleration `v` that (41) imposes:
//!
//! ```text
//! τ_c = M̂_bb ν̇_b,d + M̂_bq v + Ĉ_b ζ + D̂_b ζ + ĝ_b.
//! ```
//!
//! The thrusters produce it through `B_b(q)` ([`crate::allocation`]); the forces are the nominal
//! thrust of the command (and of the safety filter, which departs from it only where a barrier
//! row needs the thrusters).

use crate::ControlError;
use crate::allocation::{AllocationMethod, AllocationReport, ThrustAllocator};
use aiauv_model::Dynamics;
use aiauv_model::dynamics::quat_to_matrix;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// Settings of station-keeping.
#[derive(Debug, Clone, PartialEq)]
pub struct StationConfig {
    /// Hold position of the base in the world (m).
    pub hold_position: [f64; 3],
    /// Hold attitude, unit quaternion `[w, x, y, z]`.
    pub hold_orientation: [f64; 4],
    /// `k_p` (1/s²) of the position.
    pub kp_position: f64,
    /// `k_d` (1/s) of the position.
    pub kd_position: f64,
    /// `k_R` (1/s²) of the attitude.
    pub kp_attitude: f64,
    /// `k_ω` (1/s) of the attitude.
    pub kd_attitude: f64,
    /// Whether the arm's reaction `M̂_bq v` (and the base's bias terms) are fed forward.
    pub feed_forward: bool,
    /// The allocation.
    pub allocation: AllocationMethod,
    /// Each thruster's limit (N).
    pub max_force: Vec<f64>,
}

impl StationConfig {
    /// Holding `position`, `orientation` with the gains `ω_n = 2 rad/s`, critically damped in
    /// position and attitude, the reaction fed forward, the QP allocation.
    pub fn hold(position: [f64; 3], orientation: [f64; 4], max_force: Vec<f64>) -> Self {
        Self {
            hold_position: position,
            hold_orientation: orientation,
            kp_position: 4.0,
            kd_position: 4.0,
            kp_attitude: 4.0,
            kd_attitude: 4.0,
            feed_forward: true,
            allocation: AllocationMethod::Qp,
            max_force,
        }
    }
}

/// The station-keeping stage with its buffers.
#[derive(Debug, Clone)]
pub struct StationKeeping {
    config: StationConfig,
    hold_r: UnitQuaternion<f64>,
    allocator: ThrustAllocator,
    b: Vec<f64>,
    acceleration: [f64; 6],
    wrench: [f64; 6],
    error: [f64; 6],
}

impl StationKeeping {
    /// The stage for a vehicle with `m` thrusters and `dof` degrees of freedom.
    ///
    /// # Errors
    /// [`ControlError::BadSetting`] for a gain that is negative or not finite, a hold pose that is
    /// not finite or a zero quaternion; [`ControlError::WrongLength`] unless there is one limit a
    /// thruster.
    pub fn new(config: StationConfig, m: usize, dof: usize) -> Result<Self, ControlError> {
        if config.max_force.len() != m || m == 0 {
            return Err(ControlError::WrongLength {
                what: "station-keeping thrusters (max_force, one per thruster of the vehicle)",
                expected: m,
                found: config.max_force.len(),
            });
        }
        for (field, v) in [
            ("station.kp_position", config.kp_position),
            ("station.kd_position", config.kd_position),
            ("station.kp_attitude", config.kp_attitude),
            ("station.kd_attitude", config.kd_attitude),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ControlError::BadSetting {
                    field,
                    value: v,
                    valid: "a finite gain ≥ 0",
                });
            }
        }
        let pose = config.hold_position.iter().chain(&config.hold_orientation);
        if let Some(v) = pose.copied().find(|v| !v.is_finite()) {
            return Err(ControlError::BadSetting {
                field: "station.hold_position / hold_orientation",
                value: v,
                valid: "finite numbers",
            });
        }
        let [w, x, y, z] = config.hold_orientation;
        let norm = aiauv_model::quaternion::norm(&config.hold_orientation);
        if !(norm > 1e-6) {
            return Err(ControlError::BadSetting {
                field: "station.hold_orientation",
                value: norm,
                valid: "a quaternion [w, x, y, z] of norm > 0 (it is normalised)",
            });
        }
        let hold_r = UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z));
        let allocator =
            ThrustAllocator::new(config.allocation, config.max_force.clone(), vec![1.0; m])?;
        Ok(Self {
            hold_r,
            allocator,
            b: vec![0.0; dof * m],
            acceleration: [0.0; 6],
            wrench: [0.0; 6],
            error: [0.0; 6],
            config,
        })
    }

    /// The settings.
    pub fn config(&self) -> &StationConfig {
        &self.config
    }

    /// The desired base acceleration `ν̇_b,d` (base coordinates) at the measured pose and twist,
    /// and the pose error `(p − p_h, e_R)` kept for [`StationKeeping::pose_error`].
    pub fn desired_acceleration(
        &mut self,
        position: &[f64; 3],
        orientation: &[f64; 4],
        twist: &[f64; 6],
    ) -> [f64; 6] {
        let c = &self.config;
        let r = quat_to_matrix(orientation);
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let ep = Vector3::from(*position) - Vector3::from(c.hold_position);
        let pdd = -c.kp_position * ep - c.kd_position * (r * v);
        let vd = r.transpose() * pdd - w.cross(&v);
        let [qw, qx, qy, qz] = *orientation;
        let q = UnitQuaternion::from_quaternion(Quaternion::new(qw, qx, qy, qz));
        let e = self.hold_r.inverse() * q;
        let s = if e.w < 0.0 { -2.0 } else { 2.0 };
        let er = Vector3::new(e.i, e.j, e.k) * s;
        let wd = -c.kp_attitude * er - c.kd_attitude * w;
        self.error = [ep.x, ep.y, ep.z, er.x, er.y, er.z];
        self.acceleration = [vd.x, vd.y, vd.z, wd.x, wd.y, wd.z];
        self.acceleration
    }

    /// The nominal thrust `out` (N) for the measured base state, at the evaluation of `model`
    /// (the estimates, evaluated at the measurement) and the joint acceleration `v` (41) will
    /// impose. Allocates nothing.
    ///
    /// # Errors
    /// What [`ThrustAllocator::allocate`] reports.
    pub fn thrust(
        &mut self,
        model: &mut Dynamics,
        pose: (&[f64; 3], &[f64; 4]),
        twist: &[f64; 6],
        v: &[f64],
        out: &mut [f64],
    ) -> Result<(), ControlError> {
        let a = self.desired_acceleration(pose.0, pose.1, twist);
        let (dof, n) = (model.dof(), model.n());
        let mm = model.m();
        for r in 0..6 {
            let mut s: f64 = (0..6).map(|c| mm[r * dof + c] * a[c]).sum();
            if self.config.feed_forward {
                s += (0..n).map(|j| mm[r * dof + 6 + j] * v[j]).sum::<f64>();
                s += model.c_zeta()[r] + model.d_zeta()[r] + model.g()[r];
            }
            self.wrench[r] = s;
        }
        model.thruster_matrix(&mut self.b);
        let m = self.allocator.thrusters();
        let f = self.allocator.allocate(&self.b[..6 * m], &self.wrench)?;
        out.copy_from_slice(f);
        Ok(())
    }

    /// The commanded base wrench `τ_c` of the last call (N, N·m, base coordinates).
    pub fn wrench(&self) -> &[f64; 6] {
        &self.wrench
    }

    /// The desired base acceleration of the last call.
    pub fn acceleration(&self) -> &[f64; 6] {
        &self.acceleration
    }

    /// The pose error `(p − p_h` (world, m), `e_R` (rad, ≈ the rotation vector for small
    /// errors)) of the last call.
    pub fn pose_error(&self) -> &[f64; 6] {
        &self.error
    }

    /// What the allocation achieved at the last call.
    pub fn allocation(&self) -> AllocationReport {
        self.allocator.report()
    }
}
