//! `[hardware]`: the sensors a sampled-data controller reads and the actuators that apply its
//! command. Every field defaults to the ideal instrument (exact, instantaneous), so a section
//! with nothing set changes nothing.

use serde::{Deserialize, Serialize};

/// Where the measured joint rates come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum VelocitySource {
    /// A rate sensor: the true `q̇` plus `joint_velocity_noise`.
    #[default]
    Measured,
    /// The backward difference of the encoder readings over one controller period (plus
    /// `joint_velocity_noise`); 0 at the first call.
    Differentiated,
}

/// `[hardware]`: sensors (joint encoders, joint rates, an INS/DVL/USBL-like base source) and
/// actuators (computation delay, joint-torque bandwidth, thruster lag and slew rate) of a
/// sampled-data run (`simulation.controller_rate`). The noise is Gaussian, one ChaCha8 stream
/// per sensor from `seed`: a rerun is bit-identical.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HardwareSpec {
    /// Seed of the sensors' random streams.
    #[serde(default)]
    pub seed: u64,
    /// Encoder resolution (rad): the reading is rounded to a multiple of it (0: none).
    #[serde(default)]
    pub encoder_resolution: f64,
    /// Standard deviation (rad) of the encoder noise, added before the rounding.
    #[serde(default)]
    pub encoder_noise: f64,
    /// `measured` (a rate sensor) or `differentiated` (encoder differences).
    #[serde(default)]
    pub joint_velocity: VelocitySource,
    /// Standard deviation (rad/s) of the joint-rate noise.
    #[serde(default)]
    pub joint_velocity_noise: f64,
    /// Standard deviation (m) of the base position noise, per axis.
    #[serde(default)]
    pub base_position_noise: f64,
    /// Standard deviation (rad) of the base attitude noise, per axis of a small rotation.
    #[serde(default)]
    pub base_attitude_noise: f64,
    /// Standard deviation (m/s) of the base linear velocity noise, per axis.
    #[serde(default)]
    pub base_velocity_noise: f64,
    /// Standard deviation (rad/s) of the base angular velocity noise, per axis.
    #[serde(default)]
    pub base_rate_noise: f64,
    /// Rate (Hz) at which the base source samples (none: at every controller call).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_rate: Option<f64>,
    /// Latency (s) from a base sample to the controller.
    #[serde(default)]
    pub base_latency: f64,
    /// Computation delay (s): a command is applied this long after the measurement it was
    /// computed from (`1 / controller_rate`: one period late).
    #[serde(default)]
    pub computation_delay: f64,
    /// Time constant (s) of the joint-torque (or, on the double integrator, acceleration)
    /// bandwidth: a first-order lag on the command (0: none).
    #[serde(default)]
    pub torque_time_constant: f64,
    /// Time constant (s) of the thrusters: a first-order lag on the thrust (0: none).
    #[serde(default)]
    pub thruster_time_constant: f64,
    /// Largest rate of change (N/s) of a thruster's force (none: no limit; needs a
    /// `thruster_time_constant`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub thruster_rate_limit: Option<f64>,
}

impl Default for HardwareSpec {
    fn default() -> Self {
        Self {
            seed: 0,
            encoder_resolution: 0.0,
            encoder_noise: 0.0,
            joint_velocity: VelocitySource::Measured,
            joint_velocity_noise: 0.0,
            base_position_noise: 0.0,
            base_attitude_noise: 0.0,
            base_velocity_noise: 0.0,
            base_rate_noise: 0.0,
            base_rate: None,
            base_latency: 0.0,
            computation_delay: 0.0,
            torque_time_constant: 0.0,
            thruster_time_constant: 0.0,
            thruster_rate_limit: None,
        }
    }
}
