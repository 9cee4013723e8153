//! The obstacle shapes, and every question a reader asks of one: its clearance from a link
//! ([`Shape::contact`]), how that clearance's normal turns ([`Shape::turning`]), how it moves
//! ([`Shape::moved`], [`Shape::recentred`]), what a sonar sees of it ([`Shape::centre`]), how it
//! is drawn ([`Shape::reference_point`], [`Shape::radius`], [`Shape::axis`], [`Shape::mjcf_geom`])
//! and how it crosses the C ABI ([`Shape::params`], [`Shape::from_params`]).
//!
//! The controller's rows, the MPC, the sonar, the recorder, the report, the MJCF export and the
//! C ABI ask these methods and never match a shape's variant: a new shape is a variant of
//! [`Shape`] and of [`ShapeKind`] with its arm in each method here, its settings in the
//! scenario's `ShapeSpec`, and its drawing in the report's page.

use super::{
    BadShape, Contact, ShapeParams, Turning, closest_between_segments, closest_on_segment, v3,
};
use nalgebra::Vector3;

/// A shape in the world at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// Ball of radius `radius` about `centre`.
    Sphere {
        /// Centre (m).
        centre: Vector3<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// Points within `radius` of the segment `a`–`b`.
    Capsule {
        /// One end of the axis (m).
        a: Vector3<f64>,
        /// The other end (m).
        b: Vector3<f64>,
        /// Radius (m).
        radius: f64,
    },
    /// The solid `{x : normal · (x - point) ≤ 0}`; `normal` (unit) points out of the solid.
    HalfSpace {
        /// A point on the boundary plane (m).
        point: Vector3<f64>,
        /// Unit outward normal.
        normal: Vector3<f64>,
    },
}

/// Which shape, without its dimensions: its name in files and pages, and its code in the C ABI.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ShapeKind {
    /// [`Shape::Sphere`].
    Sphere,
    /// [`Shape::Capsule`].
    Capsule,
    /// [`Shape::HalfSpace`].
    HalfSpace,
}

impl ShapeKind {
    /// Every kind, in the order of their codes.
    pub const ALL: [ShapeKind; 3] = [ShapeKind::Sphere, ShapeKind::Capsule, ShapeKind::HalfSpace];

    /// The name a scenario's `kind` and the report use.
    ///
    /// ```
    /// use aiauv_model::geometry::ShapeKind;
    /// assert_eq!(ShapeKind::HalfSpace.name(), "half-space");
    /// ```
    pub const fn name(self) -> &'static str {
        match self {
            ShapeKind::Sphere => "sphere",
            ShapeKind::Capsule => "capsule",
            ShapeKind::HalfSpace => "half-space",
        }
    }

    /// The code of the C ABI's `AIAUV_SHAPE_*` constants.
    pub const fn code(self) -> u32 {
        match self {
            ShapeKind::Sphere => 0,
            ShapeKind::Capsule => 1,
            ShapeKind::HalfSpace => 2,
        }
    }

    /// The kind of C ABI code `code`, `None` when no kind has it.
    ///
    /// ```
    /// use aiauv_model::geometry::ShapeKind;
    /// for k in ShapeKind::ALL {
    ///     assert_eq!(ShapeKind::from_code(k.code()), Some(k));
    /// }
    /// assert_eq!(ShapeKind::from_code(3), None);
    /// ```
    pub fn from_code(code: u32) -> Option<ShapeKind> {
        ShapeKind::ALL.into_iter().find(|k| k.code() == code)
    }
}

fn unit_or(v: Vector3<f64>, fallback: Vector3<f64>) -> (f64, Vector3<f64>) {
    let n = v.norm();
    if n > 1e-15 { (n, v / n) } else { (n, fallback) }
}

impl Shape {
    /// Which shape this is.
    pub fn kind(&self) -> ShapeKind {
        match self {
            Shape::Sphere { .. } => ShapeKind::Sphere,
            Shape::Capsule { .. } => ShapeKind::Capsule,
            Shape::HalfSpace { .. } => ShapeKind::HalfSpace,
        }
    }

    /// Clearance between a link core (the segment `a`–`b`, a single point when `a == b`) of
    /// radius `r` and this shape. Only the link's closest point carries the gradient (the
    /// obstacle does not move with the joints).
    pub fn contact(&self, a: &Vector3<f64>, b: &Vector3<f64>, r: f64) -> Contact {
        match *self {
            Shape::Sphere { centre, radius } => {
                let t = closest_on_segment(&centre, a, b);
                let p = a + (b - a) * t;
                let (d, n) = unit_or(p - centre, Vector3::z());
                Contact {
                    clearance: d - r - radius,
                    point: p,
                    normal: n,
                }
            }
            Shape::Capsule {
                a: c0,
                b: c1,
                radius,
            } => {
                let (s, t) = closest_between_segments(a, b, &c0, &c1);
                let p = a + (b - a) * s;
                let q = c0 + (c1 - c0) * t;
                let (d, n) = unit_or(p - q, Vector3::z());
                Contact {
                    clearance: d - r - radius,
                    point: p,
                    normal: n,
                }
            }
            Shape::HalfSpace { point, normal } => {
                let (da, db) = (normal.dot(&(a - point)), normal.dot(&(b - point)));
                let p = if da <= db { *a } else { *b };
                Contact {
                    clearance: da.min(db) - r,
                    point: p,
                    normal,
                }
            }
        }
    }

    /// How the normal of `contact` (this shape's [`Shape::contact`] with the link core `a`–`b`
    /// of radius `r`) turns: about the sphere's centre or the capsule's axis, not at all for a
    /// half-space.
    pub fn turning(
        &self,
        a: &Vector3<f64>,
        b: &Vector3<f64>,
        r: f64,
        contact: &Contact,
    ) -> Turning {
        match *self {
            Shape::HalfSpace { .. } => Turning::Fixed,
            Shape::Sphere { radius, centre } => Turning::About {
                d: (contact.clearance + r + radius).max(1e-12),
                s: closest_on_segment(&centre, a, b),
                free: None,
            },
            Shape::Capsule {
                radius,
                a: c0,
                b: c1,
            } => {
                let (s, t) = closest_between_segments(a, b, &c0, &c1);
                Turning::About {
                    d: (contact.clearance + r + radius).max(1e-12),
                    s,
                    free: (t > 0.0 && t < 1.0).then(|| c0 - c1),
                }
            }
        }
    }

    /// Whether the shape's closest point can slide along it (a capsule's axis): a term the
    /// filter's screen, which bounds the link's sliding alone, does not cover.
    pub fn slides(&self) -> bool {
        matches!(self, Shape::Capsule { .. })
    }

    /// The shape with its points mapped by `point` and its directions (a half-space's normal)
    /// by `direction`: a translation, or a rigid motion.
    ///
    /// ```
    /// use aiauv_model::geometry::Shape;
    /// use nalgebra::Vector3;
    /// let ball = Shape::Sphere { centre: Vector3::new(1.0, 0.0, 0.0), radius: 0.2 };
    /// let moved = ball.moved(|x| x + Vector3::new(0.0, 2.0, 0.0), |n| n);
    /// assert_eq!(moved, Shape::Sphere { centre: Vector3::new(1.0, 2.0, 0.0), radius: 0.2 });
    /// ```
    pub fn moved(
        &self,
        point: impl Fn(Vector3<f64>) -> Vector3<f64>,
        direction: impl Fn(Vector3<f64>) -> Vector3<f64>,
    ) -> Shape {
        match *self {
            Shape::Sphere { centre, radius } => Shape::Sphere {
                centre: point(centre),
                radius,
            },
            Shape::Capsule { a, b, radius } => Shape::Capsule {
                a: point(a),
                b: point(b),
                radius,
            },
            Shape::HalfSpace { point: p, normal } => Shape::HalfSpace {
                point: point(p),
                normal: direction(normal),
            },
        }
    }

    /// Where a sonar sees the shape: a sphere's centre, a capsule's midpoint; `None` for a
    /// half-space (the seabed, a wall), which is not tracked.
    pub fn centre(&self) -> Option<Vector3<f64>> {
        match self {
            Shape::Sphere { centre, .. } => Some(*centre),
            Shape::Capsule { a, b, .. } => Some((a + b) * 0.5),
            Shape::HalfSpace { .. } => None,
        }
    }

    /// The shape translated so that its [`Shape::centre`] is at `centre`, its radius grown by
    /// `grow` (a tracked estimate and its inflation); a shape without a centre is returned as
    /// it is.
    pub fn recentred(&self, centre: Vector3<f64>, grow: f64) -> Shape {
        match *self {
            Shape::Sphere { radius, .. } => Shape::Sphere {
                centre,
                radius: radius + grow,
            },
            Shape::Capsule { a, b, radius } => {
                let d = centre - (a + b) * 0.5;
                Shape::Capsule {
                    a: a + d,
                    b: b + d,
                    radius: radius + grow,
                }
            }
            other @ Shape::HalfSpace { .. } => other,
        }
    }

    /// The point a shape is placed by: a sphere's centre, a capsule's end `a`, a half-space's
    /// `point`.
    pub fn reference_point(&self) -> Vector3<f64> {
        match *self {
            Shape::Sphere { centre, .. } => centre,
            Shape::Capsule { a, .. } => a,
            Shape::HalfSpace { point, .. } => point,
        }
    }

    /// The radius (m); 0 for a half-space.
    pub fn radius(&self) -> f64 {
        match *self {
            Shape::Sphere { radius, .. } | Shape::Capsule { radius, .. } => radius,
            Shape::HalfSpace { .. } => 0.0,
        }
    }

    /// The direction a shape is drawn along: a capsule's `b − a`, a half-space's normal, zero
    /// for a sphere.
    pub fn axis(&self) -> Vector3<f64> {
        match *self {
            Shape::Sphere { .. } => Vector3::zeros(),
            Shape::Capsule { a, b, .. } => b - a,
            Shape::HalfSpace { normal, .. } => normal,
        }
    }

    /// The shape's MJCF geom attributes: placed in the world (`in_world`), or in the frame of a
    /// body at [`Shape::reference_point`] (`pos` then belongs to the body).
    pub fn mjcf_geom(&self, in_world: bool) -> String {
        let pos = if in_world {
            format!("pos=\"{}\" ", v3(&self.reference_point()))
        } else {
            String::new()
        };
        match *self {
            Shape::Sphere { radius, .. } => format!("{pos}type=\"sphere\" size=\"{radius}\""),
            // MuJoCo takes `fromto` or `pos`, not both: in the world, the capsule's ends.
            Shape::Capsule { a, b, radius } if in_world => format!(
                "type=\"capsule\" size=\"{radius}\" fromto=\"{} {}\"",
                v3(&a),
                v3(&b)
            ),
            Shape::Capsule { a, b, radius } => format!(
                "type=\"capsule\" size=\"{radius}\" fromto=\"0 0 0 {}\"",
                v3(&(b - a))
            ),
            Shape::HalfSpace { normal, .. } => {
                format!(
                    "{pos}type=\"plane\" size=\"0 0 1\" zaxis=\"{}\"",
                    v3(&normal)
                )
            }
        }
    }

    /// The shape as two points and a radius ([`ShapeParams`]).
    pub fn params(&self) -> ShapeParams {
        let (a, b, radius) = match *self {
            Shape::Sphere { centre, radius } => (centre, Vector3::zeros(), radius),
            Shape::Capsule { a, b, radius } => (a, b, radius),
            Shape::HalfSpace { point, normal } => (point, normal, 0.0),
        };
        ShapeParams {
            kind: self.kind(),
            a,
            b,
            radius,
        }
    }

    /// The shape of `p` (its points finite, which the caller checks): a radius must be a finite
    /// number ≥ 0 and a half-space's normal not ≈ 0 (it is normalised).
    ///
    /// # Errors
    /// [`BadShape`] naming what is wrong and the value.
    ///
    /// ```
    /// use aiauv_model::geometry::{Shape, ShapeKind, ShapeParams};
    /// use nalgebra::Vector3;
    /// let pipe = Shape::Capsule { a: Vector3::zeros(), b: Vector3::x(), radius: 0.1 };
    /// assert_eq!(Shape::from_params(&pipe.params()), Ok(pipe));
    /// let flat = ShapeParams {
    ///     kind: ShapeKind::HalfSpace,
    ///     a: Vector3::zeros(),
    ///     b: Vector3::zeros(),
    ///     radius: 0.0,
    /// };
    /// assert_eq!(Shape::from_params(&flat).unwrap_err().value, 0.0);
    /// ```
    pub fn from_params(p: &ShapeParams) -> Result<Shape, BadShape> {
        let radius = || {
            if p.radius.is_finite() && p.radius >= 0.0 {
                Ok(p.radius)
            } else {
                Err(BadShape {
                    why: "has a radius that is not a finite number ≥ 0",
                    value: p.radius,
                })
            }
        };
        Ok(match p.kind {
            ShapeKind::Sphere => Shape::Sphere {
                centre: p.a,
                radius: radius()?,
            },
            ShapeKind::Capsule => Shape::Capsule {
                a: p.a,
                b: p.b,
                radius: radius()?,
            },
            ShapeKind::HalfSpace => {
                let nrm = p.b.norm();
                if !(nrm > 1e-12) {
                    return Err(BadShape {
                        why: "is a half-space whose normal b has norm ≈ 0",
                        value: nrm,
                    });
                }
                Shape::HalfSpace {
                    point: p.a,
                    normal: p.b / nrm,
                }
            }
        })
    }
}
