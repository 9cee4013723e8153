//! The vehicle and the plant in scenario files.

use super::PerJoint;
use serde::{Deserialize, Serialize};

/// The system under control.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantModel {
    /// The double integrator (13) directly (Sec. II).
    DoubleIntegrator,
    /// The AIAUV of Sec. III-A through the feedback linearisation (41).
    Aiauv,
}

/// The plant and the controller's knowledge of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlantSpec {
    /// `double-integrator` or `aiauv`.
    pub model: PlantModel,
    /// `M̂ = s M` in the feedback linearisation (`Ĉ` is computed from `M̂`).
    pub inertia_estimate: f64,
    /// `D̂ = s D` in the feedback linearisation.
    pub drag_estimate: f64,
    /// Constant thruster forces (N), one per thruster; empty for none (the paper's runs).
    #[serde(default)]
    pub thrust: Vec<f64>,
    /// Joint torque limits (N·m): one for every joint or one per joint; the plant saturates the
    /// commanded torques at ±limit (AIAUV plant only; none: no limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_limit: Option<PerJoint>,
}

impl Default for PlantSpec {
    fn default() -> Self {
        Self {
            model: PlantModel::DoubleIntegrator,
            inertia_estimate: 1.0,
            drag_estimate: 1.0,
            thrust: Vec::new(),
            torque_limit: None,
        }
    }
}

/// The vehicle: geometry, masses, hydrodynamics, thrusters (Sec. III-A, Table I, MODEL.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleSpec {
    /// Link lengths (m), from the base (link 1) on.
    pub link_lengths: Vec<f64>,
    /// Axis of each joint, `"y"` or `"z"`, in the frame of the link before it.
    pub joint_axes: Vec<String>,
    /// Link radius (m): one for all links, or one per link.
    pub link_radius: PerJoint,
    /// Dry mass of each link (kg).
    pub link_masses: Vec<f64>,
    /// Displaced volume of each link (m³); default `mass / ρ` (neutral buoyancy).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub link_volumes: Option<Vec<f64>>,
    /// Height of the centre of gravity relative to the centre of buoyancy (on the link axis), m, one
    /// or per link. The paper does not say; `-r/2` (the default) gives a pendulum restoring moment.
    pub cg_z: PerJoint,
    /// Hydrodynamic coefficients.
    pub hydro: aiauv_model::Hydro,
    /// Thrusters.
    #[serde(default)]
    pub thrusters: Vec<ThrusterSpec>,
}

/// A thruster.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThrusterSpec {
    /// Parent link, 1-based.
    pub link: usize,
    /// Position in the parent link's frame, from its back end (m).
    pub position: [f64; 3],
    /// Unit direction of positive thrust in the parent link's frame.
    pub direction: [f64; 3],
    /// Largest thrust (N).
    pub max_force: f64,
}

impl VehicleSpec {
    /// The paper's vehicle (Table I, Sec. IV-A, MODEL.md), centre of gravity `z_g` on each link.
    pub fn paper(z_g: f64) -> Self {
        let v = aiauv_model::Vehicle::paper(z_g);
        Self {
            link_lengths: aiauv_model::PAPER_LINK_LENGTHS.to_vec(),
            joint_axes: aiauv_model::PAPER_JOINT_AXES
                .iter()
                .map(|a| a.name().to_string())
                .collect(),
            link_radius: PerJoint::Scalar(aiauv_model::PAPER_LINK_RADIUS),
            link_masses: aiauv_model::PAPER_LINK_MASSES.to_vec(),
            link_volumes: None,
            cg_z: PerJoint::Scalar(z_g),
            hydro: v.hydro,
            thrusters: v
                .thrusters
                .iter()
                .map(|t| ThrusterSpec {
                    link: t.link + 1,
                    position: [t.position.x, t.position.y, t.position.z],
                    direction: [t.direction.x, t.direction.y, t.direction.z],
                    max_force: t.max_force,
                })
                .collect(),
        }
    }
}
