//! The URDF and MJCF exports carry the scenario's joint limits, torque limits, barrier shapes and
//! thruster frames (MuJoCo's mass matrix is checked by scripts/check_mujoco.py).

use std::process::Command;

fn export(kind: &str, scenario: &str) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args(["export", kind, scenario])
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8")
}

/// The value of `attr="…"` in each element starting with `tag`.
fn attrs(xml: &str, tag: &str, attr: &str) -> Vec<String> {
    xml.match_indices(tag)
        .filter_map(|(i, _)| {
            let rest = &xml[i..];
            let end = rest.find('>')?;
            let el = &rest[..end];
            let key = format!(" {attr}=\"");
            let a = el.find(&key)? + key.len();
            Some(el[a..a + el[a..].find('"')?].to_string())
        })
        .collect()
}

fn num(s: &str) -> f64 {
    s.parse().unwrap_or_else(|_| panic!("not a number: {s}"))
}

#[test]
fn urdf_has_the_scenarios_limits_and_shapes() {
    // obstacle-pipe-filter: physical limit π/2, torque limit 150 N·m, capsules.
    let urdf = export("urdf", "obstacle-pipe-filter");
    let lower = attrs(&urdf, "<limit ", "lower");
    let upper = attrs(&urdf, "<limit ", "upper");
    let effort = attrs(&urdf, "<limit ", "effort");
    assert_eq!(lower.len(), 8);
    for k in 0..8 {
        assert_eq!(num(&lower[k]), -std::f64::consts::FRAC_PI_2);
        assert_eq!(num(&upper[k]), std::f64::consts::FRAC_PI_2);
        assert_eq!(num(&effort[k]), 150.0);
    }
    // A capsule is a cylinder and two end spheres of the link radius.
    assert_eq!(urdf.matches("<collision>").count(), 27);
    let radii = attrs(&urdf, "<sphere ", "radius");
    assert_eq!(radii.len(), 18);
    assert!(radii.iter().all(|r| num(r) == 0.085));
    // Thrusters as fixed frames.
    assert_eq!(urdf.matches("type=\"fixed\"").count(), 7);
    assert!(urdf.contains("<link name=\"thruster7\"/>"));

    // paper-case2: spheres of radius L/2, no torque limit (said so).
    let urdf = export("urdf", "paper-case2");
    let radii: Vec<f64> = attrs(&urdf, "<sphere ", "radius")
        .iter()
        .map(|r| num(r))
        .collect();
    let lengths = aiauv_model::PAPER_LINK_LENGTHS;
    assert_eq!(radii.len(), lengths.len());
    for (r, l) in radii.iter().zip(lengths) {
        assert!((r - 0.5 * l).abs() < 1e-15);
    }
    assert!(urdf.contains("sets no torque limit"));
    assert!(
        attrs(&urdf, "<limit ", "upper")
            .iter()
            .all(|u| num(u) == std::f64::consts::FRAC_PI_2)
    );
}

#[test]
fn mjcf_has_the_scenarios_limits() {
    let xml = export("mjcf", "obstacle-pipe-filter");
    let ranges = attrs(&xml, "<joint ", "range");
    assert_eq!(ranges.len(), 8);
    for r in &ranges {
        let v: Vec<f64> = r.split(' ').map(num).collect();
        assert_eq!(
            v,
            [-std::f64::consts::FRAC_PI_2, std::f64::consts::FRAC_PI_2]
        );
    }
    let ctrl = attrs(&xml, "<motor name=\"tau", "ctrlrange");
    assert_eq!(ctrl, vec!["-150 150".to_string(); 8]);
    assert_eq!(xml.matches("type=\"capsule\"").count(), 9);
    assert_eq!(xml.matches("<site ").count(), 7);
    assert_eq!(xml.matches("<freejoint").count(), 1);
}
