//! The structs of the ABI (`#[repr(C)]`) and their conversion to the controller's types, which
//! allocates nothing.

use crate::message::Failure;
use aiauv_control::ObstacleState;
use aiauv_model::geometry::{Shape, ShapeKind, ShapeParams};
use nalgebra::Vector3;

/// [`AiauvObstacleState::kind`]: a ball of `radius` about `a`.
pub const AIAUV_SHAPE_SPHERE: u32 = 0;
/// [`AiauvObstacleState::kind`]: the points within `radius` of the segment `a`–`b`.
pub const AIAUV_SHAPE_CAPSULE: u32 = 1;
/// [`AiauvObstacleState::kind`]: the solid `{x : b · (x - a) ≤ 0}` (`a` on the plane, `b` the
/// unit outward normal; `radius` unused).
pub const AIAUV_SHAPE_HALF_SPACE: u32 = 2;

/// An obstacle as a sensor gives it at one instant, in the world frame.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AiauvObstacleState {
    /// `AIAUV_SHAPE_SPHERE`, `AIAUV_SHAPE_CAPSULE` or `AIAUV_SHAPE_HALF_SPACE`.
    pub kind: u32,
    /// Sphere: centre; capsule: one end of the axis; half-space: a point of the plane (m).
    pub a: [f64; 3],
    /// Capsule: the other end (m); half-space: the unit outward normal; sphere: unused.
    pub b: [f64; 3],
    /// Sphere, capsule: radius (m, ≥ 0); half-space: unused.
    pub radius: f64,
    /// Velocity (m/s).
    pub velocity: [f64; 3],
}

/// What the vehicle measures at one instant. Arrays are borrowed for the call only.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AiauvMeasurement {
    /// Joint angles (rad), `q_len` = n entries.
    pub q: *const f64,
    /// Entries of `q`.
    pub q_len: usize,
    /// Joint rates (rad/s), n entries.
    pub qdot: *const f64,
    /// Entries of `qdot`.
    pub qdot_len: usize,
    /// Base position in the world (m).
    pub base_position: [f64; 3],
    /// Base attitude, unit quaternion `[w, x, y, z]` (normalised by the controller).
    pub base_orientation: [f64; 4],
    /// Base twist `(v, ω)` in base coordinates at the base origin (m/s, rad/s).
    pub base_twist: [f64; 6],
    /// Every obstacle of the scenario, in its order (`aiauv_controller_obstacle_name`).
    pub obstacles: *const AiauvObstacleState,
    /// Entries of `obstacles`.
    pub obstacles_len: usize,
}

/// The HJI certificate (10) at the state and ξ of the last update.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AiauvCertificate {
    /// HJI1 of (10a), derived form; the solution requires `hji1 ≥ 0`.
    pub hji1: f64,
    /// HJI2 of (10b), derived form; the solution requires `hji2 ≤ 0`.
    pub hji2: f64,
    /// HJI1 as printed in the paper.
    pub hji1_printed: f64,
    /// HJI2 as printed in the paper.
    pub hji2_printed: f64,
    /// `V1(x, ξ)`, eq. (9).
    pub v1: f64,
    /// `V2(x, ξ)`, eq. (9).
    pub v2: f64,
    /// `h1ᵀ h1 = xᵀ Q1(x) x`.
    pub h1_sq: f64,
    /// `h2ᵀ h2 = xᵀ Q2(x) x`.
    pub h2_sq: f64,
}

impl From<h2hinf::Certificate> for AiauvCertificate {
    fn from(c: h2hinf::Certificate) -> Self {
        Self {
            hji1: c.hji1,
            hji2: c.hji2,
            hji1_printed: c.hji1_printed,
            hji2_printed: c.hji2_printed,
            v1: c.v1,
            v2: c.v2,
            h1_sq: c.h1_sq,
            h2_sq: c.h2_sq,
        }
    }
}

/// What the safety filter did at the last update.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AiauvFilterReport {
    /// Whether the controller has a safety filter (all else is zero without one).
    pub present: bool,
    /// Constraint rows active at the solution.
    pub active_rows: usize,
    /// `‖u_applied − u*‖` (rad/s²).
    pub change: f64,
    /// Slacks of the contact, limit and torque rows.
    pub slack: [f64; 3],
    /// `‖δ‖` of the thrust change (N), when the thrusters are the filter's inputs.
    pub thrust_change: f64,
}

impl From<aiauv_control::FilterReport> for AiauvFilterReport {
    fn from(r: aiauv_control::FilterReport) -> Self {
        Self {
            present: true,
            active_rows: r.active_rows,
            change: r.change,
            slack: r.slack,
            thrust_change: r.thrust_change,
        }
    }
}

/// The barrier margins at the configuration of the last update (views into the handle).
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AiauvMargins {
    /// Clearance (m) of each self-collision pair.
    pub pair_clearance: *const f64,
    /// `d_ij − ρ_ij²` of each pair (the pole of its barrier at 0).
    pub pair_pole: *const f64,
    /// Entries of `pair_clearance` and `pair_pole`.
    pub pairs: usize,
    /// Clearance (m) of each obstacle to each link, obstacle-major.
    pub obstacle_clearance: *const f64,
    /// Entries of `obstacle_clearance`.
    pub obstacle_clearance_len: usize,
}

/// `ptr[..len]`, `&[]` for a zero length.
///
/// # Safety
/// With `len > 0`, `ptr` must be NULL or point to `len` readable, initialised values that are not
/// written during the borrow.
pub(crate) unsafe fn slice<'a, T>(
    ptr: *const T,
    len: usize,
    what: &'static str,
) -> Result<&'a [T], Failure> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() {
        return Err(Failure::Null(what));
    }
    // SAFETY: non-NULL, and the caller promises `len` readable values.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

fn v3(v: [f64; 3]) -> Vector3<f64> {
    Vector3::new(v[0], v[1], v[2])
}

/// The controller's obstacle from the C one, checked (finite, known kind, radius ≥ 0).
pub(crate) fn obstacle(k: usize, o: &AiauvObstacleState) -> Result<ObstacleState, Failure> {
    for (field, v) in [("a", &o.a), ("b", &o.b), ("velocity", &o.velocity)] {
        if let Some(entry) = v.iter().position(|x| !x.is_finite()) {
            return Err(Failure::NonFinite {
                what: "obstacles",
                index: k,
                field,
                entry,
                value: v[entry],
            });
        }
    }
    let Some(kind) = ShapeKind::from_code(o.kind) else {
        return Err(Failure::UnknownShape {
            index: k,
            kind: o.kind,
        });
    };
    let params = ShapeParams {
        kind,
        a: v3(o.a),
        b: v3(o.b),
        radius: o.radius,
    };
    let shape = Shape::from_params(&params).map_err(|bad| Failure::BadObstacle {
        index: k,
        why: bad.why,
        value: bad.value,
    })?;
    Ok(ObstacleState {
        shape,
        velocity: v3(o.velocity),
        // The C struct carries no velocity error: its obstacles' velocities are exact.
        velocity_error: 0.0,
    })
}

/// The C obstacle of the controller's.
pub(crate) fn obstacle_c(o: &ObstacleState) -> AiauvObstacleState {
    let a = |v: &Vector3<f64>| [v.x, v.y, v.z];
    let p = o.shape.params();
    AiauvObstacleState {
        kind: p.kind.code(),
        a: a(&p.a),
        b: a(&p.b),
        radius: p.radius,
        velocity: a(&o.velocity),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The header's constants are literals (cbindgen writes no `const fn` call): each is its
    /// kind's code.
    #[test]
    fn the_shape_constants_are_the_kinds_codes() {
        assert_eq!(AIAUV_SHAPE_SPHERE, ShapeKind::Sphere.code());
        assert_eq!(AIAUV_SHAPE_CAPSULE, ShapeKind::Capsule.code());
        assert_eq!(AIAUV_SHAPE_HALF_SPACE, ShapeKind::HalfSpace.code());
    }

    #[test]
    fn an_unknown_kind_is_refused_naming_every_kind_and_a_capsule_comes_back() {
        let mut bad = AiauvObstacleState {
            kind: ShapeKind::ALL.len() as u32,
            ..Default::default()
        };
        let e = obstacle(2, &bad).unwrap_err();
        assert_eq!(
            e.to_string(),
            "the measured obstacles[2] has an unknown kind (0 sphere, 1 capsule, 2 half-space are valid) (got 3)"
        );
        bad.kind = AIAUV_SHAPE_CAPSULE;
        bad.a = [1.0, 2.0, 3.0];
        bad.b = [4.0, 5.0, 6.0];
        bad.radius = 0.5;
        let back = obstacle_c(&obstacle(0, &bad).unwrap());
        assert_eq!(back, bad);
    }
}
