//! # aiauv-sim — simulations of the controller component
//!
//! The flow, one module a step, dependencies one way:
//!
//! ```text
//! spec (TOML types) ─► prepare (validated, typed Prepared) ─► xi (ξ(0) search, prediction)
//!        presets              │
//!                             ▼
//!         closed_loop (continuous | sampled-data, over aiauv_control::Controller and the plant)
//!                             │
//!                             ▼
//!         integrate (ode, monitor: typed stop reasons) ─► record (column layout) ─► summary
//! ```
//! [`run`] (in `pipeline`) composes them: prepare → ξ(0) → simulate → summarize.
//!
//! ```
//! let s = aiauv_sim::Scenario::paper_case1();
//! assert_eq!(aiauv_sim::Scenario::from_toml(&s.to_toml()).unwrap(), s);
//! ```

pub mod atomic;
pub mod closed_loop;
mod diagnose;
mod error;
mod integrate;
pub mod interrupt;
mod monitor;
pub mod ode;
pub mod outcome;
mod pipeline;
pub mod plant;
mod plant_choice;
mod prepare;
pub mod progress;
pub mod record;
mod simulate;
mod summary;
mod world;
pub mod xi;

/// The scenario schema, read everywhere in the simulator as `crate::spec`.
use aiauv_scenario as spec;

pub use aiauv_model::LinkShape;
pub use aiauv_scenario::{
    AllocationSpec, ColumnSet, CurrentSpec, GaussMarkovSpec, HardwareSpec, HeldIntegratorKind,
    PerceptionSpec, StationSpec, TipSpec, VelocitySource,
};
pub use aiauv_scenario::{BESIDE_PIPE, BUILTIN, BUILTINS, CASE2_PACE, TIP_DISTANCE};
pub use aiauv_scenario::{
    BarrierSpec, ControllerSpec, DisturbanceMode, FIELDS, FieldDoc, FilterSpec, GoalSpec,
    IntegratorKind, LinkShapeSpec, MotionSpec, MpcSpec, ObserverSpec, ObstacleSpec, PerJoint,
    PlantModel, PlantSpec, PotentialSpec, ScalarOrMatrix, Scenario, ShapeField, ShapeSpec,
    SimulationSpec, ThrusterSpec, TrajectorySpec, UncertaintySpec, VehicleSpec, WeightSpec, XiSpec,
    commented, field_doc, reference_markdown,
};
pub use aiauv_scenario::{
    OCEAN_CONTROLLER_RATE, WorldPreset, ocean_current, ocean_hardware, ocean_perception,
};
pub use closed_loop::{LoopError, PerceptionStats};
pub use diagnose::{Diagnostic, diagnose};
pub use error::{FieldProblem, RunError, ScenarioError, SearchError, SimError};
pub use pipeline::{
    RunOutput, cut_short, initial_xi, run, run_best_attempt, run_best_attempt_prepared,
    run_prepared,
};
pub use plant_choice::PlantChoice;
pub use prepare::{
    CSV_BYTES_PER_VALUE, Estimate, HeldMethod, MAX_HELD_STEPS, PredictSettings, Prepared,
    SimSettings, XiMode, prepare,
};
pub use prepare::{INITIAL_BASE, REACH_TOLERANCE, TIP_LIMIT_FRACTION, least_obstacle_clearance};
pub use record::{Columns, Trajectory};
pub use simulate::{
    DegradedCalls, Simulated, controller_for, held_steps, simulate, simulate_sampled,
};
pub use summary::{
    COUNTS, FilterSummary, NOTES, ObstacleClearance, PerceptionSummary, SolverSummary, Summary,
    UNITS, summary_json,
};
pub use world::World;
pub use xi::{
    HJI_TOL, PREDICTED_TOL, Predicted, PredictedMargin, Prediction, SearchBudget, XiSearch,
    search_xi0, search_xi0_predicted, search_xi0_within,
};
