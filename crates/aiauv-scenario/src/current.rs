//! The `[current]` section: an ocean current in the world frame (docs/current.md).

use serde::{Deserialize, Serialize};

/// `[current]`: a constant world velocity, an optional linear depth profile of its horizontal
/// components, and an optional seeded Gauss–Markov part.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurrentSpec {
    /// Water velocity at `reference_z` (m/s, world frame, z up).
    pub velocity: [f64; 3],
    /// Height (m) at which the current is `velocity`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub reference_z: f64,
    /// `∂(v_x, v_y)/∂z` (1/s): the horizontal current changes by this per metre of height.
    #[serde(default, skip_serializing_if = "is_zero2")]
    pub gradient: [f64; 2],
    /// A slowly varying part per world axis: a first-order Gauss–Markov process.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauss_markov: Option<GaussMarkovSpec>,
}

/// `[current.gauss_markov]`: `v̇ = −v / T + w` per axis, drawn on a grid from the seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaussMarkovSpec {
    /// Stationary standard deviation per world axis (m/s; 0 leaves an axis constant).
    pub sigma: [f64; 3],
    /// Time constant `T = 1/μ` (s).
    pub time_constant: f64,
    /// Seed of the draw (ChaCha8, one stream per axis).
    pub seed: u64,
    /// Grid step (s) of the draw; default `time_constant / 20`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub step: Option<f64>,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero2(v: &[f64; 2]) -> bool {
    *v == [0.0; 2]
}
