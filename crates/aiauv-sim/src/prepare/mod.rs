//! From a scenario to the validated, typed objects of a run, checking every field on the way
//! and reporting every problem at once. Nothing of the raw scenario is kept.

mod avoidance;
mod chain;
mod controller;
mod current;
mod hardware;
mod intervention;
mod output;
mod perception;
mod problems;
mod simulation;
mod vehicle;
pub(crate) mod world;

pub use world::least_obstacle_clearance;

use crate::PlantChoice;
pub use intervention::{INITIAL_BASE, REACH_TOLERANCE, TIP_LIMIT_FRACTION};
pub use simulation::{CSV_BYTES_PER_VALUE, Estimate, HeldMethod, MAX_HELD_STEPS, SimSettings};
pub(crate) use world::configuration_problem;

use crate::record::Columns;
use crate::spec::{DisturbanceMode, Scenario};
use crate::{ScenarioError, World};
use aiauv_control::{
    BarrierModel, BarrierWeights, ControlError, Controller, ControllerConfig, Reference,
    VehicleModel,
};
use aiauv_model::{Chain, SelfCollision, Vehicle, WorldContext};
use chain::{chain_and_collision, check_configurations, goal, limits, sizes};
use h2hinf::GameController;
use output::{columns, output_size};
use problems::Problems;

/// Constraints of the trajectory-constrained ξ(0) search on the predicted run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictSettings {
    /// Horizon (s).
    pub horizon: f64,
    /// Clearance (m) every pole must keep.
    pub clearance: f64,
    /// Largest joint torque (N·m) the predicted run may ask for.
    pub max_torque: Option<f64>,
}

/// How ξ(0) is chosen.
#[derive(Debug, Clone, PartialEq)]
pub enum XiMode {
    /// ξ(0) as given.
    Fixed(Vec<f64>),
    /// The nearest admissible point to ξ_0.
    Search {
        /// ξ_0.
        from: Vec<f64>,
        /// Evaluation budget.
        max_evaluations: usize,
        /// Wall-clock budget (s).
        max_seconds: f64,
        /// Constraints on the predicted run, if any.
        predict: Option<PredictSettings>,
    },
}

/// A validated scenario, ready to run: typed values only.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// Scenario name.
    pub name: String,
    /// Number of joints.
    pub n: usize,
    /// The vehicle (for the plant, the controller's estimates and export).
    pub vehicle: Vehicle,
    /// The simulated plant.
    pub plant: PlantChoice,
    /// `M̂ = s_M M`.
    pub inertia_estimate: f64,
    /// `D̂ = s_D D`.
    pub drag_estimate: f64,
    /// The game controller (owning the barrier weights at t = 0), for the ξ(0) search.
    pub game: GameController<BarrierWeights>,
    /// The joint reference.
    pub reference: Reference,
    /// The obstacles and their motion.
    pub world: World,
    /// `q(0)`.
    pub q0: Vec<f64>,
    /// `q̇(0)`.
    pub qdot0: Vec<f64>,
    /// Physical joint limits.
    pub physical_limit: Vec<f64>,
    /// ξ(0) choice.
    pub xi: XiMode,
    /// Integration and output.
    pub sim: SimSettings,
    /// Disturbance.
    pub disturbance: DisturbanceMode,
    /// The safety filter's settings, if any.
    pub filter: Option<aiauv_control::FilterConfig>,
    /// The potential field's settings, if any.
    pub potential: Option<aiauv_control::PotentialConfig>,
    /// The MPC's settings, if any.
    pub mpc: Option<aiauv_control::MpcConfig>,
    /// Station-keeping of the base, if any.
    pub station: Option<aiauv_control::station::StationConfig>,
    /// The tip task, if any (the reference is then `q_d(0)` of its inverse kinematics, held:
    /// the controller computes `q_d(t)` from the task).
    pub tip: Option<aiauv_control::tip::TipTaskConfig>,
    /// The tip task's distance to the goal counted as reached (m), for the summary.
    pub tip_tolerance: f64,
    /// The trajectory's columns.
    pub columns: Columns,
    /// What the run will write and hold, estimated.
    pub estimate: simulation::Estimate,
    /// The sensors and actuators of a sampled-data run (`[hardware]`; none: ideal).
    pub hardware: Option<crate::closed_loop::Hardware>,
    /// The obstacle detections and tracker of a sampled-data run (`[perception]`; none: the
    /// controller is handed the true obstacles).
    pub perception: Option<crate::closed_loop::PerceptionConfig>,
}

impl Prepared {
    /// The barrier weights (at t = 0).
    pub fn weights(&self) -> &BarrierWeights {
        self.game.weights()
    }

    /// `q_d(0)`.
    pub fn q_d0(&self) -> Vec<f64> {
        self.weights().q_d.clone()
    }

    /// `x(0) = [q(0) - q_d(0); q̇(0) - q̇_d(0)]`.
    pub fn x0(&self) -> Vec<f64> {
        let n = self.n;
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        self.reference.eval(0.0, &mut q, &mut qd, &mut qdd);
        let mut x = vec![0.0; 2 * n];
        for i in 0..n {
            x[i] = self.q0[i] - q[i];
            x[n + i] = self.qdot0[i] - qd[i];
        }
        x
    }

    /// The controller component with ξ(0) = `xi0`, called every `period` seconds.
    ///
    /// # Errors
    /// What [`Controller::new`] refuses (a ξ(0) of the wrong length, say).
    pub fn controller(&self, xi0: &[f64], period: f64) -> Result<Controller, ControlError> {
        let vehicle = match self.plant {
            PlantChoice::DoubleIntegrator => None,
            PlantChoice::Aiauv { ref thrust, .. } => Some(VehicleModel {
                vehicle: self.vehicle.clone(),
                inertia_estimate: self.inertia_estimate,
                drag_estimate: self.drag_estimate,
                thrust: thrust.clone(),
            }),
        };
        let config = ControllerConfig {
            design: self.game.design().clone(),
            weights: self.game.weights().clone(),
            reference: self.reference.clone(),
            vehicle,
            dt: period,
            xi0: xi0.to_vec(),
            inject_worst_case: self.disturbance == DisturbanceMode::WorstCase,
            xi_integrator: self.sim.xi_integrator,
            filter: self.filter.clone(),
            station: self.station.clone(),
            tip: self.tip.clone(),
            fallback: self.sim.fallback,
            potential: self.potential,
            mpc: self.mpc.clone(),
        };
        Controller::new(config, &self.world.names())
    }
}

/// A scenario refused for one reason.
fn invalid(field: &str, message: impl ToString) -> ScenarioError {
    ScenarioError::Invalid(vec![crate::FieldProblem {
        field: field.into(),
        message: message.to_string(),
    }])
}

/// The barrier weights (44)–(51) of the run, at the reference's `q_d(0)` and the world at t = 0.
fn barrier_weights(
    (chain, collision): (Chain, SelfCollision),
    q_lim: Vec<f64>,
    q_d0: Vec<f64>,
    parts: controller::WeightParts,
    q1: h2hinf::BlockDiag,
    obstacles: aiauv_model::ObstacleBarrier,
    world: &World,
) -> BarrierWeights {
    let model = BarrierModel {
        chain,
        alpha: parts.alpha,
        q1,
        q212: parts.q212,
        q222: parts.q222,
        collision,
        beta_c: parts.beta_c,
        q_lim,
        beta_l: parts.beta_l,
        obstacles,
    };
    BarrierWeights::new(model, q_d0, WorldContext::new(world.shapes(0.0)))
}

/// Every section of a scenario read on its own, each problem into the list (what one needs of
/// another is passed along: the joint axes, the vehicle, the plant, the physical limits); what
/// needs several of them together is [`prepare`]'s.
struct Sections {
    n: usize,
    vehicle: Option<Vehicle>,
    chain: Option<(Chain, SelfCollision)>,
    q0: Vec<f64>,
    qdot0: Vec<f64>,
    q_d: Vec<f64>,
    reference: Reference,
    q_lim: Vec<f64>,
    phys: Vec<f64>,
    parts: controller::WeightParts,
    design: Option<h2hinf::Design>,
    xi: XiMode,
    plant: PlantChoice,
    sim: SimSettings,
    filter: Option<aiauv_control::FilterConfig>,
    potential: Option<aiauv_control::PotentialConfig>,
    mpc: Option<aiauv_control::MpcConfig>,
    station: Option<aiauv_control::station::StationConfig>,
    hardware: Option<crate::closed_loop::Hardware>,
    perception: Option<crate::closed_loop::PerceptionConfig>,
}

fn sections(s: &Scenario, p: &mut Problems) -> Sections {
    let axes = vehicle::joint_axes(s, p);
    let n = s.vehicle.link_lengths.len().saturating_sub(1).max(1);
    let vehicle = vehicle::build_vehicle(&s.vehicle, &axes, p);
    let chain = chain_and_collision(s, &axes, vehicle.as_ref(), p);
    let (q0, qdot0, q_d) = goal(s, n, p);
    let reference = controller::reference(s, &q_d, p);
    let (q_lim, phys) = limits(s, n, p);
    let parts = controller::weights(s, n, p);
    let design = controller::design(s, n, &parts, p);
    let xi = controller::xi(s, n, p);
    let current = current::current(s, p);
    let plant = vehicle::plant(s, vehicle.as_ref(), current, p);
    let sim = simulation::settings(s, p);
    let filter = avoidance::filter(s, &phys, &plant, p);
    let potential = avoidance::potential(s, p);
    let mpc = avoidance::mpc(s, &phys, &plant, p);
    let station = intervention::station(s, vehicle.as_ref(), p);
    let hardware = hardware::hardware(s, &plant, p);
    let perception = perception::perception(s, p);
    Sections {
        n,
        vehicle,
        chain,
        q0,
        qdot0,
        q_d,
        reference,
        q_lim,
        phys,
        parts,
        design,
        xi,
        plant,
        sim,
        filter,
        potential,
        mpc,
        station,
        hardware,
        perception,
    }
}

/// Validates a scenario and builds its run objects. Every problem found is reported at once.
///
/// # Errors
/// [`ScenarioError::Invalid`] listing each invalid field with its value and what would be valid.
pub fn prepare(s: &Scenario) -> Result<Prepared, ScenarioError> {
    let mut p = Problems(Vec::new());
    sizes(s, &mut p);
    if !p.0.is_empty() {
        // Without a sound number of links every per-joint field would only repeat it.
        return Err(ScenarioError::Invalid(p.0));
    }
    let sec = sections(s, &mut p);
    let q1 = sec.parts.q1.clone();
    let (Some(vehicle), Some((chain, collision)), Some(design), Some(q1), true) =
        (sec.vehicle, sec.chain, sec.design, q1, p.0.is_empty())
    else {
        return Err(ScenarioError::Invalid(p.0));
    };
    let beta_o = sec.parts.beta_o.clone();
    let Some((obstacles, barrier)) = world::build_obstacles(s, &vehicle, beta_o, &mut p) else {
        return Err(ScenarioError::Invalid(p.0));
    };
    let base0 = (sec.station.as_ref()).map_or(intervention::INITIAL_BASE, |c| {
        (c.hold_position, c.hold_orientation)
    });
    let tip = intervention::tip(s, &chain, &sec.q0, &sec.q_d, &sec.phys, base0, &mut p);
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid(p.0));
    }
    let (tip, reference) = match tip {
        Some((task, q_d0)) => (Some(task), Reference::Setpoint(q_d0)),
        None => (None, sec.reference),
    };
    let n = sec.n;
    let (mut q_d0, mut v, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.eval(0.0, &mut q_d0, &mut v, &mut a);
    let world = World::new(obstacles);
    let pair = (chain, collision);
    let weights = barrier_weights(pair, sec.q_lim, q_d0, sec.parts, q1, barrier, &world);
    let (obstacles, t_end, phys) = (world.obstacles(), sec.sim.t_end, sec.phys);
    check_configurations(&weights, obstacles, &sec.q0, &sec.xi, &phys, t_end, &mut p);
    if !p.0.is_empty() {
        return Err(ScenarioError::Invalid(p.0));
    }
    let game = GameController::new(design, weights).map_err(|e| invalid("controller", e))?;
    let columns = columns(
        s,
        &game,
        &world,
        (&sec.plant, &reference),
        (sec.filter.as_ref(), sec.station.as_ref(), tip.is_some()),
        sec.hardware.as_ref(),
    );
    let estimate = output_size(s, &columns, vehicle.links.len(), &world, &mut p)?;
    Ok(Prepared {
        name: s.name.clone(),
        n,
        vehicle,
        plant: sec.plant,
        inertia_estimate: s.plant.inertia_estimate,
        drag_estimate: s.plant.drag_estimate,
        game,
        reference,
        world,
        q0: sec.q0,
        qdot0: sec.qdot0,
        physical_limit: phys,
        xi: sec.xi,
        sim: sec.sim,
        disturbance: s.simulation.disturbance,
        columns,
        filter: sec.filter,
        potential: sec.potential,
        mpc: sec.mpc,
        station: sec.station,
        tip,
        tip_tolerance: s.tip.as_ref().map_or(0.0, |t| t.tolerance),
        estimate,
        hardware: sec.hardware,
        perception: sec.perception,
    })
}
