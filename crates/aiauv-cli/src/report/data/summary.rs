//! The summary table of the page: every leaf of summary.json with its unit and note.

use super::SummaryRow;
use serde_json::Value;

/// Units of summary.json's keys (the last component of the path, or the whole path).
fn unit_of(path: &str, units: Option<&serde_json::Map<String, Value>>) -> String {
    // summary.json's own units table names maps of named entries without the name
    // (`obstacles.min_clearance` for `obstacles.pipe.min_clearance`).
    let parts: Vec<&str> = path.split('.').collect();
    let unnamed = match parts.as_slice() {
        ["obstacles", _, rest @ ..] => format!("obstacles.{}", rest.join(".")),
        ["min_clearance_per_pair", ..] => "min_clearance_per_pair".into(),
        _ => path.to_string(),
    };
    for key in [path, unnamed.as_str()] {
        if let Some(u) = units.and_then(|u| u.get(key)).and_then(Value::as_str) {
            return u.to_string();
        }
    }
    let parts: Vec<&str> = path.split('.').collect();
    let leaf = parts.last().copied().unwrap_or("");
    let parent = parts.iter().rev().nth(1).copied().unwrap_or("");
    let top = parts.first().copied().unwrap_or("");
    let u = match leaf {
        "t_final" | "min_clearance_time" | "time" | "wall_time_s" | "max_change_time"
        | "active_time_s" | "settle_time_1e-2" | "settle_time_1e-3" => "s",
        "final_error_norm" | "max_abs_q" | "tracking_error_late" | "final_rpy" => "rad",
        "final_velocity_norm" => "rad/s",
        "min_clearance" | "xi_min_clearance" => "m",
        "max_abs_tau" | "max_abs_tau_per_joint" => "N·m",
        "torque_saturated_time" => "s",
        "control_effort" | "w_injected_energy" | "w_seen_energy" => "rad²/s³",
        "max_change" => "rad/s²",
        "max_slack" => "m/s², rad/s², N·m",
        "rtol" | "atol" => "",
        "step" => "s",
        _ if top == "min_clearance_per_pair" => "m",
        _ if parent == "obstacles" => "m",
        _ if leaf.ends_with("_s") => "s",
        _ if leaf.ends_with("_m") => "m",
        _ if leaf.ends_with("_rad") => "rad",
        _ => "",
    };
    u.to_string()
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let p = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&p, x, out);
            }
        }
        Value::Array(a) if a.iter().any(|x| x.is_object() || x.is_array()) => {
            for (i, x) in a.iter().enumerate() {
                flatten(&format!("{prefix}.{i}"), x, out);
            }
        }
        _ => out.push((prefix.to_string(), v.clone())),
    }
}

/// The rows of the summary table: every leaf of `summary` (arrays of numbers in one row).
pub fn summary_rows(summary: &Value) -> Vec<SummaryRow> {
    let units = summary.get("units").and_then(Value::as_object);
    let notes = summary.get("notes").and_then(Value::as_object);
    let mut leaves = Vec::new();
    flatten("", summary, &mut leaves);
    leaves
        .into_iter()
        .filter(|(k, _)| !k.starts_with("units.") && !k.starts_with("notes."))
        .map(|(key, value)| SummaryRow {
            unit: unit_of(&key, units),
            note: notes
                .and_then(|n| n.get(&key))
                .and_then(Value::as_str)
                .unwrap_or_default()
                .to_string(),
            key,
            value,
        })
        .collect()
}
