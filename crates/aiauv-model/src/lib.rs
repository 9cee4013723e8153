//! # aiauv-model — the articulated intervention AUV
//!
//! The free-floating multibody model of the vehicle (Sec. III-A): rigid and added mass inside the
//! mass matrix, Kirchhoff Coriolis terms, strip-theory drag, gravity and buoyancy, thrusters
//! ([`Dynamics`]), and URDF export of its rigid part ([`urdf`]).
//!
//! Geometry of the vehicle (the kinematic chain of eq. (48)) and the barrier functions the
//! paper builds its performance weights from (Sec. III-C): the link-sphere collision function
//! (50) over a configurable list of link pairs, the joint-limit function (47), and an obstacle
//! barrier of the same shape ([`ObstacleBarrier`]), all with analytic gradients; the feedback
//! linearisation (41) ([`FeedbackLinearisation`]). The crate knows no controller and does no I/O.
//!
//! ```
//! use aiauv_model::{Chain, SelfCollision};
//! let chain = Chain::paper();
//! let collision = SelfCollision::new(&chain, &SelfCollision::PAPER_PAIRS).unwrap();
//! let mut pose = chain.new_pose();
//! chain.pose_into(&[0.0; 8], &mut pose);
//! // Straight vehicle: every pair is apart, so every margin is positive.
//! let mut margins = [0.0; 6];
//! collision.margins(&pose, &mut margins);
//! assert!(margins.iter().all(|m| *m > 0.0));
//! ```

mod barrier;
mod chain;
pub mod current;
pub mod dynamics;
mod error;
mod feedback;
pub mod geometry;
pub mod linalg;
pub mod mjcf;
mod obstacle_barrier;
mod paper;
pub mod quaternion;
pub mod spatial;
pub mod state;
pub mod urdf;
pub mod urdf_import;
mod vehicle;

pub use barrier::{LinkPair, LinkShape, SelfCollision, joint_limit, joint_limit_derivative};
pub use chain::{Chain, ChainPose, JointAxis};
pub use current::{Current, CurrentAt};
pub use dynamics::{Dynamics, DynamicsModel};
pub use error::ModelError;
pub use feedback::FeedbackLinearisation;
pub use obstacle_barrier::{LinkCore, ObstacleBarrier, WorldContext};
pub use paper::{PAPER_JOINT_AXES, PAPER_LINK_LENGTHS, PAPER_LINK_MASSES, PAPER_LINK_RADIUS};
pub use state::StateLayout;
pub use vehicle::{Effects, Hydro, Link, Thruster, Vehicle};
