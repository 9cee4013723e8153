//! Description of an articulated underwater vehicle: links, hydrodynamic coefficients,
//! thrusters (Sec. III-A, IV-A, Table I; MODEL.md).

use crate::{
    JointAxis, ModelError, PAPER_JOINT_AXES, PAPER_LINK_LENGTHS, PAPER_LINK_MASSES,
    PAPER_LINK_RADIUS,
};
use nalgebra::Vector3;

/// One link: a cylinder along its x axis, frame at its back end.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Length `L` (m).
    pub length: f64,
    /// Radius `r` (m).
    pub radius: f64,
    /// Dry mass (kg).
    pub mass: f64,
    /// Displaced volume (m³); buoyancy is `ρ V g`.
    pub volume: f64,
    /// Centre of gravity in the link frame (m).
    pub cg: Vector3<f64>,
    /// Centre of buoyancy in the link frame (m).
    pub cb: Vector3<f64>,
}

/// Hydrodynamic coefficients (MODEL.md), common to all links.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(deny_unknown_fields)
)]
pub struct Hydro {
    /// Water density ρ (kg/m³).
    pub rho: f64,
    /// Gravity (m/s²), acting along -z of the inertial frame.
    pub gravity: f64,
    /// Transverse added-mass coefficient `C_a`.
    pub ca: f64,
    /// Axial added-mass ratio α.
    pub alpha: f64,
    /// Axial quadratic drag `C_d1`.
    pub cd1: f64,
    /// Roll quadratic drag `C_d4`.
    pub cd4: f64,
    /// Cross-flow quadratic drag `C_dC`.
    pub cdc: f64,
    /// Linear drag `C_dL`.
    pub cdl: f64,
    /// Axial factor β of the linear drag.
    pub beta: f64,
    /// Roll factor γ of the linear drag.
    pub gamma: f64,
    /// Reference speed of the linear drag (m/s).
    pub v_ref: f64,
}

impl Default for Hydro {
    /// MODEL.md's values.
    fn default() -> Self {
        Self {
            rho: 1000.0,
            gravity: 9.81,
            ca: 1.0,
            alpha: 0.2,
            cd1: 0.2,
            cd4: 0.1,
            cdc: 0.5,
            cdl: 0.1,
            beta: 0.1,
            gamma: 0.1,
            v_ref: 1.0,
        }
    }
}

/// A thruster on a link.
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    /// Parent link (0-based).
    pub link: usize,
    /// Position in the parent link's frame (m).
    pub position: Vector3<f64>,
    /// Unit direction of positive thrust in the parent link's frame.
    pub direction: Vector3<f64>,
    /// Largest thrust (N).
    pub max_force: f64,
}

/// Which parts of the hydrodynamic model are on (for checks against rigid-body tools and for
/// the conservation laws).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Effects {
    /// Added mass inside M (and hence in C).
    pub added_mass: bool,
    /// Drag D.
    pub drag: bool,
    /// Gravity and buoyancy g.
    pub restoring: bool,
}

impl Effects {
    /// Everything on.
    pub const ALL: Self = Self {
        added_mass: true,
        drag: true,
        restoring: true,
    };
    /// Rigid bodies in vacuum without gravity (what Pinocchio computes with zero gravity).
    pub const RIGID: Self = Self {
        added_mass: false,
        drag: false,
        restoring: false,
    };
}

/// An articulated vehicle: `links.len()` links, joint `i` between links `i` and `i + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// The links, base (link 1) first.
    pub links: Vec<Link>,
    /// Joint axes.
    pub axes: Vec<JointAxis>,
    /// Hydrodynamic coefficients.
    pub hydro: Hydro,
    /// Thrusters.
    pub thrusters: Vec<Thruster>,
    /// Which effects are on.
    pub effects: Effects,
}

fn positive(field: String, v: f64) -> Result<(), ModelError> {
    if v > 0.0 && v.is_finite() {
        Ok(())
    } else {
        Err(ModelError::NotPositive { field, value: v })
    }
}

impl Vehicle {
    /// Checks the description.
    ///
    /// # Errors
    /// [`ModelError`] naming the field: fewer than 2 links, wrong number of axes, non-positive
    /// length, radius, mass or volume, thruster on a missing link, non-unit thruster direction.
    pub fn validate(&self) -> Result<(), ModelError> {
        if self.links.len() < 2 {
            return Err(ModelError::TooFewLinks {
                found: self.links.len(),
            });
        }
        if self.axes.len() + 1 != self.links.len() {
            return Err(ModelError::WrongLength {
                field: "vehicle.joint_axes".into(),
                expected: self.links.len() - 1,
                found: self.axes.len(),
            });
        }
        for (i, l) in self.links.iter().enumerate() {
            positive(format!("vehicle.link_lengths[{i}]"), l.length)?;
            positive(format!("vehicle.link_radius[{i}]"), l.radius)?;
            positive(format!("vehicle.link_masses[{i}]"), l.mass)?;
            positive(format!("vehicle.link_volumes[{i}]"), l.volume)?;
            for (name, v) in [("cg", &l.cg), ("cb", &l.cb)] {
                if v.iter().any(|x| !x.is_finite()) {
                    return Err(ModelError::NotPositive {
                        field: format!("vehicle.{name}[{i}] (must be finite)"),
                        value: f64::NAN,
                    });
                }
            }
        }
        let h = &self.hydro;
        for (name, v) in [("rho", h.rho), ("gravity", h.gravity)] {
            positive(format!("vehicle.hydro.{name}"), v)?;
        }
        for (name, v) in [
            ("ca", h.ca),
            ("alpha", h.alpha),
            ("cd1", h.cd1),
            ("cd4", h.cd4),
            ("cdc", h.cdc),
            ("cdl", h.cdl),
            ("beta", h.beta),
            ("gamma", h.gamma),
            ("v_ref", h.v_ref),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(ModelError::Negative {
                    field: format!("vehicle.hydro.{name}"),
                    value: v,
                });
            }
        }
        for (k, t) in self.thrusters.iter().enumerate() {
            if t.link >= self.links.len() {
                return Err(ModelError::BadThruster {
                    index: k,
                    message: format!(
                        "is on link {}, but the vehicle has links 1..={}",
                        // 1-based; a link 0 arrives here as usize::MAX.
                        t.link.wrapping_add(1),
                        self.links.len()
                    ),
                });
            }
            if !((t.direction.norm() - 1.0).abs() < 1e-9) {
                return Err(ModelError::BadThruster {
                    index: k,
                    message: format!(
                        "direction {:?} is not a unit vector (norm {})",
                        t.direction.as_slice(),
                        t.direction.norm()
                    ),
                });
            }
            positive(format!("vehicle.thrusters[{k}].max_force"), t.max_force)?;
        }
        Ok(())
    }

    /// Number of joints.
    pub fn joints(&self) -> usize {
        self.axes.len()
    }

    /// Degrees of freedom `6 + n`.
    pub fn dof(&self) -> usize {
        6 + self.axes.len()
    }

    /// The kinematic chain (lengths and axes) of the vehicle.
    pub fn chain(&self) -> crate::Chain {
        crate::Chain::new(
            self.links.iter().map(|l| l.length).collect(),
            self.axes.clone(),
        )
        .expect("validated vehicle")
    }

    /// The paper's 9-link vehicle (Table I, Sec. IV-A), neutrally buoyant, with the centre of
    /// gravity `z_g` below the centre of buoyancy (MODEL.md: default `z_g = -r/2`).
    pub fn paper(z_g: f64) -> Self {
        let r = PAPER_LINK_RADIUS;
        let h = Hydro::default();
        let links = PAPER_LINK_LENGTHS
            .iter()
            .zip(PAPER_LINK_MASSES)
            .map(|(&l, m)| Link {
                length: l,
                radius: r,
                mass: m,
                volume: m / h.rho,
                cg: Vector3::new(0.5 * l, 0.0, z_g),
                cb: Vector3::new(0.5 * l, 0.0, 0.0),
            })
            .collect();
        let t = |link: usize, x: f64, y: f64, d: Vector3<f64>| Thruster {
            link: link - 1,
            position: Vector3::new(x, y, 0.0),
            direction: d,
            max_force: 50.0,
        };
        let (ex, ey, ez) = (Vector3::x(), Vector3::y(), Vector3::z());
        Self {
            links,
            axes: PAPER_JOINT_AXES.to_vec(),
            hydro: h,
            thrusters: vec![
                t(3, 0.237, 0.0, ez),
                t(3, 0.347, 0.0, ey),
                t(5, 0.278, -0.1, ex),
                t(5, 0.278, 0.1, ex),
                t(5, 0.488, 0.0, ez),
                t(7, 0.237, 0.0, ey),
                t(7, 0.347, 0.0, ez),
            ],
            effects: Effects::ALL,
        }
    }
}
