//! The obstacles of a run and their motion: what the simulator knows and a sensor would measure
//! at each instant (the controller sees only [`World::states`] of the current instant).

use aiauv_control::ObstacleState;
use aiauv_model::geometry::{Obstacle, Shape};

/// The obstacles of a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct World {
    obstacles: Vec<Obstacle>,
}

impl World {
    /// A world with these obstacles.
    pub fn new(obstacles: Vec<Obstacle>) -> Self {
        Self { obstacles }
    }

    /// The obstacles.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// Their names.
    pub fn names(&self) -> Vec<String> {
        self.obstacles.iter().map(|o| o.name.clone()).collect()
    }

    /// Their shapes at `t`.
    pub fn shapes(&self, t: f64) -> Vec<Shape> {
        self.obstacles.iter().map(|o| o.at(t)).collect()
    }

    /// Shape and velocity of each obstacle at `t` into `out` (one per obstacle). Allocates
    /// nothing.
    pub fn states(&self, t: f64, out: &mut [ObstacleState]) {
        for (o, s) in self.obstacles.iter().zip(out.iter_mut()) {
            *s = ObstacleState {
                shape: o.at(t),
                velocity: o.motion.velocity(t),
                velocity_error: 0.0,
            };
        }
    }

    /// A buffer for [`World::states`].
    pub fn state_buffer(&self) -> Vec<ObstacleState> {
        self.obstacles
            .iter()
            .map(|o| ObstacleState {
                shape: o.shape,
                velocity: nalgebra::Vector3::zeros(),
                velocity_error: 0.0,
            })
            .collect()
    }
}
