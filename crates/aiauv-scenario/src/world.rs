//! Obstacles in scenario files: shapes in the world frame and their motion.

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
