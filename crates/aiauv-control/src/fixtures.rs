//! The paper's parameters (Sec. IV, CONTROLLER.md §4) as one set of constants and constructors,
//! shared by the tests, the benches and the simulator's built-in scenarios.
//!
//! Readings: `R2 = [[1.2, -1], [-1, 1.2]] ⊗ I_8` (the OCR's "1 2 1 / 1 2 1" read so that
//! `R2 > R1`); the two entries of ξ_0 the OCR lost are restored from the symmetry of joints 3
//! and 5.

use crate::{BarrierModel, BarrierWeights, ControllerConfig, Reference, VehicleModel};
use aiauv_model::{Chain, ObstacleBarrier, SelfCollision, Vehicle, WorldContext};
use h2hinf::{BlockDiag, Design};
use nalgebra::DMatrix;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_3, FRAC_PI_4, FRAC_PI_6, PI};

/// `q(0)`.
pub const Q_INITIAL: [f64; 8] = [
    FRAC_PI_4, FRAC_PI_6, FRAC_PI_2, FRAC_PI_6, FRAC_PI_2, FRAC_PI_6, FRAC_PI_4, FRAC_PI_6,
];
/// `q_d`.
pub const Q_DESIRED: [f64; 8] = [
    FRAC_PI_4, -FRAC_PI_6, FRAC_PI_2, -FRAC_PI_6, FRAC_PI_2, -FRAC_PI_6, FRAC_PI_4, -FRAC_PI_6,
];
/// ξ_0, the start of the ξ(0) search.
pub const XI_0: [f64; 16] = [
    -FRAC_PI_2, FRAC_PI_3, -PI, FRAC_PI_3, -PI, FRAC_PI_3, -FRAC_PI_2, FRAC_PI_3, -10.0, 0.0,
    -10.0, 0.0, -10.0, 0.0, -10.0, 0.0,
];
/// γ, b1, b2, κ.
pub const GAMMA: f64 = 1.2;
/// `b1`.
pub const B1: f64 = 4.5;
/// `b2`.
pub const B2: f64 = 1.5;
/// `κ`.
pub const KAPPA: f64 = 1.0;
/// `R1 = r1 ⊗ I_8`.
pub const R1: [[f64; 2]; 2] = [[1.1, -1.0], [-1.0, 1.1]];
/// `R2 = r2 ⊗ I_8`.
pub const R2: [[f64; 2]; 2] = [[1.2, -1.0], [-1.0, 1.2]];
/// `α_i`.
pub const ALPHA: f64 = 0.5;
/// `β^l_i`.
pub const BETA_L: f64 = 0.1;
/// `β^c_i`.
pub const BETA_C: f64 = 0.01;
/// `Q222 = ½ I`.
pub const Q222: f64 = 0.5;
/// The pole of the joint-limit barrier, `q_lim = π/2 + 0.1`.
pub const Q_LIM: f64 = FRAC_PI_2 + 0.1;
/// The physical joint limit, ±π/2.
pub const PHYSICAL_LIMIT: f64 = FRAC_PI_2;

/// `r ⊗ I_n` as a dense 2n × 2n matrix.
pub fn kron_identity(r: [[f64; 2]; 2], n: usize) -> DMatrix<f64> {
    DMatrix::from_fn(2 * n, 2 * n, |i, j| {
        if i % n == j % n { r[i / n][j / n] } else { 0.0 }
    })
}

/// The paper's design constants.
pub fn design() -> Design {
    Design::new(
        8,
        GAMMA,
        B1,
        B2,
        KAPPA,
        kron_identity(R1, 8),
        kron_identity(R2, 8),
    )
    .expect("the paper's design meets Theorem 1")
}

/// The paper's weights (46) with `Q1 = q1 I`, spheres, the paper's pairs, no obstacles.
pub fn weights(q1: f64) -> BarrierWeights {
    let chain = Chain::paper();
    let collision =
        SelfCollision::new(&chain, &SelfCollision::PAPER_PAIRS).expect("the paper's pairs");
    let model = BarrierModel {
        chain,
        alpha: vec![ALPHA; 8],
        q1: BlockDiag::scaled_identity(8, q1),
        q212: vec![0.0; 8],
        q222: vec![Q222; 8],
        collision,
        beta_c: vec![BETA_C; 8],
        q_lim: vec![Q_LIM; 8],
        beta_l: vec![BETA_L; 8],
        obstacles: ObstacleBarrier::none(8),
    };
    BarrierWeights::new(model, Q_DESIRED.to_vec(), WorldContext::new(Vec::new()))
}

/// Case 1 on the double integrator: `w = w*` injected, ξ(0) = ξ_0 (admissible, CONTROLLER.md §4).
pub fn paper_double_integrator(dt: f64) -> ControllerConfig {
    ControllerConfig {
        design: design(),
        weights: weights(1.0),
        reference: Reference::Setpoint(Q_DESIRED.to_vec()),
        vehicle: None,
        dt,
        xi0: XI_0.to_vec(),
        inject_worst_case: true,
        xi_integrator: crate::XiIntegrator::default(),
        filter: None,
        station: None,
        tip: None,
        fallback: None,
        potential: None,
        mpc: None,
    }
}

/// Case 2 on the AIAUV: `M̂ = 0.5 M`, `D̂ = 0.5 D`, no injected disturbance, `z_g = -r/2`.
pub fn paper_case2(dt: f64) -> ControllerConfig {
    ControllerConfig {
        vehicle: Some(VehicleModel {
            vehicle: Vehicle::paper(-0.5 * aiauv_model::PAPER_LINK_RADIUS),
            inertia_estimate: 0.5,
            drag_estimate: 0.5,
            thrust: Vec::new(),
        }),
        inject_worst_case: false,
        ..paper_double_integrator(dt)
    }
}

/// Case 2 among `obstacles` (capsule links of radius 0.085 m; the obstacles monitored, without
/// barrier weights) with the safety filter: physical limits, torques within 150 N·m and, given
/// `max_force` (N), every thruster an input of the filter too, within that force.
pub fn paper_case2_filtered(
    dt: f64,
    obstacles: &[aiauv_model::geometry::Shape],
    max_force: Option<f64>,
) -> ControllerConfig {
    let mut cfg = paper_case2(dt);
    let m = cfg
        .vehicle
        .as_ref()
        .map_or(0, |v| v.vehicle.thrusters.len());
    cfg.weights.model_mut().obstacles = ObstacleBarrier {
        weights: vec![0.0; obstacles.len()],
        beta_o: vec![0.0; 8],
        links: (0..9).collect(),
        shape: aiauv_model::LinkShape::Capsule,
        radii: vec![0.085; 9],
    };
    cfg.weights.context.obstacles = obstacles.to_vec();
    let mut filter = crate::FilterConfig::new(vec![PHYSICAL_LIMIT; 8]);
    filter.torque_limit = Some(vec![150.0; 8]);
    filter.thrusters = max_force.map(|f| crate::filter::ThrusterInputs {
        max_force: vec![f; m],
        weight: crate::filter::ThrusterInputs::DEFAULT_WEIGHT,
    });
    cfg.filter = Some(filter);
    cfg
}

/// Case 2 with station-keeping: the base held at the origin, level, by the paper's seven
/// thrusters (each within `max_force`, N) through the QP allocation, with the gains of
/// [`crate::station::StationConfig::hold`].
pub fn paper_case2_station(dt: f64, max_force: f64) -> ControllerConfig {
    let cfg = paper_case2(dt);
    let m = cfg
        .vehicle
        .as_ref()
        .map_or(0, |v| v.vehicle.thrusters.len());
    ControllerConfig {
        station: Some(crate::station::StationConfig::hold(
            [0.0; 3],
            [1.0, 0.0, 0.0, 0.0],
            vec![max_force; m],
        )),
        ..cfg
    }
}

/// An open configuration: the paper's `q(0)` with joints 3 and 5 at 1.2 rad, off their limits
/// (the centre of the tracking built-in).
pub const Q_OPEN: [f64; 8] = [
    FRAC_PI_4, FRAC_PI_6, 1.2, FRAC_PI_6, 1.2, FRAC_PI_6, FRAC_PI_4, FRAC_PI_6,
];

/// [`paper_case2_station`] with a tip task from [`Q_OPEN`]: the tip moved 0.3 m along the world
/// x axis and 0.2 m down from where it starts (the base at the origin), in one 10 s segment,
/// the redundancy resolved towards `Q_OPEN`, the joints within 0.98 of the physical limit.
pub fn paper_case2_tip(dt: f64, max_force: f64) -> ControllerConfig {
    let cfg = paper_case2_station(dt, max_force);
    let chain = &cfg.weights.model.chain;
    let start = crate::tip::tip_in_world(chain, &Q_OPEN, &[0.0; 3], &[1.0, 0.0, 0.0, 0.0]);
    let goal = [start[0] + 0.3, start[1], start[2] - 0.2];
    ControllerConfig {
        tip: Some(crate::tip::TipTaskConfig {
            path: vec![start, goal],
            segment_time: 10.0,
            q_rest: Q_OPEN.to_vec(),
            limits: vec![0.98 * PHYSICAL_LIMIT; 8],
            damping: 0.05,
        }),
        reference: Reference::Setpoint(Q_OPEN.to_vec()),
        ..cfg
    }
}

/// A measurement `(q, q̇)` near the paper's goal and a ξ beside its error state, where ξ̇ is
/// not stiff: the state the component tests drive the controller from.
pub fn near_goal() -> ([f64; 8], [f64; 8], Vec<f64>) {
    let mut q = Q_DESIRED;
    let mut qdot = [0.0; 8];
    for i in 0..8 {
        q[i] += 0.05 * ((i as f64) * 0.9).sin();
        qdot[i] = 0.02 * ((i as f64) * 1.3).cos();
    }
    let mut xi: Vec<f64> = (0..8).map(|i| q[i] - Q_DESIRED[i] + 0.01).collect();
    xi.extend(qdot.iter().map(|v| v - 0.01));
    (q, qdot, xi)
}
