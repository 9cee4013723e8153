//! `[potential]`: the artificial potential field (Khatib 1986), the classical avoidance baseline.

use serde::{Deserialize, Serialize};

/// `[potential]`: the repulsive command of the FIRAS potential `U = ½ η (1/ρ − 1/ρ₀)²` of every
/// (obstacle, link) pair within `ρ₀`, added to `u*` ([`aiauv_control::potential`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PotentialSpec {
    /// `η` (rad/s² · m³): the gain.
    pub gain: f64,
    /// `ρ₀` (m): the influence distance.
    pub range: f64,
    /// Clearance (m) the field measures `ρ` from (0: the surfaces).
    #[serde(default)]
    pub clearance: f64,
}
