//! Obstacles in scenario files: shapes in the world frame and their motion.

use crate::field_table::{FieldDoc, f};
use aiauv_model::geometry::Shape;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// An obstacle: `[[obstacles]]` with a name, a shape and a motion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Name used in reports.
    pub name: String,
    /// Shape at zero offset.
    pub shape: ShapeSpec,
    /// Motion (default static).
    #[serde(default)]
    pub motion: MotionSpec,
    /// Weight of this obstacle's term in `g^o` (multiplies `β^o`; 0 leaves the obstacle to
    /// monitoring only).
    #[serde(default = "unit_weight", skip_serializing_if = "is_unit")]
    pub weight: f64,
}

fn unit_weight() -> f64 {
    1.0
}

fn is_unit(w: &f64) -> bool {
    *w == 1.0
}

/// Obstacle shapes, in the world frame (z up).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ShapeSpec {
    /// A ball.
    Sphere {
        /// Centre (m).
        centre: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
    /// A pipe or beam: points within `radius` of the segment `a`–`b`.
    Capsule {
        /// One end of the axis (m).
        a: [f64; 3],
        /// Other end (m).
        b: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
    /// A seabed or wall: the solid behind the plane through `point` with outward `normal`.
    HalfSpace {
        /// A point of the plane (m).
        point: [f64; 3],
        /// Outward normal (normalised on reading).
        normal: [f64; 3],
    },
}

/// The scenario reference's entries of the shapes (`obstacles.shape.*`, in file order), beside
/// the shapes they describe: a new shape's dimensions are documented here, and a test of the
/// reference holds every field a scenario can hold to an entry.
pub(crate) const SHAPE_FIELDS: &[FieldDoc] = &[
    f(
        "obstacles.shape.kind",
        "Shape",
        "",
        "required",
        "\"sphere\", \"capsule\" or \"half-space\"",
    ),
    f(
        "obstacles.shape.centre",
        "Sphere: centre, world frame (z up)",
        "m",
        "required",
        "3 numbers within ±1e6",
    ),
    f(
        "obstacles.shape.radius",
        "Sphere or capsule: radius",
        "m",
        "required",
        "in (0, 1e6]",
    ),
    f(
        "obstacles.shape.a",
        "Capsule: one end of its axis",
        "m",
        "required",
        "3 numbers",
    ),
    f(
        "obstacles.shape.b",
        "Capsule: the other end",
        "m",
        "required",
        "3 numbers",
    ),
    f(
        "obstacles.shape.point",
        "Half-space: a point of its plane",
        "m",
        "required",
        "3 numbers",
    ),
    f(
        "obstacles.shape.normal",
        "Half-space: outward normal",
        "1",
        "required",
        "3 numbers, not all 0",
    ),
];

/// One dimension of a shape, as a scenario's check reads it ([`ShapeSpec::fields`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShapeField {
    /// A radius (m): a number > 0.
    Radius(f64),
    /// A point (m).
    Point([f64; 3]),
    /// A direction: a non-zero vector, normalised on reading.
    Direction([f64; 3]),
}

impl ShapeSpec {
    /// Every dimension of the shape with its field's name (`radius`, `centre`, `a`, `b`, `point`,
    /// `normal`), radius first, in the order a check reports them: what [`ShapeSpec::shape`]
    /// reads, for a check to hold each to its kind's bounds without knowing the shape.
    ///
    /// ```
    /// use aiauv_scenario::{ShapeField, ShapeSpec};
    /// let ball = ShapeSpec::Sphere { centre: [1.0, 0.0, 0.0], radius: 0.2 };
    /// assert_eq!(
    ///     ball.fields(),
    ///     [("radius", ShapeField::Radius(0.2)), ("centre", ShapeField::Point([1.0, 0.0, 0.0]))]
    /// );
    /// ```
    pub fn fields(&self) -> Vec<(&'static str, ShapeField)> {
        match *self {
            ShapeSpec::Sphere { centre, radius } => vec![
                ("radius", ShapeField::Radius(radius)),
                ("centre", ShapeField::Point(centre)),
            ],
            ShapeSpec::Capsule { a, b, radius } => vec![
                ("radius", ShapeField::Radius(radius)),
                ("a", ShapeField::Point(a)),
                ("b", ShapeField::Point(b)),
            ],
            ShapeSpec::HalfSpace { point, normal } => vec![
                ("point", ShapeField::Point(point)),
                ("normal", ShapeField::Direction(normal)),
            ],
        }
    }

    /// The model's shape (a half-space's normal normalised). The fields are not checked: a
    /// scenario's preparation holds them to their bounds first ([`ShapeSpec::fields`]).
    pub fn shape(&self) -> Shape {
        let v = |a: &[f64; 3]| Vector3::new(a[0], a[1], a[2]);
        match self {
            ShapeSpec::Sphere { centre, radius } => Shape::Sphere {
                centre: v(centre),
                radius: *radius,
            },
            ShapeSpec::Capsule { a, b, radius } => Shape::Capsule {
                a: v(a),
                b: v(b),
                radius: *radius,
            },
            ShapeSpec::HalfSpace { point, normal } => {
                let n = v(normal);
                Shape::HalfSpace {
                    point: v(point),
                    normal: n / n.norm(),
                }
            }
        }
    }
}

/// Obstacle motion: a translation of the shape over time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum MotionSpec {
    /// Does not move.
    #[default]
    Static,
    /// Constant velocity (m/s).
    ConstantVelocity {
        /// Velocity (m/s).
        velocity: [f64; 3],
    },
    /// Offsets at times, linearly interpolated (held before the first and after the last).
    Waypoints {
        /// Times (s), increasing.
        times: Vec<f64>,
        /// Offsets (m), one per time.
        offsets: Vec<[f64; 3]>,
    },
    /// `amplitude · sin(2π t / period + phase)`.
    Periodic {
        /// Amplitude (m).
        amplitude: [f64; 3],
        /// Period (s).
        period: f64,
        /// Phase (rad).
        #[serde(default)]
        phase: f64,
    },
}
