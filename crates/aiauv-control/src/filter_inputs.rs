//! What one call of the safety filter is given: the state a row is built at, the terms of a
//! row's right-hand side, the base's motion, the model's error terms and the torque map of (41).
//! Beneath both the filter ([`crate::filter`], which re-exports these types) and the margins'
//! rows, which are built at this state.

use aiauv_model::ChainPose;

/// The state a row is built at: the measured configuration and rates, and the known part of
/// the joint acceleration besides `u`.
#[derive(Debug, Clone, Copy)]
pub struct FilterState<'a> {
    /// The time of the call (s): the disturbance observer's clock (unused without one).
    pub time: f64,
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
    /// The terms the model error acts through ([`crate::filter::model_error_terms`]); `None`: no model (a
    /// double integrator, whose input gain alone is uncertain).
    pub error: Option<ErrorTerms<'a>>,
}

/// What barrier row `k` was built from at the last call ([`crate::filter::SafetyFilter::row_terms`]): its
/// `ḧ = j_b·ν̇_b + j_q·q̈ + κ` and the condition `ḧ + k₁ḣ + k₀h ≥ W`.
#[derive(Debug, Clone, Copy)]
pub struct RowTerms<'a> {
    /// `j_b` over the base's acceleration `(v̇, ω̇)` (base coordinates).
    pub base: [f64; 6],
    /// `j_q` over `q̈`.
    pub joints: &'a [f64],
    /// `κ`.
    pub kinematic: f64,
    /// `ḣ`.
    pub hdot: f64,
    /// `h`.
    pub h: f64,
    /// `k₁ = α₁ + α₂`, `k₀ = α₁α₂` of the row.
    pub gains: [f64; 2],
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
    /// Each obstacle's bound on the error of its velocity (m/s; see
    /// [`crate::ObstacleState::velocity_error`]); empty or zero: exact.
    pub obstacle_velocity_error: &'a [f64],
}

impl BaseMotion<'_> {
    /// The stacked acceleration `a = [A a_q + a + E d; a_q]` for the joint acceleration
    /// `a_q = u + offset` (n) and the thrust beyond the plant's `d` (`E d` only where `d` and `E`
    /// have the thrusters' size), into `a` (6 + n).
    pub(crate) fn stacked_acceleration(&self, u: &[f64], offset: &[f64], d: &[f64], a: &mut [f64]) {
        let n = u.len();
        for i in 0..n {
            a[6 + i] = u[i] + offset[i];
        }
        let (e, mt) = (self.thrust_map, d.len());
        let steer = mt > 0 && e.len() == 6 * mt;
        for r in 0..6 {
            let mut s = self.acc_bias[r];
            for i in 0..n {
                s += self.acc_map[r * n + i] * a[6 + i];
            }
            if steer {
                for k in 0..mt {
                    s += e[r * mt + k] * d[k];
                }
            }
            a[r] = s;
        }
    }
}

/// The model's terms through which its error acts (see [`crate::filter::Uncertainty`]).
#[derive(Debug, Clone, Copy)]
pub struct ErrorTerms<'a> {
    /// `c = M̂⁻¹Ĉζ` (dof = 6 + n).
    pub c: &'a [f64],
    /// `d = M̂⁻¹D̂ζ` (dof).
    pub d: &'a [f64],
    /// `M̂⁻¹B` (dof × thrusters, row-major; empty when the thrust is exact).
    pub thrust_gain: &'a [f64],
    /// The largest force each thruster may give now (N): the bound of the thrust error.
    pub thrust_force: &'a [f64],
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
