//! `[perception]` in the sampled-data loop: off, nothing changes; on, the controller is handed
//! the tracker's estimates (the radius inflated by 3σ of the position) and still keeps its
//! clearance from the true obstacle; reruns are bit-identical; bad settings are typed errors.

use aiauv_sim::{PerceptionSpec, Scenario, ScenarioError, Trajectory, prepare, run};

fn bits(t: &Trajectory) -> Vec<u64> {
    t.values.iter().map(|v| v.to_bits()).collect()
}

fn ball(rate: f64) -> Scenario {
    let mut s = Scenario::builtin("obstacle-moving-ball-filter").unwrap();
    s.simulation.controller_rate = Some(rate);
    s
}

/// The closest approach to the obstacles (m), from the recorded truth.
fn closest(out: &aiauv_sim::RunOutput) -> f64 {
    out.summary
        .obstacles
        .values()
        .map(|o| o.min_clearance)
        .fold(f64::INFINITY, f64::min)
}

/// A sonar at 10 Hz, 1 cm noise, 0.1 s latency, one detection in ten lost.
fn sonar() -> PerceptionSpec {
    PerceptionSpec {
        seed: 5,
        rate: 10.0,
        position_noise: 0.01,
        latency: 0.1,
        dropout: 0.1,
        range: Some(3.0),
        ..PerceptionSpec::default()
    }
}

/// FNV-1a over the bits of every value of a trajectory.
fn fingerprint(t: &Trajectory) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in &t.values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// Without `[perception]` the sampled run is the one before the section existed, bit for bit:
/// the fingerprint of the moving-ball scene at 200 Hz over 6 s was recorded from the code
/// before `[perception]` was added (58 297 values). A scenario file without the section parses
/// to none.
#[test]
fn without_perception_the_run_is_unchanged() {
    let mut s = ball(200.0);
    s.simulation.t_end = 6.0;
    assert!(s.perception.is_none());
    let back = Scenario::from_toml(&s.to_toml()).unwrap();
    assert!(back.perception.is_none());
    let a = run(&s).unwrap();
    assert!(a.failure.is_none());
    assert_eq!(a.trajectory.values.len(), 58_297);
    assert_eq!(fingerprint(&a.trajectory), 0x9a03_6963_43be_f8a8);
}

/// The moving-ball scene with the filter at 200 Hz, the ball seen through the sonar and the
/// tracker: the run reaches its end, the true ball stays outside the filter's clearance, and a
/// rerun is bit-identical. The perceived run differs from the told one (the estimates are used).
#[test]
fn a_perceived_ball_is_avoided_with_the_clearance_kept() {
    let told = ball(200.0);
    let mut seen = told.clone();
    seen.perception = Some(sonar());
    let clearance = told.filter.as_ref().unwrap().clearance;
    let a = run(&told).unwrap();
    let b = run(&seen).unwrap();
    let b2 = run(&seen).unwrap();
    assert!(
        a.failure.is_none() && b.failure.is_none(),
        "{:?}",
        b.failure
    );
    let (ca, cb) = (closest(&a), closest(&b));
    eprintln!("closest approach: told {ca:.5} m, seen {cb:.5} m (clearance {clearance} m)");
    assert!(cb >= clearance, "seen: {cb} m < {clearance} m");
    assert_ne!(bits(&a.trajectory), bits(&b.trajectory));
    assert_eq!(bits(&b.trajectory), bits(&b2.trajectory));
}

#[test]
fn bad_perception_settings_are_typed_errors() {
    let mut s = ball(200.0);
    s.perception = Some(PerceptionSpec {
        warm_up: 1e9,
        ..sonar()
    });
    let e = prepare(&s).unwrap_err().to_string();
    assert!(
        e.contains("perception.warm_up") && e.contains("sonar ticks before t = 0"),
        "{e}"
    );
    for (field, set) in [
        (
            "perception.rate",
            PerceptionSpec {
                rate: 0.0,
                ..sonar()
            },
        ),
        (
            "perception.position_noise",
            PerceptionSpec {
                position_noise: -1.0,
                ..sonar()
            },
        ),
        (
            "perception.dropout",
            PerceptionSpec {
                dropout: 1.0,
                ..sonar()
            },
        ),
        (
            "perception.range",
            PerceptionSpec {
                range: Some(0.0),
                ..sonar()
            },
        ),
        (
            "perception.latency",
            PerceptionSpec {
                latency: -0.1,
                ..sonar()
            },
        ),
        (
            "perception.process_noise",
            PerceptionSpec {
                process_noise: f64::NAN,
                ..sonar()
            },
        ),
        // Faster than any controller: its ticks were counted one by one at every call.
        (
            "perception.rate",
            PerceptionSpec {
                rate: 1e300,
                ..sonar()
            },
        ),
        // 1e10 ticks of warm-up before t = 0 (a run that never started).
        (
            "perception.warm_up",
            PerceptionSpec {
                warm_up: 1e9,
                ..sonar()
            },
        ),
    ] {
        let mut s = ball(200.0);
        s.perception = Some(set);
        match prepare(&s) {
            Err(ScenarioError::Invalid(problems)) => assert!(
                problems.iter().any(|p| p.field == field),
                "{field}: {problems:?}"
            ),
            other => panic!("{field}: {:?}", other.err()),
        }
    }
    let mut s = Scenario::builtin("obstacle-moving-ball-filter").unwrap();
    s.perception = Some(sonar());
    match prepare(&s) {
        Err(ScenarioError::Invalid(problems)) => {
            assert!(
                problems.iter().any(|p| p.field == "perception"),
                "{problems:?}"
            )
        }
        other => panic!("{:?}", other.err()),
    }
}

/// With 0.3 s of latency the first estimate reaches the controller 0.3 s after its stamp with
/// the prior's velocity σ (1 m/s): the inflation it asks for is metres (the velocity bound
/// weighted by T_v = (α₁+α₂)/(α₁α₂) = 0.4 s, the position bound ≈ 3·0.3 m). Uncapped, the ball
/// swallowed the arm and the run stopped at 0.43 s (joint 3 through its barrier); capped at
/// `max_inflation` = 0.1 m (the default) it runs to the end with the true ball outside the
/// filter's clearance, the capped calls counted in the summary. A cap of 1 m still stops it.
#[test]
fn a_late_first_estimate_is_capped_and_the_run_completes() {
    let mut s = ball(200.0);
    s.perception = Some(PerceptionSpec {
        latency: 0.3,
        ..sonar()
    });
    let clearance = s.filter.as_ref().unwrap().clearance;
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    assert!(closest(&out) >= clearance, "{} m", closest(&out));
    let p = out.summary.perception.as_ref().unwrap();
    eprintln!("{p:?}");
    assert!(p.capped > 0 && p.largest_inflation_wanted > 1.0, "{p:?}");
    assert_eq!(p.largest_inflation_used, 0.1);
    let mut wide = s.clone();
    wide.perception.as_mut().unwrap().max_inflation = 1.0;
    let w = run(&wide).unwrap();
    assert!(
        w.failure.is_some() && w.summary.t_final < 1.0,
        "{:?}",
        w.summary.t_final
    );
}

/// A sonar that watched the scene for 2 s before the task: at the first call the ball's track
/// has fused its twenty detections, so no inflation is ever capped (the ball stays in range),
/// the largest asked for is a few centimetres, and the run keeps the filter's clearance.
/// Without the warm-up the first estimates carry the prior and are capped.
#[test]
fn a_warmed_up_sonar_starts_with_converged_tracks() {
    let mut s = ball(200.0);
    s.perception = Some(PerceptionSpec {
        range: None,
        warm_up: 2.0,
        ..sonar()
    });
    let clearance = s.filter.as_ref().unwrap().clearance;
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let p = out.summary.perception.as_ref().unwrap();
    eprintln!("warmed up: {p:?}, closest {} m", closest(&out));
    assert_eq!(p.capped, 0, "{p:?}");
    assert!(p.largest_inflation_wanted < 0.06, "{p:?}");
    assert!(closest(&out) >= clearance);
    let mut cold = s.clone();
    cold.perception.as_mut().unwrap().warm_up = 0.0;
    let c = run(&cold).unwrap();
    assert!(c.summary.perception.unwrap().capped > 0);
}
