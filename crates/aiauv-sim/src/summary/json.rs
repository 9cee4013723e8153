//! `summary.json`: the [`Summary`] with a unit for every quantity, numbers rounded to twelve
//! significant digits (no `20.740000000000002`), the quantities that are easy to misread
//! explained, and the wall-clock time kept apart (under `timing`, the one part that differs
//! between two runs of the same scenario).

use super::Summary;
use serde_json::{Map, Value, json};

/// Units of the quantities of `summary.json` (keys of nested objects as `outer.inner`).
pub const UNITS: &[(&str, &str)] = &[
    ("t_final", "s"),
    ("final_error_norm", "rad"),
    ("final_velocity_norm", "rad/s"),
    ("settle_time_1e-2", "s"),
    ("settle_time_1e-3", "s"),
    ("min_clearance", "m"),
    ("min_clearance_time", "s"),
    ("min_clearance_per_pair", "m"),
    ("obstacles.min_clearance", "m"),
    ("obstacles.time", "s"),
    ("xi_min_clearance", "m"),
    ("max_abs_q", "rad"),
    ("hji1_min", "1 (value of inequality 10a)"),
    ("hji2_max", "1 (value of inequality 10b)"),
    ("hji1_printed_min", "1"),
    ("hji2_printed_max", "1"),
    ("control_effort", "rad²/s³ (∫‖u‖² dt)"),
    ("w_injected_energy", "rad²/s³ (∫‖w‖² dt)"),
    ("z1_energy", "∫‖z1‖² dt"),
    ("gamma", "1"),
    ("perception.last_capped_time", "s"),
    ("perception.largest_inflation_wanted", "m"),
    ("perception.largest_inflation_used", "m"),
    ("w_seen_energy", "rad²/s³ (∫‖w‖² dt)"),
    ("l2_gain_estimate", "1"),
    ("x_energy", "∫‖x‖² dt, x = (q̃ in rad, q̇ in rad/s)"),
    ("state_gain_estimate", "1 (of mixed units, as x)"),
    ("max_abs_tau", "N·m"),
    ("max_abs_tau_per_joint", "N·m"),
    ("torque_saturated_time", "s"),
    ("command_clipped_time", "s"),
    ("max_command_excess", "[N·m, N]"),
    ("clearance_at_contact", "m"),
    ("filter.active_time_s", "s"),
    ("filter.max_change", "rad/s²"),
    ("filter.max_change_time", "s"),
    ("filter.max_slack", "[m/s², rad/s², N·m]"),
    ("filter.max_abs_thrust", "N"),
    ("station.position_max", "m"),
    ("station.position_rms", "m"),
    ("station.attitude_max", "rad"),
    ("station.attitude_rms", "rad"),
    ("station.attitude_max_deg", "°"),
    ("station.max_abs_thrust", "N"),
    ("station.thrust_impulse", "N·s (∫ Σ|f_k| dt)"),
    ("tip.goal", "m (world)"),
    ("tip.final_error", "m"),
    ("tip.rms_error", "m"),
    ("tip.max_error", "m"),
    ("tip.tolerance", "m"),
    ("tip.time_to_tolerance", "s"),
    ("final_rpy", "rad"),
    ("xi_initial", "[rad ×n, rad/s ×n]"),
    ("xi_search_distance", "1 (‖ξ(0) − ξ_0‖ over rad and rad/s)"),
    ("xi_search.predicted.margin", "m, rad or N·m (by margin)"),
    ("tracking_error_late", "rad"),
    ("xi_search.distance", "1 (as xi_search_distance)"),
    ("xi_search.xi0", "[rad ×n, rad/s ×n]"),
    ("xi_search.hji1_at_t0", "1"),
    ("xi_search.hji2_at_t0", "1"),
    ("xi_search.predicted.required", "m, rad or N·m (by margin)"),
    ("solver.rtol", "1"),
    ("solver.atol", "rad, rad/s (per state component)"),
    ("solver.step", "s"),
    ("timing.wall_time_s", "s"),
];

/// What the quantities that are easy to misread mean.
pub const NOTES: &[(&str, &str)] = &[
    (
        "settle_time_1e-2",
        "first time after which ‖q̃‖ stays below 1e-2 rad over the samples written (up to the stop when the run stopped early); null: never",
    ),
    (
        "w_injected_energy",
        "∫‖w‖² dt of the disturbance injected into the virtual input (simulation.disturbance); 0 when none is injected",
    ),
    (
        "w_seen_energy",
        "∫‖w‖² dt of the disturbance the controller's double-integrator model sees, w = q̈ − u*: the injected one plus the model mismatch (M̂ ≠ M, D̂ ≠ D)",
    ),
    (
        "l2_gain_estimate",
        "√(z1_energy / w_seen_energy) over this run. The game bounds the L2 gain by γ from a zero initial state; from x(0) ≠ 0 the bound is ∫‖z1‖² ≤ γ²∫‖w‖² plus the initial value of the game, so this ratio can exceed γ",
    ),
    (
        "state_gain_estimate",
        "√(x_energy / w_seen_energy): attenuation from the seen disturbance to the state, independent of Q1",
    ),
    (
        "hji1_min",
        "smallest HJI1 (derived form of inequality 10a) over the samples; the certificate holds where HJI1 ≥ 0",
    ),
    (
        "xi_search.hji1_at_t0",
        "HJI1 at t = 0 at the ξ(0) found (the search's constraint HJI1 ≥ 0); compare hji1_min, its smallest value over the run",
    ),
    (
        "xi_search_distance",
        "distance of ξ(0) from the search's start ξ_0 (0 when ξ(0) is given)",
    ),
    (
        "tracking_error_late",
        "largest ‖q − q_d(t)‖ over the last quarter of the run",
    ),
    (
        "station.attitude_max",
        "largest angle of Q_h⁻¹ Q, the base's rotation away from the hold attitude",
    ),
    (
        "tip.rms_error",
        "RMS over time of the distance from the tip (measured joints and base) to the moving target of the path",
    ),
    (
        "tip.time_to_tolerance",
        "first time after which the tip stays within tip.tolerance of the goal (the last waypoint); null: never",
    ),
];

/// Rounds to twelve significant digits (what a double computed through a simulation means).
fn round(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

fn round_all(v: &mut Value) {
    match v {
        Value::Number(n) => {
            if let Some(x) = n.as_f64().filter(|_| n.is_f64())
                && let Some(r) = serde_json::Number::from_f64(round(x))
            {
                *n = r;
            }
        }
        Value::Array(a) => a.iter_mut().for_each(round_all),
        Value::Object(o) => o.values_mut().for_each(round_all),
        _ => {}
    }
}

/// The JSON of `summary.json`.
pub fn summary_json(s: &Summary) -> Value {
    let mut v = serde_json::to_value(s).unwrap_or(Value::Null);
    round_all(&mut v);
    let Value::Object(mut o) = v else {
        return v;
    };
    let wall = o.remove("wall_time_s").unwrap_or(Value::Null);
    o.insert("timing".into(), json!({ "wall_time_s": wall }));
    let table = |list: &[(&str, &str)]| {
        Value::Object(
            list.iter()
                .map(|(k, u)| ((*k).to_string(), Value::String((*u).to_string())))
                .collect::<Map<_, _>>(),
        )
    };
    o.insert("units".into(), table(UNITS));
    o.insert("notes".into(), table(NOTES));
    Value::Object(o)
}

/// Numbers of `summary.json` that are counts or indices, without a unit.
pub const COUNTS: &[&str] = &[
    "max_abs_q_joint",
    "obstacles.link",
    "controller_calls",
    "degraded_calls.xi_truncated",
    "degraded_calls.game_fallback",
    "degraded_calls.filter_held",
    "perception.detections",
    "perception.capped",
    "samples",
    "solver.accepted",
    "solver.rejected",
    "solver.rhs_evals",
    "xi_search.evaluations",
    "xi_search.predictions",
];

#[cfg(test)]
mod tests {
    use super::*;

    /// `outer.inner` paths of every number (map keys of names — pairs, obstacles — dropped).
    fn number_paths(v: &Value, at: &str, named: bool, out: &mut Vec<String>) {
        match v {
            Value::Number(_) => out.push(at.to_string()),
            Value::Array(a) => a.iter().for_each(|x| number_paths(x, at, false, out)),
            Value::Object(o) => {
                for (k, x) in o {
                    let p = match (at.is_empty(), named) {
                        (true, _) => k.clone(),
                        (false, true) => at.to_string(),
                        (false, false) => format!("{at}.{k}"),
                    };
                    let names =
                        !named && ["min_clearance_per_pair", "obstacles"].contains(&p.as_str());
                    number_paths(x, &p, names, out);
                }
            }
            _ => {}
        }
    }

    #[test]
    fn every_number_has_a_unit_or_is_a_count() {
        let mut s = crate::Scenario::builtin("obstacle-moving-ball-filter").unwrap();
        s.simulation.t_end = 1.0;
        let mut searched = crate::Scenario::builtin("obstacle-moving-ball").unwrap();
        searched.simulation.t_end = 1.0;
        searched.xi.predict_horizon = Some(0.5);
        for s in [crate::Scenario::paper_case1(), s, searched] {
            let out = crate::run(&s).unwrap();
            let mut v = summary_json(&out.summary);
            let o = v.as_object_mut().unwrap();
            o.remove("units");
            o.remove("notes");
            let mut paths = Vec::new();
            number_paths(&v, "", false, &mut paths);
            for p in paths {
                assert!(
                    UNITS.iter().any(|(k, _)| *k == p) || COUNTS.contains(&p.as_str()),
                    "{}: {p} has no unit",
                    s.name
                );
            }
        }
    }

    #[test]
    fn rounding_keeps_twelve_digits_and_drops_float_noise() {
        assert_eq!(round(20.740000000000002), 20.74);
        assert_eq!(round(0.1 + 0.2), 0.3);
        assert_eq!(round(1.234_567_890_123_456e-7), 1.234_567_890_12e-7);
        assert!(round(f64::NAN).is_nan());
        assert_eq!(round(-0.0), 0.0);
    }
}
