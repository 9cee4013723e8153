//! The scenario reference: every field of a scenario file with its meaning, unit, default and
//! valid range. One table, the source of both the comments of `aiauv show` ([`commented`]) and
//! the generated `docs/scenario-reference.md` ([`reference_markdown`]).
//!
//! ```
//! let text = aiauv_scenario::Scenario::paper_case2().to_toml();
//! let shown = aiauv_scenario::commented(&text);
//! assert!(shown.lines().any(|l| l.starts_with("t_end = 30.0") && l.contains("# Final time (s)")));
//! // The comments do not change what the file says.
//! assert_eq!(aiauv_scenario::Scenario::from_toml(&shown).unwrap(), aiauv_scenario::Scenario::paper_case2());
//! ```

mod fields;

pub use crate::field_table::FieldDoc;

pub use fields::FIELDS;

/// The field at `path` (array indices dropped).
pub fn field_doc(path: &str) -> Option<&'static FieldDoc> {
    let mut p = String::with_capacity(path.len());
    let mut skip = false;
    for c in path.chars() {
        match c {
            '[' => skip = true,
            ']' => skip = false,
            _ if !skip => p.push(c),
            _ => {}
        }
    }
    FIELDS.iter().find(|f| f.path == p)
}

fn comment(d: &FieldDoc) -> String {
    let unit = match d.unit {
        "" | "1" => String::new(),
        u => format!(" ({u})"),
    };
    format!("# {}{unit}; {}", d.meaning, d.valid)
}

/// A scenario's TOML with a comment at the end of every key line: its meaning, unit and valid
/// values. The comments change nothing of what the file says.
pub fn commented(text: &str) -> String {
    let mut table = String::new();
    let mut out = String::with_capacity(text.len() * 2);
    for line in text.lines() {
        let t = line.trim();
        if t.starts_with('[') {
            table = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
            out.push_str(line);
        } else if let Some((key, _)) = t.split_once(" = ").filter(|_| !t.starts_with('#')) {
            let path = if table.is_empty() {
                key.trim().to_string()
            } else {
                format!("{table}.{}", key.trim())
            };
            out.push_str(line);
            if let Some(d) = field_doc(&path) {
                out.push_str("  ");
                out.push_str(&comment(d));
            }
        } else {
            out.push_str(line);
        }
        out.push('\n');
    }
    out
}

/// The scenario reference in Markdown: one table per section.
pub fn reference_markdown() -> String {
    let mut s = String::from(
        "# Scenario reference\n\n\
         Every field of a scenario file (`aiauv show NAME` prints a complete one, with these \
         meanings as comments; `aiauv validate FILE` checks one). Generated from the table in \
         `crates/aiauv-scenario/src/reference/fields.rs` (the shapes' entries beside the shapes, in \
         `crates/aiauv-scenario/src/world.rs`) by `cargo run -p aiauv-cli -- reference`; a \
         test keeps it current. `[[vehicle.thrusters]]` and `[[obstacles]]` are arrays of \
         tables (one block per thruster or obstacle); \"per joint\" fields take one number for \
         every joint or a list of one per joint (n joints = links − 1).\n",
    );
    let mut section = "";
    for d in FIELDS {
        let sec = match d.path.split_once('.') {
            Some((head, _)) => head,
            None => "(top level)",
        };
        if sec != section {
            section = sec;
            s.push_str(&format!(
                "\n## `{sec}`\n\n| field | meaning | unit | default | valid |\n|---|---|---|---|---|\n"
            ));
        }
        let cell = |x: &str| x.replace('|', "\\|");
        s.push_str(&format!(
            "| `{}` | {} | {} | {} | {} |\n",
            d.path,
            cell(d.meaning),
            cell(d.unit),
            cell(d.default),
            cell(d.valid)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Paths of every key of a TOML text (indices dropped).
    fn keys(text: &str) -> Vec<String> {
        fn walk(v: &toml::Value, at: &str, out: &mut Vec<String>) {
            match v {
                toml::Value::Table(t) => {
                    for (k, x) in t {
                        let p = if at.is_empty() {
                            k.clone()
                        } else {
                            format!("{at}.{k}")
                        };
                        let inner = matches!(x, toml::Value::Table(_))
                            || matches!(x, toml::Value::Array(a) if a.first().is_some_and(|e| e.is_table()));
                        if !inner {
                            out.push(p.clone());
                        }
                        walk(x, &p, out);
                    }
                }
                toml::Value::Array(a) => a
                    .iter()
                    .filter(|e| e.is_table())
                    .for_each(|e| walk(e, at, out)),
                _ => {}
            }
        }
        let mut out = Vec::new();
        walk(&toml::from_str(text).unwrap(), "", &mut out);
        out
    }

    /// A scenario with every optional field set (each variant of the enums in turn).
    fn every_field() -> Vec<String> {
        let mut texts: Vec<String> = crate::BUILTINS.iter().map(|(_, m)| m().to_toml()).collect();
        let mut s = crate::Scenario::paper_case2();
        s.vehicle.link_volumes = Some(vec![0.01; 9]);
        s.barriers.obstacle_links = Some(vec![1, 2]);
        s.xi.predict_horizon = Some(1.0);
        s.xi.predict_max_torque = Some(100.0);
        s.xi.search_max_seconds = 5.0;
        s.simulation.controller_rate = Some(500.0);
        s.simulation.xi_integrator = crate::XiIntegratorKind::Rk4;
        s.simulation.xi_substeps = Some(2);
        s.simulation.xi_tolerance = 1e-5;
        s.simulation.max_output_mb = 10.0;
        s.simulation.max_memory_mb = 10.0;
        s.goal.trajectory = Some(crate::TrajectorySpec::Waypoints {
            times: vec![0.0, 1.0],
            points: vec![vec![0.0; 8]; 2],
        });
        s.plant.torque_limit = Some(crate::PerJoint::Scalar(100.0));
        use crate::{MotionSpec, ObstacleSpec, ShapeSpec};
        let ob = |shape, motion| ObstacleSpec {
            name: "o".into(),
            shape,
            motion,
            weight: 0.5,
        };
        s.obstacles = vec![
            ob(
                ShapeSpec::Capsule {
                    a: [0.0; 3],
                    b: [1.0; 3],
                    radius: 0.1,
                },
                MotionSpec::Waypoints {
                    times: vec![0.0],
                    offsets: vec![[0.0; 3]],
                },
            ),
            ob(
                ShapeSpec::HalfSpace {
                    point: [0.0; 3],
                    normal: [0.0, 0.0, 1.0],
                },
                MotionSpec::Periodic {
                    amplitude: [0.1; 3],
                    period: 1.0,
                    phase: 0.5,
                },
            ),
            ob(
                ShapeSpec::Sphere {
                    centre: [0.0; 3],
                    radius: 0.1,
                },
                MotionSpec::ConstantVelocity { velocity: [0.1; 3] },
            ),
        ];
        // Every shape is written, so that a new one's fields are held to the reference.
        for kind in aiauv_model::geometry::ShapeKind::ALL {
            assert!(
                s.obstacles.iter().any(|o| o.shape.shape().kind() == kind),
                "no obstacle of shape {kind:?} is written"
            );
        }
        s.filter = Some(crate::FilterSpec {
            limit_alpha: Some([2.0, 2.0]),
            braking: Some(0.5),
            observer: Some(crate::ObserverSpec {
                gain: 20.0,
                rate_bound: 10.0,
            }),
            max_qp_iterations: Some(24),
            ..crate::FilterSpec::default()
        });
        s.potential = Some(crate::PotentialSpec {
            gain: 1e-4,
            range: 0.2,
            clearance: 0.02,
        });
        s.mpc = Some(crate::MpcSpec {
            clearance: 0.02,
            ..crate::MpcSpec::new(10, 0.05)
        });
        s.simulation.fallback = Some(2.0);
        s.simulation.max_wall_seconds = Some(600.0);
        s.simulation.columns = crate::ColumnSet::State;
        s.simulation.held_integrator = crate::HeldIntegratorKind::Rk4;
        s.simulation.held_steps = Some(2);
        s.simulation.held_tolerance = 1e-7;
        s.hardware = Some(crate::HardwareSpec {
            base_rate: Some(10.0),
            thruster_rate_limit: Some(100.0),
            ..crate::HardwareSpec::default()
        });
        s.station = Some(crate::StationSpec {
            hold_position: Some([0.0; 3]),
            hold_orientation: Some([1.0, 0.0, 0.0, 0.0]),
            ..crate::StationSpec::default()
        });
        s.tip = Some(crate::TipSpec {
            waypoints: vec![[1.0; 3]],
            segment_time: 10.0,
            tolerance: 0.005,
            damping: 0.05,
        });
        s.perception = Some(crate::PerceptionSpec {
            range: Some(5.0),
            ..crate::PerceptionSpec::default()
        });
        s.current = Some(crate::CurrentSpec {
            velocity: [0.2, 0.0, 0.0],
            reference_z: -5.0,
            gradient: [0.01, 0.0],
            gauss_markov: Some(crate::GaussMarkovSpec {
                sigma: [0.05, 0.05, 0.0],
                time_constant: 60.0,
                seed: 1,
                step: Some(3.0),
            }),
        });
        texts.push(s.to_toml());
        s.xi.initial = Some(vec![0.0; 16]);
        s.xi.search_from = None;
        texts.push(s.to_toml());
        texts.iter().flat_map(|t| keys(t)).collect()
    }

    #[test]
    fn every_field_a_scenario_can_hold_is_documented_and_nothing_else() {
        let all = every_field();
        for k in &all {
            assert!(field_doc(k).is_some(), "{k} is not in the reference");
        }
        for d in FIELDS {
            assert!(
                all.iter().any(|k| k == d.path),
                "{} is documented but never written",
                d.path
            );
        }
    }

    #[test]
    fn every_key_line_of_every_builtin_gets_a_comment_and_the_file_reads_back() {
        for (name, make) in crate::BUILTINS {
            let s = make();
            let shown = commented(&s.to_toml());
            for line in shown.lines().filter(|l| l.contains(" = ")) {
                assert!(line.contains("  # "), "{name}: no comment on {line}");
            }
            assert_eq!(crate::Scenario::from_toml(&shown).unwrap(), s, "{name}");
        }
    }

    /// The same number (a TOML integer and a float alike), array or boolean.
    fn same_value(a: &toml::Value, b: &toml::Value) -> bool {
        use toml::Value::{Array, Boolean, Float, Integer};
        let num = |v: &toml::Value| match v {
            Integer(i) => Some(*i as f64),
            Float(f) => Some(*f),
            _ => None,
        };
        match (a, b) {
            (Array(x), Array(y)) => {
                x.len() == y.len() && x.iter().zip(y).all(|(p, q)| same_value(p, q))
            }
            (Boolean(x), Boolean(y)) => x == y,
            _ => matches!((num(a), num(b)), (Some(x), Some(y)) if x == y),
        }
    }

    /// Every default the reference prints for `[filter]` is the one a scenario that leaves the
    /// field out gets (serde's defaults, read from `FilterConfig`'s constants, as the command
    /// line's flags are): the reference cannot drift from the code.
    #[test]
    fn the_filter_defaults_in_the_reference_are_the_ones_a_scenario_gets() {
        let written = toml::Value::try_from(crate::FilterSpec::default()).unwrap();
        let mut checked = Vec::new();
        for d in FIELDS.iter().filter(|d| d.path.starts_with("filter.")) {
            // "unbounded", "filter.alpha" and the like are not values.
            let Ok(doc) = toml::from_str::<toml::Table>(&format!("v = {}", d.default)) else {
                continue;
            };
            let key = &d.path["filter.".len()..];
            // Fields inside an optional table absent by default (observer) have no default.
            let Some(actual) = key.split('.').try_fold(&written, |v, k| v.get(k)) else {
                continue;
            };
            assert!(
                same_value(&doc["v"], actual),
                "{}: the reference says {}, a scenario gets {actual}",
                d.path,
                d.default
            );
            checked.push(key);
        }
        for key in [
            "alpha",
            "max_alpha",
            "clearance",
            "w_bar",
            "uncertainty.inertia",
            "uncertainty.drag",
            "uncertainty.thrust",
            "hard_torque",
            "slack_weights",
            "thrusters",
            "thrust_weight",
        ] {
            assert!(checked.contains(&key), "filter.{key} was not checked");
        }
    }

    #[test]
    fn the_reference_in_the_repository_is_current() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../docs/scenario-reference.md"
        );
        let on_disk = std::fs::read_to_string(path).unwrap_or_default();
        assert!(
            on_disk == reference_markdown(),
            "docs/scenario-reference.md is stale: run `cargo run -p aiauv-cli -- reference > docs/scenario-reference.md`"
        );
    }
}
