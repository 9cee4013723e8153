//! Scenario files: a TOML document that describes one run completely, every field's meaning,
//! unit and valid values ([`FIELDS`], [`commented`]), and the built-in scenarios ([`BUILTINS`]:
//! the paper's three cases and the worlds beyond them).
//!
//! This crate is the schema alone: what a file may say, read and written back unchanged. Whether
//! the values make a runnable scenario (every field checked at once, with what would be valid)
//! is decided by `aiauv_sim::prepare`, which turns a [`Scenario`] into a run.
//!
//! Matrices are row-major nested arrays. Unknown keys are errors (reported with line and
//! column). Per-joint quantities take a scalar (the same for every joint) or one value per
//! joint. `R1`, `R2` take either a 2×2 matrix `r` (meaning `r ⊗ I_n`: the same coupling of
//! q̃_i and q̇_i for every joint) or the full `2n × 2n` matrix.

use serde::{Deserialize, Serialize};

mod current;
mod error;
mod field_table;
mod filter;
mod goal;
mod hardware;
#[doc(hidden)]
pub mod locate;
mod mpc;
mod perception;
mod potential;
mod presets;
mod reference;
mod simulation;
mod station;
mod task;
mod vehicle;
mod world;

pub use current::{CurrentSpec, GaussMarkovSpec};
pub use error::{FieldProblem, ScenarioError};
pub use filter::{FilterSpec, ObserverSpec, UncertaintySpec};
pub use goal::{GoalSpec, TrajectorySpec};
pub use hardware::{HardwareSpec, VelocitySource};
pub use mpc::MpcSpec;
pub use perception::PerceptionSpec;
pub use potential::PotentialSpec;
pub use presets::{BESIDE_PIPE, BUILTIN, BUILTINS, CASE2_PACE, TIP_DISTANCE};
pub use presets::{
    OCEAN_CONTROLLER_RATE, WorldPreset, ocean_current, ocean_hardware, ocean_perception,
};

pub use field_table::FieldDoc;
pub use reference::{FIELDS, commented, field_doc, reference_markdown};
pub use simulation::{
    ColumnSet, DEFAULT_HELD_TOLERANCE, DEFAULT_MAX_MEMORY_MB, DEFAULT_MAX_OUTPUT_MB,
    DisturbanceMode, HeldIntegratorKind, IntegratorKind, SimulationSpec, XiIntegratorKind,
    is_all_columns,
};
pub use station::{AllocationSpec, StationSpec};
pub use task::TipSpec;
pub use vehicle::{PlantModel, PlantSpec, ThrusterSpec, VehicleSpec};
pub use world::{MotionSpec, ObstacleSpec, ShapeField, ShapeSpec};

/// A scalar for every joint, or one value per joint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum PerJoint {
    /// The same value for every joint.
    Scalar(f64),
    /// One value per joint.
    Vector(Vec<f64>),
}

/// `s I` or a full matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum ScalarOrMatrix {
    /// `s I_{2n}`.
    Scalar(f64),
    /// A `2n × 2n` matrix, row-major.
    Matrix(Vec<Vec<f64>>),
}

/// A complete run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scenario {
    /// Short name.
    pub name: String,
    /// One line on what the run shows.
    #[serde(default)]
    pub description: String,
    /// Geometry of the vehicle.
    pub vehicle: VehicleSpec,
    /// Initial state and setpoint.
    pub goal: GoalSpec,
    /// Barrier functions of the weight Q211 (Sec. III-C).
    pub barriers: BarrierSpec,
    /// Performance weights (Sec. III-C, IV-B).
    pub weights: WeightSpec,
    /// Design constants of the game controller (Sec. II, IV-B).
    pub controller: ControllerSpec,
    /// The dynamic extension ξ(0).
    pub xi: XiSpec,
    /// What the controller drives: the double integrator or the AIAUV (and its estimates).
    #[serde(default)]
    pub plant: PlantSpec,
    /// Obstacles in the world.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSpec>,
    /// The safety filter between u* and the feedback linearisation (none: the paper's loop).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub filter: Option<FilterSpec>,
    /// An artificial potential field added to u* (none: no field).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub potential: Option<PotentialSpec>,
    /// A model-predictive controller with obstacle constraints modifying u* (none: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpc: Option<MpcSpec>,
    /// Station-keeping of the base through the thrusters (none: the base floats, the thrust is
    /// `plant.thrust`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub station: Option<StationSpec>,
    /// A tip task generating the joint reference (none: `goal`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tip: Option<TipSpec>,
    /// An ocean current (none: still water).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current: Option<CurrentSpec>,
    /// Sensors and actuators of a sampled-data run (none: exact, instantaneous measurements
    /// and commands).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hardware: Option<HardwareSpec>,
    /// Obstacles detected and tracked in a sampled-data run (none: their true states are
    /// handed to the controller).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub perception: Option<PerceptionSpec>,
    /// Integration and output settings.
    pub simulation: SimulationSpec,
}

/// Barrier functions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BarrierSpec {
    /// Link pairs of the collision function (50), 1-based link numbers.
    pub collision_pairs: Vec<[usize; 2]>,
    /// Poles `q_lim,i` of the joint-limit function (47) (rad).
    pub q_lim: PerJoint,
    /// Physical joint limits (rad): used by the ξ(0) search and reported by a run.
    pub physical_limit: PerJoint,
    /// Link shape of every barrier: `sphere` (the paper's, radius half the link length) or
    /// `capsule` (the link's cylinder, less conservative).
    #[serde(default = "default_link_shape")]
    pub link_shape: LinkShapeSpec,
    /// Links checked against obstacles, 1-based (default: every link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_links: Option<Vec<usize>>,
}

/// How the barriers approximate a link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LinkShapeSpec {
    /// The paper's sphere about the link centre, radius half the link length.
    Sphere,
    /// The link's cylinder with rounded ends.
    Capsule,
}

impl From<LinkShapeSpec> for aiauv_model::LinkShape {
    fn from(s: LinkShapeSpec) -> Self {
        match s {
            LinkShapeSpec::Sphere => Self::Sphere,
            LinkShapeSpec::Capsule => Self::Capsule,
        }
    }
}

pub(crate) fn default_link_shape() -> LinkShapeSpec {
    LinkShapeSpec::Sphere
}

/// Performance weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WeightSpec {
    /// `Q1` (constant): a scalar `s` (meaning `s I_{2n}`) or a `2n × 2n` matrix with diagonal blocks.
    pub q1: ScalarOrMatrix,
    /// `α_i` of (46).
    pub alpha: PerJoint,
    /// `β^l_i` of (46).
    pub beta_l: PerJoint,
    /// `β^c_i` of (46).
    pub beta_c: PerJoint,
    /// `β^o_i` of the obstacle barrier (the extension of (46) to obstacles).
    #[serde(default = "default_beta_o")]
    pub beta_o: PerJoint,
    /// Diagonal of the constant `Q212`.
    #[serde(default = "zero")]
    pub q212: PerJoint,
    /// Diagonal of the constant `Q222`.
    pub q222: PerJoint,
}

pub(crate) fn default_beta_o() -> PerJoint {
    PerJoint::Scalar(0.01)
}

pub(crate) fn zero() -> PerJoint {
    PerJoint::Scalar(0.0)
}

/// Design constants.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// Attenuation level γ > 2/√3.
    pub gamma: f64,
    /// `b1` of Lemma 1.
    pub b1: f64,
    /// `b2` of Lemma 1.
    pub b2: f64,
    /// Gain κ of (11).
    pub kappa: f64,
    /// `R1`: 2×2 (⊗ I_n) or 2n×2n, row-major.
    pub r1: Vec<Vec<f64>>,
    /// `R2`: 2×2 (⊗ I_n) or 2n×2n, row-major.
    pub r2: Vec<Vec<f64>>,
}

/// ξ(0): fixed, or searched for from a start point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct XiSpec {
    /// ξ(0) used as given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub initial: Option<Vec<f64>>,
    /// ξ_0 of the search for the nearest admissible ξ(0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub search_from: Option<Vec<f64>>,
    /// Maximum number of objective evaluations of the search.
    #[serde(default = "default_search_evals")]
    pub search_max_evaluations: usize,
    /// Wall-clock budget (s) of the search: past it, the search stops and reports its best
    /// attempt.
    #[serde(
        default = "default_search_seconds",
        skip_serializing_if = "is_default_search_seconds"
    )]
    pub search_max_seconds: f64,
    /// Horizon (s) of the predicted run the search constrains (none: constraints at t = 0 only,
    /// as in the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predict_horizon: Option<f64>,
    /// Clearance (m) every collision pair and every link–obstacle pair with a barrier must keep
    /// over the predicted run (joints must stay within their physical limits).
    #[serde(default = "default_predict_clearance")]
    pub predict_clearance: f64,
    /// Largest joint torque (N·m) the predicted run may ask for (AIAUV plant only; none: no
    /// limit).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub predict_max_torque: Option<f64>,
}

pub(crate) fn default_predict_clearance() -> f64 {
    0.02
}

pub(crate) fn default_search_evals() -> usize {
    500
}

/// Default of [`XiSpec::search_max_seconds`].
pub const DEFAULT_SEARCH_SECONDS: f64 = 600.0;

pub(crate) fn default_search_seconds() -> f64 {
    DEFAULT_SEARCH_SECONDS
}

fn is_default_search_seconds(v: &f64) -> bool {
    *v == DEFAULT_SEARCH_SECONDS
}

impl Scenario {
    /// Parses a TOML scenario.
    ///
    /// # Errors
    /// [`crate::ScenarioError::Parse`] with the parser's message (line, column, and what was expected).
    pub fn from_toml(text: &str) -> Result<Self, crate::ScenarioError> {
        toml::from_str(text).map_err(|e| {
            let field = locate::field_at(text, &e).map_or(String::new(), |f| format!("`{f}`: "));
            crate::ScenarioError::Parse(format!("{field}{e}"))
        })
    }

    /// The complete TOML of the scenario ([`Scenario::from_toml`] reads it back unchanged).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }
}
