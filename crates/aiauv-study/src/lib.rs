//! # aiauv-study — studies over aiauv simulations
//!
//! What is run many times over [`aiauv_sim`]'s single run, each a module:
//!
//! ```text
//! scenes (random scene families) ─► compare (every avoidance method on the same scenes)
//!                                └► sweep (Monte Carlo over a study file, sharded, merged)
//! reproduce (the paper's three cases against its claims)   fuzzing (the input contract)
//! ```
//!
//! The simulation core knows none of these; they call [`aiauv_sim::run`] (or prepare a
//! scenario once and run it) and read its typed outcome.
//!
//! ```
//! use aiauv_study::{compare::compare_template, scenes::random_scene};
//! let template = compare_template();
//! let scene = random_scene(&template, 7, 0).expect("the comparison's template makes scenes");
//! // Seeded: scene 0 of stream 7 is the same scene on every machine.
//! assert_eq!(scene, random_scene(&template, 7, 0).unwrap());
//! assert!(!scene.obstacles.is_empty());
//! ```

pub mod compare;
pub mod fuzzing;
mod reproduce;
pub mod scenes;
pub mod sweep;

pub use reproduce::{Claim, Reproduction, claims_markdown, reproduce};
