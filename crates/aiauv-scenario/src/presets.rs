//! The built-in scenarios: the paper's three cases (and case 1 on the AIAUV), the obstacle
//! scenes, and a tracking run; one table ([`BUILTINS`]).

use crate::*;
use aiauv_control::fixtures as P;

mod intervention;
mod ocean;
pub use intervention::{BESIDE_PIPE, CASE2_PACE, TIP_DISTANCE};
pub use ocean::{
    OCEAN_CONTROLLER_RATE, WorldPreset, ocean_current, ocean_hardware, ocean_perception,
};

/// A built-in: its name and its constructor.
pub type Builtin = (&'static str, fn() -> Scenario);

/// The built-in scenarios: the one table the CLI, the tests and the benches use.
pub const BUILTINS: [Builtin; 11] = [
    ("paper-case1", Scenario::paper_case1),
    ("paper-case1-plant", Scenario::paper_case1_plant),
    ("paper-case2", Scenario::paper_case2),
    ("paper-case3", Scenario::paper_case3),
    ("obstacle-pipe", Scenario::obstacle_pipe),
    ("obstacle-moving-ball", Scenario::obstacle_moving_ball),
    ("obstacle-pipe-filter", Scenario::obstacle_pipe_filter),
    (
        "obstacle-moving-ball-filter",
        Scenario::obstacle_moving_ball_filter,
    ),
    ("tracking-sinusoid", Scenario::tracking_sinusoid),
    ("paper-case2-station", Scenario::paper_case2_station),
    ("tip-beside-pipe", Scenario::tip_beside_pipe),
];

/// Names of the built-in scenarios.
pub const BUILTIN: [&str; BUILTINS.len()] = {
    let mut names = [""; BUILTINS.len()];
    let mut k = 0;
    while k < BUILTINS.len() {
        names[k] = BUILTINS[k].0;
        k += 1;
    }
    names
};

impl Scenario {
    /// The paper's case 1 (Sec. IV-B): double integrator with `w = w*` injected, exact
    /// feedback linearisation, ξ(0) searched from the paper's ξ_0.
    ///
    /// The parameters are those of [`aiauv_control::fixtures`] (with its readings of the OCR).
    pub fn paper_case1() -> Self {
        Self {
            name: "paper-case1".into(),
            description:
                "Paper case 1: double integrator, worst-case disturbance w = w*, exact feedback \
                          linearisation (Sec. IV-B, Fig. 2)"
                    .into(),
            vehicle: VehicleSpec::paper(-0.5 * aiauv_model::PAPER_LINK_RADIUS),
            goal: GoalSpec {
                q_initial: P::Q_INITIAL.to_vec(),
                qdot_initial: PerJoint::Scalar(0.0),
                q_desired: P::Q_DESIRED.to_vec(),
                trajectory: None,
            },
            barriers: BarrierSpec {
                collision_pairs: aiauv_model::SelfCollision::PAPER_PAIRS
                    .iter()
                    .map(|&(i, j)| [i, j])
                    .collect(),
                q_lim: PerJoint::Scalar(P::Q_LIM),
                physical_limit: PerJoint::Scalar(P::PHYSICAL_LIMIT),
                link_shape: default_link_shape(),
                obstacle_links: None,
            },
            weights: WeightSpec {
                q1: ScalarOrMatrix::Scalar(1.0),
                alpha: PerJoint::Scalar(P::ALPHA),
                beta_l: PerJoint::Scalar(P::BETA_L),
                beta_c: PerJoint::Scalar(P::BETA_C),
                beta_o: default_beta_o(),
                q212: PerJoint::Scalar(0.0),
                q222: PerJoint::Scalar(P::Q222),
            },
            controller: ControllerSpec {
                gamma: P::GAMMA,
                b1: P::B1,
                b2: P::B2,
                kappa: P::KAPPA,
                r1: P::R1.iter().map(|r| r.to_vec()).collect(),
                r2: P::R2.iter().map(|r| r.to_vec()).collect(),
            },
            xi: XiSpec {
                initial: None,
                search_from: Some(P::XI_0.to_vec()),
                search_max_evaluations: default_search_evals(),
                search_max_seconds: crate::DEFAULT_SEARCH_SECONDS,
                predict_horizon: None,
                predict_clearance: default_predict_clearance(),
                predict_max_torque: None,
            },
            plant: PlantSpec::default(),
            obstacles: Vec::new(),
            filter: None,
            potential: None,
            mpc: None,
            station: None,
            tip: None,
            current: None,
            hardware: None,
            perception: None,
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
            torque_limit: None,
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
        s.barriers.link_shape = LinkShapeSpec::Capsule;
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

    /// Tracking (the paper's future work): the AIAUV with exact estimates (M̂ = M, D̂ = D, no
    /// injected disturbance) following a smooth periodic joint path (amplitudes 0.15 rad, period
    /// 10 s) about an open configuration (the paper's q(0) with joints 3 and 5 at 1.2 rad, off
    /// their limits), from 0.2 rad off the path on joints 1, 2, 7 and 8; ξ(0) searched from 0.
    /// Tracking error against time in the figures; it converges to zero.
    ///
    /// (Paths about the paper's goal q_d bring links 1 and 9 into contact: that goal is a tight
    /// configuration, 0.047 m apart at rest.)
    pub fn tracking_sinusoid() -> Self {
        let mut s = Self::paper_case1_plant();
        s.name = "tracking-sinusoid".into();
        s.description = "Tracking: the AIAUV (exact estimates) following a smooth periodic joint path (10 s period) about an open configuration".into();
        s.simulation.disturbance = DisturbanceMode::None;
        let mut centre = P::Q_INITIAL.to_vec();
        centre[2] = 1.2;
        centre[4] = 1.2;
        let mut start = centre.clone();
        for (i, d) in [(0, 0.2), (1, -0.2), (6, -0.2), (7, 0.2)] {
            start[i] += d;
        }
        s.goal.q_initial = start;
        s.goal.q_desired = centre;
        s.goal.trajectory = Some(TrajectorySpec::Sinusoid {
            amplitude: PerJoint::Vector(vec![0.15, 0.15, 0.0, 0.15, 0.0, 0.15, 0.15, 0.15]),
            period: 10.0,
            phase: PerJoint::Scalar(0.0),
        });
        s.xi.search_from = Some(vec![0.0; 16]);
        s
    }

    /// An obstacle scenario avoided online: the safety filter instead of the predicted-run search
    /// (ξ(0) searched at t = 0 only, from the paper's ξ_0), joint torques limited to 150 N·m,
    /// 20 s.
    fn with_filter(mut s: Self) -> Self {
        s.name = format!("{}-filter", s.name);
        s.description = format!(
            "{}; online: safety filter, torques within 150 N·m, xi(0) from the t = 0 search",
            s.description.split(';').next().unwrap_or_default()
        );
        s.xi.predict_horizon = None;
        s.plant.torque_limit = Some(PerJoint::Scalar(150.0));
        s.filter = Some(FilterSpec::default());
        s.simulation.t_end = 20.0;
        s
    }

    /// [`Scenario::obstacle_pipe`] avoided by the safety filter.
    pub fn obstacle_pipe_filter() -> Self {
        Self::with_filter(Self::obstacle_pipe())
    }

    /// [`Scenario::obstacle_moving_ball`] avoided by the safety filter (the ball's velocity is
    /// measured, its path unknown to the controller).
    pub fn obstacle_moving_ball_filter() -> Self {
        Self::with_filter(Self::obstacle_moving_ball())
    }

    /// A built-in scenario by name.
    pub fn builtin(name: &str) -> Option<Self> {
        BUILTINS
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, make)| make())
    }

    /// The same scenario with every barrier weight switched off (`β^l = β^c = β^o = 0`): the
    /// baseline that shows what the barriers prevent.
    pub fn baseline(&self) -> Self {
        let mut s = self.clone();
        s.name = format!("{}-baseline", self.name);
        // Without barrier weights ξ_0 is usually admissible as given (obstacle-pipe: no search
        // runs), so the description does not promise a search; the figure's title says what ξ(0)
        // was.
        let setting = self
            .description
            .split("; xi(0) searched")
            .next()
            .unwrap_or(&self.description);
        s.description = format!("{setting} — baseline without barrier weights");
        s.weights.beta_l = PerJoint::Scalar(0.0);
        s.weights.beta_c = PerJoint::Scalar(0.0);
        s.weights.beta_o = PerJoint::Scalar(0.0);
        s
    }
}
