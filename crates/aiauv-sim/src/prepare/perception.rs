//! The `[perception]` section, validated.

use super::problems::{Bound, Problems, num};
use crate::closed_loop::PerceptionConfig;
use crate::spec::Scenario;

/// The fastest sensor (Hz): the sonar (`perception.rate`) and the base's pose sensor
/// (`hardware.base_rate`), as the fastest controller. Readings are taken at the controller's
/// calls, so a faster sensor only skips ticks.
pub const MAX_RATE: f64 = 1e6;

/// The most sonar ticks of a warm-up: each is a detection fused into the tracker before the run.
pub const MAX_WARM_UP_TICKS: f64 = 1e6;

/// Reads and checks `[perception]` (none: the controller is handed the true obstacles).
pub(super) fn perception(s: &Scenario, p: &mut Problems) -> Option<PerceptionConfig> {
    let c = s.perception.as_ref()?;
    let sim = &s.simulation;
    if sim.controller_rate.is_none() {
        p.push(
            "perception",
            "obstacle detections belong to a sampled-data run: set simulation.controller_rate",
        );
        return None;
    }
    let mut check = |field: &str, v: f64, bound: Bound, unit: &str| {
        if let Some(why) = bound.refuses(v, unit) {
            p.push(format!("perception.{field}"), format!("= {} {why}", num(v)));
        }
    };
    check("rate", c.rate, Bound::PositiveUpTo(MAX_RATE), " Hz");
    check("position_noise", c.position_noise, Bound::Positive, "");
    check(
        "latency",
        c.latency,
        Bound::NonNegativeUpTo(sim.t_end),
        " s (simulation.t_end)",
    );
    check("process_noise", c.process_noise, Bound::Positive, "");
    check(
        "initial_speed_sigma",
        c.initial_speed_sigma,
        Bound::Positive,
        "",
    );
    check("k_sigma", c.k_sigma, Bound::NonNegative, "");
    check("max_inflation", c.max_inflation, Bound::NonNegative, "");
    check("warm_up", c.warm_up, Bound::NonNegative, "");
    if let Some(r) = c.range {
        check("range", r, Bound::Positive, "");
    }
    let ticks = c.warm_up * c.rate;
    // Only for a rate that is itself valid (a bad rate is its own problem).
    if c.warm_up.is_finite() && c.rate <= MAX_RATE && ticks > MAX_WARM_UP_TICKS {
        p.push(
            "perception.warm_up",
            format!(
                "= {} s at perception.rate = {} Hz is {ticks:.3e} sonar ticks before t = 0; a \
                 warm-up has at most {MAX_WARM_UP_TICKS:.0e} ({} s at this rate)",
                num(c.warm_up),
                num(c.rate),
                num(MAX_WARM_UP_TICKS / c.rate)
            ),
        );
    }
    if !(c.dropout >= 0.0 && c.dropout < 1.0) {
        p.push(
            "perception.dropout",
            format!("= {} must be a probability in [0, 1)", num(c.dropout)),
        );
    }
    Some(PerceptionConfig {
        seed: c.seed,
        period: 1.0 / c.rate,
        position_noise: c.position_noise,
        latency: c.latency,
        dropout: c.dropout,
        range: c.range.unwrap_or(f64::INFINITY),
        process_noise: c.process_noise,
        initial_speed_sigma: c.initial_speed_sigma,
        k_sigma: c.k_sigma,
        velocity_horizon: s.filter.as_ref().map_or(0.0, |f| velocity_horizon(f.alpha)),
        max_inflation: c.max_inflation,
        warm_up: c.warm_up,
    })
}

/// `T_v = (α₁+α₂)/(α₁α₂)` (s) of the filter's contact rows (0 for an α the filter refuses).
fn velocity_horizon([a1, a2]: [f64; 2]) -> f64 {
    if a1 > 0.0 && a2 > 0.0 && a1.is_finite() && a2.is_finite() {
        (a1 + a2) / (a1 * a2)
    } else {
        0.0
    }
}
