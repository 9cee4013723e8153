//! Scenario files: a TOML document that describes one run completely.
//!
//! Matrices are row-major nested arrays. Unknown keys are errors (reported with line and
//! column). Per-joint quantities take a scalar (the same for every joint) or one value per
//! joint. `R1`, `R2` take either a 2×2 matrix `r` (meaning `r ⊗ I_n`: the same coupling of
//! q̃_i and q̇_i for every joint) or the full `2n × 2n` matrix.

use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_4, FRAC_PI_6, PI};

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
    /// Integration and output settings.
    pub simulation: SimulationSpec,
}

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
}

impl Default for PlantSpec {
    fn default() -> Self {
        Self {
            model: PlantModel::DoubleIntegrator,
            inertia_estimate: 1.0,
            drag_estimate: 1.0,
            thrust: Vec::new(),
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

/// Initial state and setpoint (absolute joint angles, rad).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalSpec {
    /// `q(0)`.
    pub q_initial: Vec<f64>,
    /// `q̇(0)`.
    pub qdot_initial: PerJoint,
    /// `q_d`.
    pub q_desired: Vec<f64>,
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
    /// Link shape for the obstacle barrier: `sphere` (the paper's, radius half the link length) or
    /// `capsule` (the link's cylinder, less conservative).
    #[serde(default = "default_link_shape")]
    pub link_shape: String,
    /// Links checked against obstacles, 1-based (default: every link).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_links: Option<Vec<usize>>,
}

fn default_link_shape() -> String {
    "sphere".into()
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

fn default_beta_o() -> PerJoint {
    PerJoint::Scalar(0.01)
}

fn zero() -> PerJoint {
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

fn default_predict_clearance() -> f64 {
    0.02
}

fn default_search_evals() -> usize {
    500
}

/// Integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IntegratorKind {
    /// Adaptive Dormand–Prince 5(4).
    Dopri5,
    /// Fixed-step classical Runge–Kutta.
    Rk4,
}

/// Disturbance injected into the double integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DisturbanceMode {
    /// `w = w*` of eq. (12) (the paper's case 1).
    WorstCase,
    /// `w = 0`.
    None,
}

/// Integration and output settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Final time (s).
    pub t_end: f64,
    /// Output sample interval (s).
    pub dt_out: f64,
    /// `dopri5` (adaptive) or `rk4` (fixed step).
    pub integrator: IntegratorKind,
    /// Relative tolerance (dopri5).
    pub rtol: f64,
    /// Absolute tolerance (dopri5).
    pub atol: f64,
    /// Step (s) of rk4.
    pub rk4_step: f64,
    /// Maximum number of accepted steps.
    pub max_steps: usize,
    /// A run stops as diverged when any state component exceeds this in magnitude.
    pub divergence_limit: f64,
    /// Injected disturbance.
    pub disturbance: DisturbanceMode,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            t_end: 30.0,
            dt_out: 0.01,
            integrator: IntegratorKind::Dopri5,
            rtol: 1e-9,
            atol: 1e-9,
            rk4_step: 1e-3,
            max_steps: 1_000_000,
            divergence_limit: 1e4,
            disturbance: DisturbanceMode::WorstCase,
        }
    }
}

/// Names of the built-in scenarios.
pub const BUILTIN: [&str; 6] = [
    "paper-case1",
    "paper-case1-plant",
    "paper-case2",
    "paper-case3",
    "obstacle-pipe",
    "obstacle-moving-ball",
];

impl Scenario {
    /// The paper's case 1 (Sec. IV-B): double integrator with `w = w*` injected, exact
    /// feedback linearisation, ξ(0) searched from the paper's ξ_0.
    ///
    /// Readings (see CONTROLLER.md §4): `R2 = [[1.2, -1], [-1, 1.2]] ⊗ I_8`; the two entries of ξ_0
    /// the OCR lost are restored from the symmetry of joints 3 and 5.
    pub fn paper_case1() -> Self {
        let q0 = vec![
            FRAC_PI_4, FRAC_PI_6, FRAC_PI_2, FRAC_PI_6, FRAC_PI_2, FRAC_PI_6, FRAC_PI_4, FRAC_PI_6,
        ];
        let qd = vec![
            FRAC_PI_4, -FRAC_PI_6, FRAC_PI_2, -FRAC_PI_6, FRAC_PI_2, -FRAC_PI_6, FRAC_PI_4,
            -FRAC_PI_6,
        ];
        let xi0 = vec![
            -FRAC_PI_2, FRAC_PI_3, -PI, FRAC_PI_3, -PI, FRAC_PI_3, -FRAC_PI_2, FRAC_PI_3, -10.0,
            0.0, -10.0, 0.0, -10.0, 0.0, -10.0, 0.0,
        ];
        Self {
            name: "paper-case1".into(),
            description:
                "Paper case 1: double integrator, worst-case disturbance w = w*, exact feedback \
                          linearisation (Sec. IV-B, Fig. 2)"
                    .into(),
            vehicle: VehicleSpec::paper(-0.5 * aiauv_model::PAPER_LINK_RADIUS),
            goal: GoalSpec {
                q_initial: q0,
                qdot_initial: PerJoint::Scalar(0.0),
                q_desired: qd,
            },
            barriers: BarrierSpec {
                collision_pairs: aiauv_model::SelfCollision::PAPER_PAIRS
                    .iter()
                    .map(|&(i, j)| [i, j])
                    .collect(),
                q_lim: PerJoint::Scalar(FRAC_PI_2 + 0.1),
                physical_limit: PerJoint::Scalar(FRAC_PI_2),
                link_shape: default_link_shape(),
                obstacle_links: None,
            },
            weights: WeightSpec {
                q1: ScalarOrMatrix::Scalar(1.0),
                alpha: PerJoint::Scalar(0.5),
                beta_l: PerJoint::Scalar(0.1),
                beta_c: PerJoint::Scalar(0.01),
                beta_o: default_beta_o(),
                q212: PerJoint::Scalar(0.0),
                q222: PerJoint::Scalar(0.5),
            },
            controller: ControllerSpec {
                gamma: 1.2,
                b1: 4.5,
                b2: 1.5,
                kappa: 1.0,
                r1: vec![vec![1.1, -1.0], vec![-1.0, 1.1]],
                r2: vec![vec![1.2, -1.0], vec![-1.0, 1.2]],
            },
            xi: XiSpec {
                initial: None,
                search_from: Some(xi0),
                search_max_evaluations: default_search_evals(),
                predict_horizon: None,
                predict_clearance: default_predict_clearance(),
                predict_max_torque: None,
            },
            plant: PlantSpec::default(),
            obstacles: Vec::new(),
            simulation: SimulationSpec::default(),
        }
    }

    /// The paper's case 1 on the full AIAUV plant: exact feedback linearisation, `w = w*` injected
    /// into the virtual input. Must reproduce [`Scenario::paper_case1`]'s joint trajectories.
    pub fn paper_case1_plant() -> Self {
        let mut s = Self::paper_case1();
        s.name = "paper-case1-plant".into();
        s.description = "Paper case 1 on the AIAUV: exact feedback linearisation (41), w = w* injected (Fig. 2)".into();
        s.plant = PlantSpec {
            model: PlantModel::Aiauv,
            ..PlantSpec::default()
        };
        s
    }

    /// The paper's case 2 (Sec. IV-B, Fig. 3): `M̂ = 0.5 M`, `Ĉ = 0.5 C`, `D̂ = 0.5 D`, no injected w.
    pub fn paper_case2() -> Self {
        let mut s = Self::paper_case1();
        s.name = "paper-case2".into();
        s.description =
            "Paper case 2 on the AIAUV: estimates M^ = 0.5 M, C^ = 0.5 C, D^ = 0.5 D (Fig. 3)"
                .into();
        s.plant = PlantSpec {
            model: PlantModel::Aiauv,
            inertia_estimate: 0.5,
            drag_estimate: 0.5,
            thrust: Vec::new(),
        };
        s.simulation.disturbance = DisturbanceMode::None;
        s
    }

    /// The paper's case 3 (Sec. IV-B, Fig. 4): as case 2 with `Q1 = 10 I`.
    pub fn paper_case3() -> Self {
        let mut s = Self::paper_case2();
        s.name = "paper-case3".into();
        s.description = "Paper case 3 on the AIAUV: as case 2 with Q1 = 10 I (Fig. 4)".into();
        s.weights.q1 = ScalarOrMatrix::Scalar(10.0);
        s
    }

    /// The setting of the obstacle scenarios: case 2 (the AIAUV with `M̂ = 0.5 M`, `D̂ = 0.5 D`),
    /// capsule links, 15 s, and ξ(0) searched from the paper's ξ_0 under the constraint that the
    /// predicted run keeps every barrier (links, limits, obstacles) at 0.02 m.
    fn obstacle_setting(name: &str, description: &str, obstacle: ObstacleSpec) -> Self {
        let mut s = Self::paper_case2();
        s.name = name.into();
        s.description = description.into();
        s.barriers.link_shape = "capsule".into();
        s.simulation.t_end = 15.0;
        s.simulation.rtol = 1e-7;
        s.simulation.atol = 1e-7;
        s.xi.predict_horizon = Some(15.0);
        s.xi.predict_clearance = 0.02;
        s.xi.search_max_evaluations = 200;
        s.obstacles = vec![obstacle];
        s
    }

    /// A static pipe under the robot, across the path link 7 sweeps through: without a
    /// trajectory-constrained ξ(0) (and in the baseline) link 7 hits it at 5.8 s.
    pub fn obstacle_pipe() -> Self {
        Self::obstacle_setting(
            "obstacle-pipe",
            "Case 2 with a static pipe across link 7's sweep; xi(0) searched on the predicted run",
            ObstacleSpec {
                weight: 1.0,
                name: "pipe".into(),
                shape: ShapeSpec::Capsule {
                    a: [0.24, -0.06, -0.3],
                    b: [0.24, 0.54, -0.3],
                    radius: 0.04,
                },
                motion: MotionSpec::Static,
            },
        )
    }

    /// A ball rising through the workspace at 0.2 m/s during the manoeuvre: without a
    /// trajectory-constrained ξ(0) (and in the baseline) link 7 hits it at 4.5 s.
    pub fn obstacle_moving_ball() -> Self {
        Self::obstacle_setting(
            "obstacle-moving-ball",
            "Case 2 with a ball rising through the workspace at 0.2 m/s; xi(0) searched on the predicted run",
            ObstacleSpec {
                weight: 1.0,
                name: "ball".into(),
                shape: ShapeSpec::Sphere {
                    centre: [0.24, 0.84, -1.2],
                    radius: 0.06,
                },
                motion: MotionSpec::ConstantVelocity {
                    velocity: [0.0, 0.0, 0.2],
                },
            },
        )
    }

    /// A built-in scenario by name.
    pub fn builtin(name: &str) -> Option<Self> {
        match name {
            "paper-case1" => Some(Self::paper_case1()),
            "paper-case1-plant" => Some(Self::paper_case1_plant()),
            "paper-case2" => Some(Self::paper_case2()),
            "paper-case3" => Some(Self::paper_case3()),
            "obstacle-pipe" => Some(Self::obstacle_pipe()),
            "obstacle-moving-ball" => Some(Self::obstacle_moving_ball()),
            _ => None,
        }
    }

    /// The same scenario with every barrier weight switched off (`β^l = β^c = β^o = 0`): the
    /// baseline that shows what the barriers prevent.
    pub fn baseline(&self) -> Self {
        let mut s = self.clone();
        s.name = format!("{}-baseline", self.name);
        s.description = format!("{} — baseline without barrier weights", self.description);
        s.weights.beta_l = PerJoint::Scalar(0.0);
        s.weights.beta_c = PerJoint::Scalar(0.0);
        s.weights.beta_o = PerJoint::Scalar(0.0);
        s
    }

    /// Parses a TOML scenario.
    ///
    /// # Errors
    /// [`crate::ScenarioError::Parse`] with the parser's message (line, column, and what was expected).
    pub fn from_toml(text: &str) -> Result<Self, crate::ScenarioError> {
        toml::from_str(text).map_err(|e| crate::ScenarioError::Parse(e.to_string()))
    }

    /// The complete TOML of the scenario ([`Scenario::from_toml`] reads it back unchanged).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a scenario always serialises")
    }
}
