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
    // The nine barrier capsules and the pipe.
    assert_eq!(xml.matches("type=\"capsule\"").count(), 10);
    assert!(xml.contains("<geom name=\"obstacle_pipe\" type=\"capsule\" size=\"0.04\" fromto=\"0.24 -0.06 -0.3 0.24 0.54 -0.3\""));
    assert_eq!(xml.matches("<site ").count(), 7);
    assert_eq!(xml.matches("<freejoint").count(), 1);
    // In its water: density, a fitted viscosity, a buoyancy point per link.
    assert!(xml.contains("density=\"1000\""));
    assert_eq!(xml.matches("gravcomp=").count(), 9);
}

/// `aiauv export urdf`, then `aiauv import urdf` of that file: the scenario's vehicle is the
/// same vehicle, and its mass matrix is the same at random states.
#[test]
fn a_urdf_round_trip_gives_the_same_vehicle() {
    let dir = std::env::temp_dir().join(format!("aiauv-import-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in ["obstacle-pipe-filter", "paper-case2"] {
        let urdf = dir.join(format!("{name}.urdf"));
        std::fs::write(&urdf, export("urdf", name)).unwrap();
        let out = Command::new(env!("CARGO_BIN_EXE_aiauv"))
            .args(["import", "urdf", urdf.to_str().unwrap(), "--like", name])
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let toml = String::from_utf8(out.stdout).unwrap();
        let back = aiauv_sim::prepare(&aiauv_sim::Scenario::from_toml(&toml).unwrap()).unwrap();
        let original = aiauv_sim::prepare(&aiauv_sim::Scenario::builtin(name).unwrap()).unwrap();
        assert_eq!(back.vehicle, original.vehicle, "{name}");
        assert_eq!(back.physical_limit, original.physical_limit);
        let (mut a, mut b) = (
            aiauv_model::Dynamics::new(original.vehicle.clone()).unwrap(),
            aiauv_model::Dynamics::new(back.vehicle.clone()).unwrap(),
        );
        let mut s = 7u64;
        let mut r = move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        for _ in 0..20 {
            let quat = aiauv_model::quaternion::normalised(&[r(), r(), r(), r()]);
            let q: Vec<f64> = (0..8).map(|_| 1.5 * r()).collect();
            let zeta: Vec<f64> = (0..14).map(|_| r()).collect();
            a.evaluate(&quat, &q, &zeta);
            b.evaluate(&quat, &q, &zeta);
            assert_eq!(a.m(), b.m(), "{name}: M(q) at {q:?}");
        }
    }
    // A URDF outside the model: an error with its line, exit 2, nothing printed.
    let bad = dir.join("bad.urdf");
    std::fs::write(
        &bad,
        export("urdf", "paper-case2").replacen("<axis xyz=\"0 0 1\"/>", "<axis xyz=\"1 0 0\"/>", 1),
    )
    .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args(["import", "urdf", bad.to_str().unwrap()])
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("bad.urdf:") && e.contains("turn about y (0 1 0) or z (0 0 1)"),
        "{e}"
    );
    assert!(out.stdout.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}
