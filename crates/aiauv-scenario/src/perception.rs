//! `[perception]`: obstacles seen by a sonar-like sensor and tracked, rather than handed over.
//! Absent, the controller of a sampled-data run is handed every obstacle's true state.

use serde::{Deserialize, Serialize};

/// `[perception]`: detections of every sphere or capsule obstacle at `rate` (position of its
/// centre plus Gaussian noise, delivered `latency` later, each lost with probability
/// `dropout`, none beyond `range` of the base), fused by a constant-velocity Kalman filter per
/// obstacle ([`aiauv_control::tracker`]); the controller and its safety filter get the estimate,
/// the obstacle's radius inflated by `k_sigma` times the tracker's position bound plus the
/// filter's `T_v` times its velocity bound, at most `max_inflation`. The noise
/// and dropouts are drawn from a ChaCha8 stream from `seed`: a rerun is bit-identical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionSpec {
    /// Seed of the detections' random stream.
    #[serde(default)]
    pub seed: u64,
    /// Detection rate (Hz).
    #[serde(default = "default_rate")]
    pub rate: f64,
    /// Standard deviation (m) of a detected position, per axis.
    #[serde(default = "default_noise")]
    pub position_noise: f64,
    /// Latency (s) from a detection to the controller.
    #[serde(default)]
    pub latency: f64,
    /// Probability that a detection is lost.
    #[serde(default)]
    pub dropout: f64,
    /// Largest distance (m) from the base origin to an obstacle's centre at which it is
    /// detected (none: any).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<f64>,
    /// Power spectral density (m²/s³) of the tracker's white-acceleration model.
    #[serde(default = "default_q")]
    pub process_noise: f64,
    /// Prior standard deviation (m/s) of an obstacle's velocity at its first detection.
    #[serde(default = "default_speed")]
    pub initial_speed_sigma: f64,
    /// The radius inflation is `k_sigma · √λ_max(P_pp)`.
    #[serde(default = "default_k")]
    pub k_sigma: f64,
    /// The largest radius inflation (m).
    #[serde(default = "default_cap")]
    pub max_inflation: f64,
    /// How long (s) the sonar has watched the scene before t = 0 (the obstacles where their
    /// motion puts them then, the base at its start).
    #[serde(default)]
    pub warm_up: f64,
}

fn default_rate() -> f64 {
    10.0
}
fn default_noise() -> f64 {
    0.01
}
fn default_q() -> f64 {
    1e-4
}
fn default_speed() -> f64 {
    1.0
}
fn default_k() -> f64 {
    3.0
}
fn default_cap() -> f64 {
    0.1
}

impl Default for PerceptionSpec {
    fn default() -> Self {
        Self {
            seed: 0,
            rate: default_rate(),
            position_noise: default_noise(),
            latency: 0.0,
            dropout: 0.0,
            range: None,
            process_noise: default_q(),
            initial_speed_sigma: default_speed(),
            k_sigma: default_k(),
            max_inflation: default_cap(),
            warm_up: 0.0,
        }
    }
}
