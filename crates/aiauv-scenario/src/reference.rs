//! The scenario reference: every field of a scenario file with its meaning, unit, default and
//! valid range. One table, the source of both the comments of `aiauv show` ([`commented`]) and
//! the generated `docs/scenario-reference.md` ([`reference_markdown`]).
//!
//! ```
//! let text = aiauv_scenario::Scenario::paper_case2().to_toml();
//! let shown = aiauv_scenario::commented(&text);
//! assert!(shown.lines().any(|l| l.starts_with("t_end = 30.0") && l.contains("# Final time (s)")));
//! // The comments do not change what the file says.
//! assert_eq!(aiauv_scenario::Scenario::from_toml(&shown).unwrap(), aiauv_scenario::Scenario::paper_case2());
//! ```

/// One field of a scenario file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FieldDoc {
    /// Dotted path (`[[tables]]` without index, e.g. `obstacles.shape.radius`).
    pub path: &'static str,
    /// What it means.
    pub meaning: &'static str,
    /// Unit (`1` for a pure number, empty for text and choices).
    pub unit: &'static str,
    /// Default when the key is left out (`required` if it cannot be).
    pub default: &'static str,
    /// What is accepted.
    pub valid: &'static str,
}

const fn f(
    path: &'static str,
    meaning: &'static str,
    unit: &'static str,
    default: &'static str,
    valid: &'static str,
) -> FieldDoc {
    FieldDoc {
        path,
        meaning,
        unit,
        default,
        valid,
    }
}

/// "One value for every joint, or a list of one per joint."
const PJ: &str = "a number, or a list of one per joint";

/// Every field, in file order.
pub const FIELDS: &[FieldDoc] = &[
    f(
        "name",
        "Short name of the scenario (outputs and reports)",
        "",
        "required",
        "text",
    ),
    f(
        "description",
        "One line on what the run shows",
        "",
        "\"\"",
        "text",
    ),
    // [vehicle]
    f(
        "vehicle.link_lengths",
        "Link lengths, from the base (link 1) on",
        "m",
        "required",
        "2 to 65 numbers in (0, 1000]",
    ),
    f(
        "vehicle.joint_axes",
        "Axis of each joint in the frame of the link before it",
        "",
        "required",
        "one of \"y\", \"z\" per joint (links − 1)",
    ),
    f(
        "vehicle.link_radius",
        "Link radius",
        "m",
        "required",
        "a number in (0, 1000], or one per link",
    ),
    f(
        "vehicle.link_masses",
        "Dry mass of each link",
        "kg",
        "required",
        "one number in (0, 1e6] per link",
    ),
    f(
        "vehicle.link_volumes",
        "Displaced volume of each link",
        "m³",
        "mass / ρ (neutral buoyancy)",
        "one number in (0, 1000] per link",
    ),
    f(
        "vehicle.cg_z",
        "Height of the centre of gravity relative to the centre of buoyancy, on the link axis",
        "m",
        "-r/2",
        "a number in [−1000, 1000], or one per link",
    ),
    f(
        "vehicle.hydro.rho",
        "Water density ρ",
        "kg/m³",
        "required",
        "(0, 1e5]",
    ),
    f(
        "vehicle.hydro.gravity",
        "Gravity, along −z of the inertial frame",
        "m/s²",
        "required",
        "(0, 1000]",
    ),
    f(
        "vehicle.hydro.ca",
        "Transverse added-mass coefficient C_a",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.alpha",
        "Axial added-mass ratio α",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.cd1",
        "Axial quadratic drag coefficient C_d1",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.cd4",
        "Roll quadratic drag coefficient C_d4",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.cdc",
        "Cross-flow quadratic drag coefficient C_dC",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.cdl",
        "Linear drag coefficient C_dL",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.beta",
        "Axial factor β of the linear drag",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.gamma",
        "Roll factor γ of the linear drag",
        "1",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.hydro.v_ref",
        "Reference speed of the linear drag",
        "m/s",
        "required",
        "[0, 1000]",
    ),
    f(
        "vehicle.thrusters.link",
        "Parent link of the thruster (1-based)",
        "1",
        "required",
        "1 ..= links",
    ),
    f(
        "vehicle.thrusters.position",
        "Position in the parent link's frame, from its back end",
        "m",
        "required",
        "3 numbers",
    ),
    f(
        "vehicle.thrusters.direction",
        "Direction of positive thrust in the parent link's frame",
        "1",
        "required",
        "3 numbers, not all 0",
    ),
    f(
        "vehicle.thrusters.max_force",
        "Largest thrust",
        "N",
        "required",
        "> 0",
    ),
    // [goal]
    f(
        "goal.q_initial",
        "Initial joint angles q(0)",
        "rad",
        "required",
        "one finite number per joint",
    ),
    f(
        "goal.qdot_initial",
        "Initial joint rates q̇(0)",
        "rad/s",
        "0",
        PJ,
    ),
    f(
        "goal.q_desired",
        "Setpoint q_d (or the centre of a sinusoid)",
        "rad",
        "required",
        "one finite number per joint",
    ),
    f(
        "goal.trajectory.kind",
        "A trajectory q_d(t) to track instead of the setpoint",
        "",
        "none (the setpoint)",
        "\"waypoints\" or \"sinusoid\"",
    ),
    f(
        "goal.trajectory.times",
        "Waypoints: times at which the points are reached",
        "s",
        "required",
        "strictly increasing",
    ),
    f(
        "goal.trajectory.points",
        "Waypoints: one configuration per time (minimum-jerk between)",
        "rad",
        "required",
        "one list of one angle per joint per time",
    ),
    f(
        "goal.trajectory.amplitude",
        "Sinusoid: amplitude of q_desired + a ∘ sin(2π t / T + φ)",
        "rad",
        "required",
        PJ,
    ),
    f(
        "goal.trajectory.period",
        "Sinusoid: period T",
        "s",
        "required",
        "> 0",
    ),
    f("goal.trajectory.phase", "Sinusoid: phase φ", "rad", "0", PJ),
    // [barriers]
    f(
        "barriers.collision_pairs",
        "Link pairs of the collision function (50), 1-based",
        "",
        "required",
        "pairs [i, j] of different links",
    ),
    f(
        "barriers.q_lim",
        "Poles q_lim,i of the joint-limit function (47)",
        "rad",
        "required",
        "> 0, a number or one per joint",
    ),
    f(
        "barriers.physical_limit",
        "Physical joint limits (the ξ(0) search, the filter, the report)",
        "rad",
        "required",
        "> 0, a number or one per joint",
    ),
    f(
        "barriers.link_shape",
        "Link shape of every barrier",
        "",
        "\"sphere\"",
        "\"sphere\" (the paper's) or \"capsule\"",
    ),
    f(
        "barriers.obstacle_links",
        "Links checked against obstacles (1-based)",
        "",
        "every link",
        "link numbers",
    ),
    // [weights]
    f(
        "weights.q1",
        "Q1: s (meaning s I_2n), or a 2n × 2n matrix with diagonal blocks",
        "1",
        "required",
        "≥ 0; a number or rows of a square matrix",
    ),
    f(
        "weights.alpha",
        "α_i of the weights (46)",
        "1",
        "required",
        PJ,
    ),
    f(
        "weights.beta_l",
        "β^l_i of (46): joint-limit barrier weight",
        "1",
        "required",
        PJ,
    ),
    f(
        "weights.beta_c",
        "β^c_i of (46): collision barrier weight",
        "1",
        "required",
        PJ,
    ),
    f(
        "weights.beta_o",
        "β^o_i: obstacle barrier weight",
        "1",
        "0.01",
        PJ,
    ),
    f(
        "weights.q212",
        "Diagonal of the constant Q212",
        "1",
        "0",
        PJ,
    ),
    f(
        "weights.q222",
        "Diagonal of the constant Q222",
        "1",
        "required",
        PJ,
    ),
    // [controller]
    f(
        "controller.gamma",
        "Attenuation level γ",
        "1",
        "required",
        "> 2/√3 ≈ 1.1547 (Lemma 1), at most 1e6",
    ),
    f(
        "controller.b1",
        "b1 of Lemma 1",
        "1",
        "required",
        "in [1e-6, 1e6]",
    ),
    f(
        "controller.b2",
        "b2 of Lemma 1",
        "1",
        "required",
        "in [1e-6, 1e6]",
    ),
    f(
        "controller.kappa",
        "Gain κ of the ξ dynamics (11)",
        "1/s",
        "required",
        "in [1e-6, 1e6]",
    ),
    f(
        "controller.r1",
        "R1: 2×2 (⊗ I_n) or 2n×2n, row-major",
        "1",
        "required",
        "symmetric positive definite",
    ),
    f(
        "controller.r2",
        "R2: 2×2 (⊗ I_n) or 2n×2n, row-major",
        "1",
        "required",
        "symmetric",
    ),
    // [xi]
    f(
        "xi.initial",
        "ξ(0) used as given (ξ_q then ξ_q̇)",
        "rad, rad/s",
        "none (searched)",
        "2n numbers",
    ),
    f(
        "xi.search_from",
        "ξ_0: start of the search for the nearest admissible ξ(0)",
        "rad, rad/s",
        "none",
        "2n numbers; give this or initial",
    ),
    f(
        "xi.search_max_evaluations",
        "Objective evaluations the search may spend",
        "1",
        "500",
        "≥ 1",
    ),
    f(
        "xi.search_max_seconds",
        "Wall-clock budget of the search (then its best attempt is reported)",
        "s",
        "600",
        "> 0 (inf: none)",
    ),
    f(
        "xi.predict_horizon",
        "Horizon of the predicted run the search constrains",
        "s",
        "none (constraints at t = 0, as in the paper)",
        "(0, simulation.t_end]",
    ),
    f(
        "xi.predict_clearance",
        "Clearance every pair must keep over the predicted run",
        "m",
        "0.02",
        "≥ 0",
    ),
    f(
        "xi.predict_max_torque",
        "Largest joint torque the predicted run may ask for",
        "N·m",
        "none",
        "> 0 (AIAUV plant)",
    ),
    // [plant]
    f(
        "plant.model",
        "What the controller drives",
        "",
        "\"double-integrator\"",
        "\"double-integrator\" or \"aiauv\"",
    ),
    f(
        "plant.inertia_estimate",
        "s_M in M̂ = s_M M of the feedback linearisation",
        "1",
        "1",
        "> 0",
    ),
    f(
        "plant.drag_estimate",
        "s_D in D̂ = s_D D of the feedback linearisation",
        "1",
        "1",
        "≥ 0",
    ),
    f(
        "plant.thrust",
        "Constant thruster forces, one per thruster",
        "N",
        "[] (none)",
        "|f| ≤ max_force",
    ),
    f(
        "plant.torque_limit",
        "Joint torque limits: the plant saturates at ± this",
        "N·m",
        "none",
        "> 0 (inf: none), a number or one per joint",
    ),
    // [[obstacles]]
    f(
        "obstacles.name",
        "Obstacle name (reports, column names)",
        "",
        "required",
        "unique text",
    ),
    f(
        "obstacles.weight",
        "Weight of this obstacle's barrier term (0: monitored only)",
        "1",
        "1",
        "≥ 0",
    ),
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
    f(
        "obstacles.motion.kind",
        "Motion of the shape",
        "",
        "\"static\"",
        "\"static\", \"constant-velocity\", \"waypoints\", \"periodic\"",
    ),
    f(
        "obstacles.motion.velocity",
        "Constant velocity",
        "m/s",
        "required",
        "3 numbers",
    ),
    f(
        "obstacles.motion.times",
        "Waypoints: times",
        "s",
        "required",
        "increasing",
    ),
    f(
        "obstacles.motion.offsets",
        "Waypoints: offsets at the times (linear between)",
        "m",
        "required",
        "one [x, y, z] per time",
    ),
    f(
        "obstacles.motion.amplitude",
        "Periodic: amplitude of a · sin(2π t / T + φ)",
        "m",
        "required",
        "3 numbers",
    ),
    f(
        "obstacles.motion.period",
        "Periodic: period T",
        "s",
        "required",
        "> 0",
    ),
    f(
        "obstacles.motion.phase",
        "Periodic: phase φ",
        "rad",
        "0",
        "a number",
    ),
    // [filter]
    f(
        "filter.alpha",
        "α₁, α₂ of the rows ḧ + (α₁ + α₂) ḣ + α₁α₂ h ≥ |a_h|ᵀ w̄",
        "1/s",
        "[5, 5]",
        "> 0",
    ),
    f(
        "filter.limit_alpha",
        "α₁, α₂ of the joint-limit rows",
        "1/s",
        "filter.alpha",
        "> 0",
    ),
    f(
        "filter.max_alpha",
        "Largest α₁ a row is given at the start so that ψ₁(0) = ḣ + α₁h ≥ 0",
        "1/s",
        "50",
        "≥ filter.alpha[0]",
    ),
    f(
        "filter.clearance",
        "Clearance every pair and obstacle keeps",
        "m",
        "0.02",
        "≥ 0",
    ),
    f(
        "filter.w_bar",
        "Bound w̄ on the model mismatch the rows are robust to",
        "rad/s²",
        "0",
        "≥ 0, a number or one per joint",
    ),
    f(
        "filter.uncertainty.inertia",
        "Range [μ₋, μ₊] of the true inertia over the estimate (M = μ M̂) the rows hold for",
        "1",
        "[1, 1]",
        "0 < μ₋ ≤ μ₊ (case 2's inertia_estimate = 0.5 is μ = 2)",
    ),
    f(
        "filter.uncertainty.drag",
        "Range [δ₋, δ₊] of the true drag over the estimate (D = δ D̂) the rows hold for",
        "1",
        "[1, 1]",
        "0 ≤ δ₋ ≤ δ₊",
    ),
    f(
        "filter.uncertainty.thrust",
        "Fraction by which a thruster's force may be off its command",
        "1",
        "0",
        "in [0, 1)",
    ),
    f(
        "filter.observer.gain",
        "Gain K of the disturbance observer beside the worst case (its lag is 1/K; each row keeps the weaker of its worst-case and observed forms)",
        "1/s",
        "none",
        "> 0, finite",
    ),
    f(
        "filter.observer.rate_bound",
        "Bound ρ on the rate of change of the acceleration error, per component (the observer's bound E e^{-Kt} + ρ/K + 2ρT̄ + ρ(t − t_k))",
        "(m/s², rad/s²)/s",
        "none",
        "≥ 0, finite",
    ),
    f(
        "filter.braking",
        "Fraction of a row's braking capacity (within the torque and thrust limits, worst plant) whose braking distance the row keeps",
        "1",
        "none",
        "in (0, 1]; needs plant.torque_limit",
    ),
    f(
        "potential.gain",
        "Gain η of the artificial potential field U = ½ η (1/ρ − 1/ρ₀)² of every (obstacle, link) pair (Khatib 1986), its repulsion added to u*",
        "rad/s²·m³",
        "none",
        "> 0",
    ),
    f(
        "potential.range",
        "Influence distance ρ₀ of the potential field (no repulsion beyond)",
        "m",
        "none",
        "> 0.001",
    ),
    f(
        "potential.clearance",
        "Clearance the potential field measures ρ from (ρ = the pair's clearance − this, clamped at 1 mm)",
        "m",
        "0",
        "≥ 0",
    ),
    f(
        "mpc.horizon",
        "Steps N of the horizon of the linear MPC with obstacle constraints (its first input change added to u*)",
        "–",
        "none",
        "1 to 50",
    ),
    f(
        "mpc.dt",
        "Step Δt of the MPC's prediction (the joints' q̈ = v after (41), inputs held over each step)",
        "s",
        "none",
        "in (0, 1]",
    ),
    f(
        "mpc.discount",
        "Discount γ of the MPC's cost: step k's input change from u* weighs γ^k",
        "–",
        "1",
        "in (0, 1]",
    ),
    f(
        "mpc.slack_weight",
        "Exact penalty ρ_s of the slack each predicted step's obstacle and joint-limit rows share",
        "–",
        "1000",
        "> 0",
    ),
    f(
        "mpc.range",
        "The MPC imposes an (obstacle, link) row at a predicted step when the nominal trajectory's margin there is below this",
        "m",
        "0.2",
        "> 0",
    ),
    f(
        "mpc.limit_range",
        "The MPC imposes a joint-limit row at a predicted step when the nominal trajectory's margin there is below this",
        "rad",
        "0.2",
        "> 0",
    ),
    f(
        "mpc.clearance",
        "Clearance the MPC keeps between every link and obstacle",
        "m",
        "0",
        "≥ 0",
    ),
    f(
        "filter.hard_torque",
        "Whether the torque limits are hard rows (false: relaxed last)",
        "–",
        "true",
        "true or false",
    ),
    f(
        "filter.slack_weights",
        "Exact-penalty weights of a row's slack by class: contacts, joint limits, torques (soft only)",
        "1",
        "[1e6, 1e4, 1e2]",
        "> 0",
    ),
    f(
        "filter.thrusters",
        "Whether the thrusters are inputs of the filter too (forces within max_force)",
        "–",
        "false",
        "true or false (AIAUV with thrusters)",
    ),
    f(
        "filter.thrust_weight",
        "Weight of the thrust change ‖δ‖² beside ‖u − u*‖²",
        "(rad/s²)²/N²",
        "0.01",
        "> 0",
    ),
    f(
        "filter.max_qp_iterations",
        "Most QP iterations one call may spend (all its solves); past it the last inputs are held",
        "–",
        "unbounded",
        "integer ≥ 1",
    ),
    // [station]
    f(
        "station.hold_position",
        "Hold position of the base in the world",
        "m",
        "the initial one, [0, 0, 0]",
        "finite",
    ),
    f(
        "station.hold_orientation",
        "Hold attitude of the base, quaternion [w, x, y, z] (normalised)",
        "1",
        "the initial one, [1, 0, 0, 0]",
        "finite, norm > 0",
    ),
    f(
        "station.kp_position",
        "Proportional gain k_p of the base position",
        "1/s²",
        "4",
        "≥ 0",
    ),
    f(
        "station.kd_position",
        "Derivative gain k_d of the base position",
        "1/s",
        "4",
        "≥ 0",
    ),
    f(
        "station.kp_attitude",
        "Proportional gain k_R of the base attitude",
        "1/s²",
        "4",
        "≥ 0",
    ),
    f(
        "station.kd_attitude",
        "Derivative gain k_ω of the base attitude",
        "1/s",
        "4",
        "≥ 0",
    ),
    f(
        "station.feed_forward",
        "Whether the arm's reaction and the base's bias terms are fed forward through the model",
        "–",
        "true",
        "true or false",
    ),
    f(
        "station.allocation",
        "Thrust allocation: bounded QP, or the weighted pseudo-inverse clipped at the limits",
        "",
        "\"qp\"",
        "\"qp\" or \"pseudo-inverse\" (AIAUV with thrusters)",
    ),
    // [tip]
    f(
        "tip.waypoints",
        "Points the tip of the last link passes in the world, the last its goal",
        "m",
        "required",
        "at least one point, each reachable at the hold pose",
    ),
    f(
        "tip.segment_time",
        "Duration of each quintic segment of the tip path",
        "s",
        "10",
        "> 0",
    ),
    f(
        "tip.tolerance",
        "Distance to the goal of the summary's time to within",
        "m",
        "0.005",
        "> 0",
    ),
    f(
        "tip.damping",
        "Damping λ of the inverse kinematics' least squares",
        "m",
        "0.05",
        "> 0",
    ),
    // [current]
    f(
        "current.velocity",
        "Ocean current: water velocity in the world frame (z up) at current.reference_z; the plant's hydrodynamics see the velocity relative to it, the controller's model does not know it",
        "m/s",
        "required in [current] (no [current]: still water)",
        "finite, each |v| ≤ 100 (AIAUV plant)",
    ),
    f(
        "current.reference_z",
        "Height at which the current is current.velocity",
        "m",
        "0",
        "finite, |z| ≤ 1e4",
    ),
    f(
        "current.gradient",
        "Depth profile: ∂(v_x, v_y)/∂z, the change of the horizontal current per metre of height (at the base's height, uniform over the vehicle)",
        "1/s",
        "[0, 0]",
        "finite, each |g| ≤ 10",
    ),
    f(
        "current.gauss_markov.sigma",
        "Slowly varying current: stationary standard deviation of the first-order Gauss–Markov process of each world axis",
        "m/s",
        "required in [current.gauss_markov]",
        "3 numbers in [0, 100] (0: that axis constant)",
    ),
    f(
        "current.gauss_markov.time_constant",
        "Time constant T = 1/μ of v̇ = −v/T + w",
        "s",
        "required in [current.gauss_markov]",
        "in (0, 1e6]",
    ),
    f(
        "current.gauss_markov.seed",
        "Seed of the process (ChaCha8, one stream per axis): a seed gives the same current, bit for bit",
        "",
        "required in [current.gauss_markov]",
        "an integer in [0, 2^63)",
    ),
    f(
        "current.gauss_markov.step",
        "Grid step of the exact draw, cubic Hermite between nodes",
        "s",
        "time_constant / 20",
        "in (0, time_constant / 4], at most 1e6 nodes over t_end",
    ),
    // [hardware]
    f(
        "hardware.seed",
        "Seed of the sensors' noise streams (one ChaCha8 stream per sensor)",
        "",
        "0",
        "any integer ≥ 0",
    ),
    f(
        "hardware.encoder_resolution",
        "Encoder resolution: readings rounded to a multiple of it",
        "rad",
        "0 (none)",
        "≥ 0",
    ),
    f(
        "hardware.encoder_noise",
        "Standard deviation of the encoder noise (added before the rounding)",
        "rad",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.joint_velocity",
        "Source of the measured joint rates",
        "",
        "\"measured\"",
        "\"measured\" (a rate sensor) or \"differentiated\" (encoder differences over a period)",
    ),
    f(
        "hardware.joint_velocity_noise",
        "Standard deviation of the joint-rate noise",
        "rad/s",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.base_position_noise",
        "Standard deviation of the base position noise, per axis",
        "m",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.base_attitude_noise",
        "Standard deviation of the base attitude noise, per axis of a small rotation",
        "rad",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.base_velocity_noise",
        "Standard deviation of the base linear velocity noise, per axis",
        "m/s",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.base_rate_noise",
        "Standard deviation of the base angular velocity noise, per axis",
        "rad/s",
        "0",
        "≥ 0",
    ),
    f(
        "hardware.base_rate",
        "Rate at which the base source (INS/DVL/USBL) samples",
        "Hz",
        "none (every controller call)",
        "> 0",
    ),
    f(
        "hardware.base_latency",
        "Latency from a base sample to the controller",
        "s",
        "0",
        "[0, simulation.t_end]",
    ),
    f(
        "hardware.computation_delay",
        "Time from a measurement to the application of the command computed from it (1 / controller_rate: one period late)",
        "s",
        "0",
        "[0, simulation.t_end]",
    ),
    f(
        "hardware.torque_time_constant",
        "Time constant of the joint-torque bandwidth (a first-order lag on the command)",
        "s",
        "0 (none)",
        "0 or ≥ 1e-6",
    ),
    f(
        "hardware.thruster_time_constant",
        "Time constant of the thrusters (a first-order lag on the thrust)",
        "s",
        "0 (none)",
        "0 or ≥ 1e-6 (AIAUV with thrusters)",
    ),
    f(
        "hardware.thruster_rate_limit",
        "Largest rate of change of a thruster's force",
        "N/s",
        "none",
        "> 0, with thruster_time_constant > 0",
    ),
    // [perception]
    f(
        "perception.seed",
        "Seed of the detections' noise and dropout stream (ChaCha8)",
        "",
        "0",
        "any integer ≥ 0",
    ),
    f(
        "perception.rate",
        "Rate of the obstacle detections (a sonar)",
        "Hz",
        "10",
        "(0, 1e6] (needs simulation.controller_rate)",
    ),
    f(
        "perception.position_noise",
        "Standard deviation of a detected centre, per axis",
        "m",
        "0.01",
        "> 0",
    ),
    f(
        "perception.latency",
        "Delay from a detection to the controller (fused at its stamp)",
        "s",
        "0",
        "in [0, simulation.t_end]",
    ),
    f(
        "perception.dropout",
        "Probability that a detection is lost",
        "",
        "0",
        "in [0, 1)",
    ),
    f(
        "perception.range",
        "Largest base-to-centre distance at which an obstacle is detected",
        "m",
        "none",
        "> 0",
    ),
    f(
        "perception.process_noise",
        "Tracker: spectral density q of the white acceleration (constant-velocity model)",
        "m²/s³",
        "1e-4",
        "> 0",
    ),
    f(
        "perception.initial_speed_sigma",
        "Tracker: prior velocity standard deviation at a first detection",
        "m/s",
        "1",
        "> 0",
    ),
    f(
        "perception.k_sigma",
        "Radius inflation in standard deviations of the estimate: k√λ_max(P_pp) + T_v·k√λ_max(P_vv), T_v = (α₁+α₂)/(α₁α₂) of filter.alpha (0 without [filter])",
        "",
        "3",
        "≥ 0",
    ),
    f(
        "perception.max_inflation",
        "Cap on the radius inflation (a young or late track asks for more; the capped calls are counted in summary.json perception.capped)",
        "m",
        "0.1",
        "≥ 0",
    ),
    f(
        "perception.warm_up",
        "How long the sonar has watched the scene before t = 0 (obstacles where their motion puts them then, the base at its start): tracks start converged",
        "s",
        "0",
        "≥ 0, at most 1e6 sonar ticks (warm_up · rate)",
    ),
    // [simulation]
    f(
        "simulation.t_end",
        "Final time",
        "s",
        "30",
        "> 0 (output and memory bounded, see max_output_mb)",
    ),
    f(
        "simulation.dt_out",
        "Output sample interval",
        "s",
        "0.01",
        "(0, t_end]",
    ),
    f(
        "simulation.integrator",
        "Integrator",
        "",
        "\"dopri5\"",
        "\"dopri5\" (adaptive) or \"rk4\"",
    ),
    f(
        "simulation.rtol",
        "Relative tolerance (dopri5)",
        "1",
        "1e-9",
        "in (0, 1]",
    ),
    f(
        "simulation.atol",
        "Absolute tolerance (dopri5)",
        "rad, rad/s",
        "1e-9",
        "> 0",
    ),
    f("simulation.rk4_step", "Step (rk4)", "s", "1e-3", "> 0"),
    f(
        "simulation.max_steps",
        "Accepted-step budget",
        "1",
        "1000000",
        "≥ 1",
    ),
    f(
        "simulation.divergence_limit",
        "A run stops as diverged past this in any state component",
        "rad, rad/s",
        "1e4",
        "> 0",
    ),
    f(
        "simulation.disturbance",
        "Disturbance injected into the virtual input",
        "",
        "\"worst-case\"",
        "\"worst-case\" (w = w*) or \"none\"",
    ),
    f(
        "simulation.controller_rate",
        "Controller rate of a sampled-data run (zero-order hold)",
        "Hz",
        "none (the continuous loop)",
        "(0, 1e6]",
    ),
    f(
        "simulation.xi_integrator",
        "How the sampled-data controller advances ξ over a period",
        "",
        "\"adaptive\"",
        "\"adaptive\", \"euler\", \"heun\", \"rk4\"",
    ),
    f(
        "simulation.xi_substeps",
        "Steps per period (fixed), or the most substeps (adaptive)",
        "1",
        "1 (fixed), 100000 (adaptive)",
        "1 ..= 1000000",
    ),
    f(
        "simulation.fallback",
        "Braking gain k of the nominal u = −k q̇ a sampled-data controller applies when the game fails (none: the run stops)",
        "1/s",
        "none",
        "> 0",
    ),
    f(
        "simulation.max_wall_seconds",
        "Wall-clock budget of one run's simulation: past it the run stops (`time-budget`) and keeps what it computed",
        "s",
        "none",
        "> 0",
    ),
    f(
        "simulation.xi_tolerance",
        "Relative tolerance of the adaptive ξ integrator",
        "1",
        "1e-6",
        "> 0",
    ),
    f(
        "simulation.held_integrator",
        "How a sampled-data run integrates the plant over a period, the command held",
        "",
        "\"adaptive\"",
        "\"adaptive\" (simulation.integrator restarted at every call) or \"rk4\" (fixed steps a period)",
    ),
    f(
        "simulation.held_steps",
        "RK4 steps per period of held_integrator = \"rk4\"",
        "",
        "none (chosen from held_tolerance)",
        "1 ..= 64",
    ),
    f(
        "simulation.held_tolerance",
        "Error target per period of held_integrator = \"rk4\": |e_i| ≤ tol (1 + |y_i|)",
        "1",
        "1e-8",
        "(0, 1]",
    ),
    f(
        "simulation.max_output_mb",
        "Largest trajectory.csv a run may write (estimated before it starts)",
        "MB",
        "1000",
        "> 0",
    ),
    f(
        "simulation.max_memory_mb",
        "Largest memory the samples of a run may take (estimated)",
        "MB",
        "4000",
        "> 0",
    ),
    f(
        "simulation.columns",
        "What a sample records: `all` (every column; one more evaluation of the closed loop and the certificate per sample) or `state` (t, q, q̇, ξ, the base pose and measured joints, off the dense output at no evaluation; the summary's entries made from the other columns are null)",
        "",
        "\"all\"",
        "all, state",
    ),
];

/// The field at `path` (array indices dropped).
pub fn field_doc(path: &str) -> Option<&'static FieldDoc> {
    let mut p = String::with_capacity(path.len());
    let mut skip = false;
    for c in path.chars() {
        match c {
            '[' => skip = true,
            ']' => skip = false,
            _ if !skip => p.push(c),
            _ => {}
        }
    }
    FIELDS.iter().find(|f| f.path == p)
}

fn comment(d: &FieldDoc) -> String {
    let unit = match d.unit {
        "" | "1" => String::new(),
        u => format!(" ({u})"),
    };
    format!("# {}{unit}; {}", d.meaning, d.valid)
}

/// A scenario's TOML with a comment at the end of every key line: its meaning, unit and valid
/// values. The comments change nothing of what the file says.
pub fn commented(text: &str) -> String {
    let mut table = String::new();
    let mut out = String::with_capacity(text.len() * 2);
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            out.push_str(line);
        } else if let Some((key, _)) = t.split_once(" = ").filter(|_| !t.starts_with('#')) {
            let path = if table.is_empty() {
                key.trim().to_string()
            } else {
                format!("{table}.{}", key.trim())
            };
            out.push_str(line);
            if let Some(d) = field_doc(&path) {
                out.push_str("  ");
                out.push_str(&comment(d));
            }
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// The scenario reference in Markdown: one table per section.
pub fn reference_markdown() -> String {
    let mut s = String::from(
        "# Scenario reference\n\n\
         Every field of a scenario file (`aiauv show NAME` prints a complete one, with these \
         meanings as comments; `aiauv validate FILE` checks one). Generated from the table in \
         `crates/aiauv-scenario/src/reference.rs` by `cargo run -p aiauv-cli -- reference`; a \
         test keeps it current. `[[vehicle.thrusters]]` and `[[obstacles]]` are arrays of \
         tables (one block per thruster or obstacle); \"per joint\" fields take one number for \
         every joint or a list of one per joint (n joints = links − 1).\n",
    );
    let mut section = "";
    for d in FIELDS {
        let sec = match d.path.split_once('.') {
            Some((head, _)) => head,
            None => "(top level)",
        };
        if sec != section {
            section = sec;
            s.push_str(&format!(
                "\n## `{sec}`\n\n| field | meaning | unit | default | valid |\n|---|---|---|---|---|\n"
            ));
        }
        let cell = |x: &str| x.replace('|', "\\|");
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            d.path,
            cell(d.meaning),
            cell(d.unit),
            cell(d.default),
            cell(d.valid)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paths of every key of a TOML text (indices dropped).
    fn keys(text: &str) -> Vec<String> {
        fn walk(v: &toml::Value, at: &str, out: &mut Vec<String>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, x) in t {
                        let p = if at.is_empty() {
                            k.clone()
                        } else {
                            format!("{at}.{k}")
                        };
                        let inner = matches!(x, toml::Value::Table(_))
                            || matches!(x, toml::Value::Array(a) if a.first().is_some_and(|e| e.is_table()));
                        if !inner {
                            out.push(p.clone());
                        }
                        walk(x, &p, out);
                    }
                }
                toml::Value::Array(a) => a
                    .iter()
                    .filter(|e| e.is_table())
                    .for_each(|e| walk(e, at, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(&toml::from_str(text).unwrap(), "", &mut out);
        out
    }

    /// A scenario with every optional field set (each variant of the enums in turn).
    fn every_field() -> Vec<String> {
        let mut texts: Vec<String> = crate::BUILTINS.iter().map(|(_, m)| m().to_toml()).collect();
        let mut s = crate::Scenario::paper_case2();
        s.vehicle.link_volumes = Some(vec![0.01; 9]);
        s.barriers.obstacle_links = Some(vec![1, 2]);
        s.xi.predict_horizon = Some(1.0);
        s.xi.predict_max_torque = Some(100.0);
        s.xi.search_max_seconds = 5.0;
        s.simulation.controller_rate = Some(500.0);
        s.simulation.xi_integrator = crate::XiIntegratorKind::Rk4;
        s.simulation.xi_substeps = Some(2);
        s.simulation.xi_tolerance = 1e-5;
        s.simulation.max_output_mb = 10.0;
        s.simulation.max_memory_mb = 10.0;
        s.goal.trajectory = Some(crate::TrajectorySpec::Waypoints {
            times: vec![0.0, 1.0],
            points: vec![vec![0.0; 8]; 2],
        });
        s.plant.torque_limit = Some(crate::PerJoint::Scalar(100.0));
        use crate::{MotionSpec, ObstacleSpec, ShapeSpec};
        let ob = |shape, motion| ObstacleSpec {
            name: "o".into(),
            shape,
            motion,
            weight: 0.5,
        };
        s.obstacles = vec![
            ob(
                ShapeSpec::Capsule {
                    a: [0.0; 3],
                    b: [1.0; 3],
                    radius: 0.1,
                },
                MotionSpec::Waypoints {
                    times: vec![0.0],
                    offsets: vec![[0.0; 3]],
                },
            ),
            ob(
                ShapeSpec::HalfSpace {
                    point: [0.0; 3],
                    normal: [0.0, 0.0, 1.0],
                },
                MotionSpec::Periodic {
                    amplitude: [0.1; 3],
                    period: 1.0,
                    phase: 0.5,
                },
            ),
            ob(
                ShapeSpec::Sphere {
                    centre: [0.0; 3],
                    radius: 0.1,
                },
                MotionSpec::ConstantVelocity { velocity: [0.1; 3] },
            ),
        ];
        s.filter = Some(crate::FilterSpec {
            limit_alpha: Some([2.0, 2.0]),
            braking: Some(0.5),
            observer: Some(crate::ObserverSpec {
                gain: 20.0,
                rate_bound: 10.0,
            }),
            max_qp_iterations: Some(24),
            ..crate::FilterSpec::default()
        });
        s.potential = Some(crate::PotentialSpec {
            gain: 1e-4,
            range: 0.2,
            clearance: 0.02,
        });
        s.mpc = Some(crate::MpcSpec {
            clearance: 0.02,
            ..crate::MpcSpec::new(10, 0.05)
        });
        s.simulation.fallback = Some(2.0);
        s.simulation.max_wall_seconds = Some(600.0);
        s.simulation.columns = crate::ColumnSet::State;
        s.simulation.held_integrator = crate::HeldIntegratorKind::Rk4;
        s.simulation.held_steps = Some(2);
        s.simulation.held_tolerance = 1e-7;
        s.hardware = Some(crate::HardwareSpec {
            base_rate: Some(10.0),
            thruster_rate_limit: Some(100.0),
            ..crate::HardwareSpec::default()
        });
        s.station = Some(crate::StationSpec {
            hold_position: Some([0.0; 3]),
            hold_orientation: Some([1.0, 0.0, 0.0, 0.0]),
            ..crate::StationSpec::default()
        });
        s.tip = Some(crate::TipSpec {
            waypoints: vec![[1.0; 3]],
            segment_time: 10.0,
            tolerance: 0.005,
            damping: 0.05,
        });
        s.perception = Some(crate::PerceptionSpec {
            range: Some(5.0),
            ..crate::PerceptionSpec::default()
        });
        s.current = Some(crate::CurrentSpec {
            velocity: [0.2, 0.0, 0.0],
            reference_z: -5.0,
            gradient: [0.01, 0.0],
            gauss_markov: Some(crate::GaussMarkovSpec {
                sigma: [0.05, 0.05, 0.0],
                time_constant: 60.0,
                seed: 1,
                step: Some(3.0),
            }),
        });
        texts.push(s.to_toml());
        s.xi.initial = Some(vec![0.0; 16]);
        s.xi.search_from = None;
        texts.push(s.to_toml());
        texts.iter().flat_map(|t| keys(t)).collect()
    }

    #[test]
    fn every_field_a_scenario_can_hold_is_documented_and_nothing_else() {
        let all = every_field();
        for k in &all {
            assert!(field_doc(k).is_some(), "{k} is not in the reference");
        }
        for d in FIELDS {
            assert!(
                all.iter().any(|k| k == d.path),
                "{} is documented but never written",
                d.path
            );
        }
    }

    #[test]
    fn every_key_line_of_every_builtin_gets_a_comment_and_the_file_reads_back() {
        for (name, make) in crate::BUILTINS {
            let s = make();
            let shown = commented(&s.to_toml());
            for line in shown.lines().filter(|l| l.contains(" = ")) {
                assert!(line.contains("  # "), "{name}: no comment on {line}");
            }
            assert_eq!(crate::Scenario::from_toml(&shown).unwrap(), s, "{name}");
        }
    }

    /// The same number (a TOML integer and a float alike), array or boolean.
    fn same_value(a: &toml::Value, b: &toml::Value) -> bool {
        use toml::Value::{Array, Boolean, Float, Integer};
        let num = |v: &toml::Value| match v {
            Integer(i) => Some(*i as f64),
            Float(f) => Some(*f),
            _ => None,
        };
        match (a, b) {
            (Array(x), Array(y)) => {
                x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_value(p, q))
            }
            (Boolean(x), Boolean(y)) => x == y,
            _ => matches!((num(a), num(b)), (Some(x), Some(y)) if x == y),
        }
    }

    /// Every default the reference prints for `[filter]` is the one a scenario that leaves the
    /// field out gets (serde's defaults, read from `FilterConfig`'s constants, as the command
    /// line's flags are): the reference cannot drift from the code.
    #[test]
    fn the_filter_defaults_in_the_reference_are_the_ones_a_scenario_gets() {
        let written = toml::Value::try_from(crate::FilterSpec::default()).unwrap();
        let mut checked = Vec::new();
        for d in FIELDS.iter().filter(|d| d.path.starts_with("filter.")) {
            // "unbounded", "filter.alpha" and the like are not values.
            let Ok(doc) = toml::from_str::<toml::Table>(&format!("v = {}", d.default)) else {
                continue;
            };
            let key = &d.path["filter.".len()..];
            // Fields inside an optional table absent by default (observer) have no default.
            let Some(actual) = key.split('.').try_fold(&written, |v, k| v.get(k)) else {
                continue;
            };
            assert!(
                same_value(&doc["v"], actual),
                "{}: the reference says {}, a scenario gets {actual}",
                d.path,
                d.default
            );
            checked.push(key);
        }
        for key in [
            "alpha",
            "max_alpha",
            "clearance",
            "w_bar",
            "uncertainty.inertia",
            "uncertainty.drag",
            "uncertainty.thrust",
            "hard_torque",
            "slack_weights",
            "thrusters",
            "thrust_weight",
        ] {
            assert!(checked.contains(&key), "filter.{key} was not checked");
        }
    }

    #[test]
    fn the_reference_in_the_repository_is_current() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/scenario-reference.md"
        );
        let on_disk = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            on_disk == reference_markdown(),
            "docs/scenario-reference.md is stale: run `cargo run -p aiauv-cli -- reference > docs/scenario-reference.md`"
        );
    }
}
