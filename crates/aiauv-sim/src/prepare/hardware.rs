//! The `[hardware]` section, validated.

use super::PlantChoice;
use super::problems::{Bound, Problems, num};
use crate::closed_loop::{ActuatorConfig, Hardware, SensorConfig};
use crate::spec::{Scenario, VelocitySource};

/// Reads and checks `[hardware]` (none: the ideal instruments).
pub(super) fn hardware(s: &Scenario, plant: &PlantChoice, p: &mut Problems) -> Option<Hardware> {
    let h = s.hardware.as_ref()?;
    let sim = &s.simulation;
    if sim.controller_rate.is_none() {
        p.push(
            "hardware",
            "sensors and actuators belong to a sampled-data run: set simulation.controller_rate",
        );
        return None;
    }
    check_values(h, sim.t_end, p);
    check_actuators(s, h, plant, p);
    Some(Hardware {
        sensors: SensorConfig {
            seed: h.seed,
            encoder_resolution: h.encoder_resolution,
            encoder_noise: h.encoder_noise,
            differentiated: h.joint_velocity == VelocitySource::Differentiated,
            joint_velocity_noise: h.joint_velocity_noise,
            base_position_noise: h.base_position_noise,
            base_attitude_noise: h.base_attitude_noise,
            base_velocity_noise: h.base_velocity_noise,
            base_rate_noise: h.base_rate_noise,
            base_period: h.base_rate.map(|r| 1.0 / r),
            base_latency: h.base_latency,
        },
        actuators: ActuatorConfig {
            delay: h.computation_delay,
            torque_time_constant: h.torque_time_constant,
            thruster_time_constant: h.thruster_time_constant,
            thruster_rate_limit: h.thruster_rate_limit.unwrap_or(f64::INFINITY),
        },
    })
}

/// `hardware.{field} = v` refused by `bound` (its unit in the message), if it is.
fn check_value(p: &mut Problems, field: &str, v: f64, bound: Bound, unit: &str) {
    if let Some(why) = bound.refuses(v, unit) {
        p.push(format!("hardware.{field}"), format!("= {} {why}", num(v)));
    }
}

/// Every noise, resolution, latency, delay, time constant and rate within its bounds.
fn check_values(h: &crate::spec::HardwareSpec, t_end: f64, p: &mut Problems) {
    let mut check =
        |field: &str, v: f64, bound: Bound, unit: &str| check_value(p, field, v, bound, unit);
    let nonneg = Bound::NonNegative;
    check("encoder_resolution", h.encoder_resolution, nonneg, "");
    check("encoder_noise", h.encoder_noise, nonneg, "");
    check("joint_velocity_noise", h.joint_velocity_noise, nonneg, "");
    check("base_position_noise", h.base_position_noise, nonneg, "");
    check("base_attitude_noise", h.base_attitude_noise, nonneg, "");
    check("base_velocity_noise", h.base_velocity_noise, nonneg, "");
    check("base_rate_noise", h.base_rate_noise, nonneg, "");
    let in_run = Bound::NonNegativeUpTo(t_end);
    check(
        "base_latency",
        h.base_latency,
        in_run,
        " s (simulation.t_end)",
    );
    check(
        "computation_delay",
        h.computation_delay,
        in_run,
        " s (simulation.t_end)",
    );
    check("torque_time_constant", h.torque_time_constant, nonneg, "");
    check(
        "thruster_time_constant",
        h.thruster_time_constant,
        nonneg,
        "",
    );
    if let Some(r) = h.base_rate {
        let fastest = Bound::PositiveUpTo(super::perception::MAX_RATE);
        check("base_rate", r, fastest, " Hz");
    }
}

/// The thrusters' rate limit and lag (which need thrusters), and no time constant so short it
/// makes the run stiff.
fn check_actuators(
    s: &Scenario,
    h: &crate::spec::HardwareSpec,
    plant: &PlantChoice,
    p: &mut Problems,
) {
    if let Some(r) = h.thruster_rate_limit {
        check_value(p, "thruster_rate_limit", r, Bound::Positive, "");
        if !(h.thruster_time_constant > 0.0) {
            p.push(
                "hardware.thruster_rate_limit",
                format!(
                    "= {} N/s limits the rate of the thrusters' lag: set hardware.thruster_time_constant > 0",
                    num(r)
                ),
            );
        }
    }
    let thrusters = match plant {
        PlantChoice::Aiauv { .. } => s.vehicle.thrusters.len(),
        PlantChoice::DoubleIntegrator => 0,
    };
    if h.thruster_time_constant > 0.0 && thrusters == 0 {
        p.push(
            "hardware.thruster_time_constant",
            format!(
                "= {} s needs thrusters: plant.model = \"aiauv\" and [[vehicle.thrusters]]",
                num(h.thruster_time_constant)
            ),
        );
    }
    let stiff = |tau: f64| tau > 0.0 && tau < 1e-6;
    for (field, tau) in [
        ("torque_time_constant", h.torque_time_constant),
        ("thruster_time_constant", h.thruster_time_constant),
    ] {
        if stiff(tau) {
            p.push(
                format!("hardware.{field}"),
                format!("= {} s must be 0 (none) or at least 1e-6 s", num(tau)),
            );
        }
    }
}
