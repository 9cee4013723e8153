//! # aiauv-sim — closed loops, integrators, the ξ(0) search and scenarios
//!
//! Composes the general game controller ([`h2hinf`]) with the vehicle's barrier functions
//! ([`aiauv_model`]) into the paper's simulations, described by [`Scenario`] files.
//!
//! ```
//! let s = aiauv_sim::Scenario::paper_case1();
//! assert_eq!(aiauv_sim::Scenario::from_toml(&s.to_toml()).unwrap(), s);
//! ```

mod closed_loop;
mod error;
pub mod ode;
pub mod plant;
pub mod predict;
mod prepare;
mod reproduce;
mod run;
mod scenario;
mod search;
mod weights;

pub use aiauv_model::LinkShape;
pub use closed_loop::{ClosedLoop, DoubleIntegratorLoop, LoopError, PlantLoop};
pub use error::{FieldProblem, RunError, ScenarioError, SearchError, SimError};
pub use prepare::{Prepared, XiMode, prepare};
pub use reproduce::{Claim, Reproduction, claims_markdown, reproduce};
pub use run::{
    RunOutput, Simulated, SolverSummary, Summary, Trajectory, plant_loop, predictor, run, simulate,
};
pub use scenario::{
    BUILTIN, BarrierSpec, ControllerSpec, DisturbanceMode, GoalSpec, IntegratorKind, MotionSpec,
    ObstacleSpec, PerJoint, PlantModel, PlantSpec, ScalarOrMatrix, Scenario, ShapeSpec,
    SimulationSpec, ThrusterSpec, VehicleSpec, WeightSpec, XiSpec,
};
pub use search::{
    HJI_TOL, PREDICTED_TOL, Predicted, PredictedMargin, Prediction, XiSearch, search_xi0,
    search_xi0_predicted,
};
pub use weights::{BarrierCache, BarrierWeights, ObstacleBarrier, WorldContext};
