//! The pieces a family draws its obstacles from: an obstacle of a shape and a motion, a ball, a
//! pipe of random length and radius, a constant velocity, a shape crossing the arm's sweep, and a
//! scene obstacle's static geometry.

use super::{Stream, arr};
use aiauv_model::geometry::{Motion, Obstacle};
use aiauv_sim::{MotionSpec, ObstacleSpec, ShapeSpec};
use nalgebra::Vector3;

pub(super) fn obstacle(name: String, shape: ShapeSpec, motion: MotionSpec) -> ObstacleSpec {
    ObstacleSpec {
        name,
        shape,
        motion,
        weight: 1.0,
    }
}

pub(super) fn ball(centre: Vector3<f64>, radius: f64) -> ShapeSpec {
    ShapeSpec::Sphere {
        centre: arr(centre),
        radius,
    }
}

pub(super) fn pipe(
    r: &mut Stream,
    anchor: Vector3<f64>,
    length: [f64; 2],
    radius: [f64; 2],
) -> ShapeSpec {
    let mut d = r.direction();
    d.z *= 0.3;
    let half = d.normalize() * (0.5 * r.uniform(length[0], length[1]));
    ShapeSpec::Capsule {
        a: arr(anchor - half),
        b: arr(anchor + half),
        radius: r.uniform(radius[0], radius[1]),
    }
}

pub(super) fn velocity(v: Vector3<f64>) -> MotionSpec {
    MotionSpec::ConstantVelocity { velocity: arr(v) }
}

/// A ball at `speed` that crosses `target` at `t_cross`, from direction `dir`.
pub(super) fn crossing(
    name: &str,
    target: Vector3<f64>,
    dir: Vector3<f64>,
    speed: f64,
    t: f64,
    radius: f64,
) -> ObstacleSpec {
    obstacle(
        name.into(),
        ball(target - dir * (speed * t), radius),
        velocity(dir * speed),
    )
}

/// The model's obstacle of a static shape spec (the specs the families draw are valid).
pub(super) fn static_obstacle(shape: &ShapeSpec) -> Obstacle {
    Obstacle {
        name: "probe".into(),
        shape: shape.shape(),
        motion: Motion::Static,
    }
}
