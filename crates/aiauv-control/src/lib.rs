//! # aiauv-control — the controller a vehicle runs
//!
//! The mixed H2/H∞ game controller of *Collision Avoidance using Mixed H2/H∞ Control for an
//! Articulated Intervention-AUV* as a component with a fixed-rate `update(measurements) ->
//! torques` ([`Controller`]), shaped like a ros2_control controller: built once, then called at a
//! fixed period `dt` with what the vehicle measures (joint angles and rates, base pose and twist,
//! obstacles now), it returns the joint torques of the feedback linearisation (41) with the
//! controller's estimates. It owns the dynamic extension ξ of (9)–(11) and its discretisation.
//!
//! The pieces: the performance weights (46) with their barriers ([`BarrierWeights`]); the joint
//! reference, setpoint or trajectory ([`Reference`]); the one description of every barrier
//! margin ([`MarginLayout`], [`MarginValues`]). The crate knows no simulator and does no I/O.
//!
//! ```
//! use aiauv_control::{Controller, ControllerConfig, Measurement, XiIntegrator, fixtures};
//! let config = ControllerConfig {
//!     xi_integrator: XiIntegrator::Euler { substeps: 1 },
//!     ..fixtures::paper_double_integrator(1e-3)
//! };
//! let mut c = Controller::new(config, &[]).unwrap();
//! let (q, qdot) = ([0.5; 8], [0.0; 8]);
//! let xi0 = c.xi().to_vec();
//! let a = c.update(0.0, &Measurement::joints(&q, &qdot)).unwrap().to_vec();
//! // A double integrator's command is the acceleration u* + w* (the paper's case 1 injects the
//! // worst-case w*; a setpoint has no feed-forward).
//! for i in 0..8 {
//!     assert_eq!(a[i], c.u_star()[i] + c.w_star()[i]);
//! }
//! // One explicit Euler step of (11) over dt = 1 ms, the measurement held.
//! for i in 0..16 {
//!     assert_eq!(c.xi()[i], xi0[i] + 1e-3 * c.xi_dot()[i]);
//! }
//! ```

pub mod allocation;
mod controller;
mod error;
pub mod filter;
mod filter_inputs;
pub mod fixtures;
mod margins;
pub mod mpc;
pub mod potential;
pub mod qp;
mod reference;
pub mod station;
pub mod tip;
pub mod tracker;
mod weights;

pub use controller::{
    Controller, ControllerConfig, Fallback, Measurement, ObstacleState, UpdateStatus, VehicleModel,
    XiIntegrator,
};
pub use error::ControlError;
pub use filter::{FilterConfig, FilterReport, SLACK_CLASSES, SafetyFilter};
pub use margins::{
    BarrierCache, BarrierModel, BarrierWeights, Located, MarginEvent, MarginId, MarginLayout,
    MarginName, MarginValues,
};
pub use mpc::{Mpc, MpcConfig};
pub use potential::{PotentialConfig, PotentialField};
pub use reference::Reference;
pub use tracker::{Estimate, Inflation, TrackRefusal, Tracker, TrackerConfig, UpdateOutcome};
