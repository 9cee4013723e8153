//! Distances between link shapes and obstacles in the world (obstacle avoidance, the extension of
//! Sec. III-C). Links are spheres (as in the paper: radius `l_i`, half the link length, about the
//! link centre) or capsules (the link's own cylinder with rounded ends: the segment along the
//! link axis, radius `r`). Obstacles are spheres, capsules (pipes, beams) and half-spaces (seabed,
//! walls), static or moving along a prescribed path.

mod shape;

pub use shape::{Shape, ShapeKind};

use nalgebra::Vector3;

/// `x y z`, as MJCF writes a vector (the shapes' geoms here, the document in [`crate::mjcf`]).
pub(crate) fn v3(v: &Vector3<f64>) -> String {
    format!("{} {} {}", v.x, v.y, v.z)
}

/// Closest point to `p` on the segment `a`–`b`, as the parameter `t ∈ [0, 1]`.
#[inline]
pub fn closest_on_segment(p: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let ab = b - a;
    let den = ab.norm_squared();
    if den == 0.0 {
        return 0.0;
    }
    ((p - a).dot(&ab) / den).clamp(0.0, 1.0)
}

/// Closest points of the segments `p1`–`q1` and `p2`–`q2`, as parameters `(s, t) ∈ [0, 1]²`
/// (the classic clamped solution of the 2×2 normal equations).
pub fn closest_between_segments(
    p1: &Vector3<f64>,
    q1: &Vector3<f64>,
    p2: &Vector3<f64>,
    q2: &Vector3<f64>,
) -> (f64, f64) {
    let (d1, d2, r) = (q1 - p1, q2 - p2, p1 - p2);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let eps = 1e-300;
    if a <= eps && e <= eps {
        return (0.0, 0.0);
    }
    if a <= eps {
        return (0.0, (f / e).clamp(0.0, 1.0));
    }
    let c = d1.dot(&r);
    if e <= eps {
        return ((-c / a).clamp(0.0, 1.0), 0.0);
    }
    let b = d1.dot(&d2);
    let den = a * e - b * b;
    let mut s = if den > 1e-14 * a * e {
        ((b * f - c * e) / den).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let mut t = (b * s + f) / e;
    if t < 0.0 {
        t = 0.0;
        s = (-c / a).clamp(0.0, 1.0);
    } else if t > 1.0 {
        t = 1.0;
        s = ((b - c) / a).clamp(0.0, 1.0);
    }
    (s, t)
}

/// The result of a distance query: the clearance between the surfaces (negative when they
/// overlap), the closest point on the first shape's core, and the unit direction along which the
/// clearance grows fastest when that point moves (from the obstacle towards the link).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Surface-to-surface clearance (m).
    pub clearance: f64,
    /// Closest point on the core (segment or centre) of the link shape.
    pub point: Vector3<f64>,
    /// `∂ clearance / ∂ point` (a unit vector).
    pub normal: Vector3<f64>,
}

/// A shape as two points and a radius, the C ABI's layout: a sphere's centre (`b` zero); a
/// capsule's ends; a half-space's point and outward normal (`radius` zero).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShapeParams {
    /// Which shape.
    pub kind: ShapeKind,
    /// The first point (m).
    pub a: Vector3<f64>,
    /// The second point (m), or a half-space's normal.
    pub b: Vector3<f64>,
    /// The radius (m).
    pub radius: f64,
}

/// Why [`Shape::from_params`] refused: what is wrong, and the offending value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BadShape {
    /// What is wrong, as the end of a sentence about the shape (`has a radius that …`).
    pub why: &'static str,
    /// The value refused.
    pub value: f64,
}

/// How the normal of a link's contact with a shape turns as the two move: the curvature term
/// a clearance barrier's second derivative needs ([`Shape::turning`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Turning {
    /// The normal is fixed (a plane): no turning term.
    Fixed,
    /// The normal turns about the shape's core.
    About {
        /// The distance between the two cores: clearance plus both radii, at least 1e-12 (m).
        d: f64,
        /// The link's closest point, as the parameter on its core `a`–`b`.
        s: f64,
        /// The shape's own axis where its closest point is free to slide along it (strictly
        /// inside a capsule's segment); `None` where it is held (a sphere's centre, an end).
        free: Option<Vector3<f64>>,
    },
}

/// Clearance between a link core (the segment `a`–`b`, a single point when `a == b`) of radius
/// `r` and an obstacle shape ([`Shape::contact`]). Only the link's closest point carries the
/// gradient (the obstacle does not move with the joints).
pub fn link_contact(a: &Vector3<f64>, b: &Vector3<f64>, r: f64, obstacle: &Shape) -> Contact {
    obstacle.contact(a, b, r)
}

/// How an obstacle moves: its shape at `t` is the reference shape translated by `offset(t)`.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// Does not move.
    Static,
    /// Moves with a constant velocity (m/s).
    ConstantVelocity(Vector3<f64>),
    /// Offsets at given times, linearly interpolated, held constant outside the first and last time.
    Waypoints(Vec<(f64, Vector3<f64>)>),
    /// `amplitude · sin(2π t / period + phase)`.
    Periodic {
        /// Amplitude vector (m).
        amplitude: Vector3<f64>,
        /// Period (s).
        period: f64,
        /// Phase (rad).
        phase: f64,
    },
}

impl Motion {
    /// The translation at time `t`.
    pub fn offset(&self, t: f64) -> Vector3<f64> {
        match self {
            Motion::Static => Vector3::zeros(),
            Motion::ConstantVelocity(v) => v * t,
            Motion::Waypoints(w) => {
                if w.is_empty() {
                    return Vector3::zeros();
                }
                if t <= w[0].0 {
                    return w[0].1;
                }
                for k in 1..w.len() {
                    if t <= w[k].0 {
                        let (t0, p0) = w[k - 1];
                        let (t1, p1) = w[k];
                        let s = if t1 > t0 { (t - t0) / (t1 - t0) } else { 1.0 };
                        return p0 + (p1 - p0) * s;
                    }
                }
                w[w.len() - 1].1
            }
            Motion::Periodic {
                amplitude,
                period,
                phase,
            } => amplitude * (2.0 * std::f64::consts::PI * t / period + phase).sin(),
        }
    }
}

impl Motion {
    /// The velocity `d offset / dt` at time `t` (m/s); one-sided at a waypoint (the segment that
    /// starts there), zero outside the waypoints' span.
    pub fn velocity(&self, t: f64) -> Vector3<f64> {
        match self {
            Motion::Static => Vector3::zeros(),
            Motion::ConstantVelocity(v) => *v,
            Motion::Waypoints(w) => {
                let k = w.partition_point(|(tk, _)| *tk <= t);
                if k == 0 || k >= w.len() {
                    return Vector3::zeros();
                }
                let ((t0, p0), (t1, p1)) = (w[k - 1], w[k]);
                if t1 > t0 {
                    (p1 - p0) / (t1 - t0)
                } else {
                    Vector3::zeros()
                }
            }
            Motion::Periodic {
                amplitude,
                period,
                phase,
            } => {
                let w = 2.0 * std::f64::consts::PI / period;
                amplitude * (w * (w * t + phase).cos())
            }
        }
    }
}

/// An obstacle: a shape and its motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Obstacle {
    /// Name used in reports.
    pub name: String,
    /// The shape at zero offset.
    pub shape: Shape,
    /// The motion.
    pub motion: Motion,
}

impl Obstacle {
    /// The shape at time `t`.
    pub fn at(&self, t: f64) -> Shape {
        let o = self.motion.offset(t);
        self.shape.moved(|x| x + o, |n| n)
    }
}
