//! Actuator limits in the AIAUV plant: the commanded joint torques saturate at
//! `plant.torque_limit`, and the summary reports peaks and time at the limit.

use aiauv_model::Dynamics;
use aiauv_sim::closed_loop::SimPlant;
use aiauv_sim::{PerJoint, PlantChoice, Scenario, ScenarioError, prepare, run};

fn limited(limit: f64) -> Scenario {
    let mut s = Scenario::paper_case2();
    s.plant.torque_limit = Some(PerJoint::Scalar(limit));
    s
}

/// Case 2 asks joint 3 for ≈ 127 N·m at the start: with a 40 N·m limit every applied torque
/// stays within it, the joints that hit it are reported with their time there, and the peak of
/// each joint is its largest recorded |τ|.
#[test]
fn commanded_torques_saturate_at_the_limit() {
    let out = run(&limited(40.0)).unwrap();
    let s = &out.summary;
    let tr = &out.trajectory;
    let j = tr.layout.tau.unwrap();
    let peaks = s.max_abs_tau_per_joint.as_ref().unwrap();
    let sat = s.torque_saturated_time.as_ref().unwrap();
    for i in 0..8 {
        let col = tr.series(j.col(i));
        let peak = col.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
        assert!(peak <= 40.0, "joint {}: {peak}", i + 1);
        assert_eq!(peak, peaks[i]);
        if sat[i] > 0.0 {
            assert_eq!(peak, 40.0, "joint {} at the limit", i + 1);
        }
    }
    assert!(sat.iter().any(|t| *t > 0.0), "{sat:?}");
    assert_eq!(
        s.max_abs_tau,
        Some(peaks.iter().fold(0.0, |a: f64, b| a.max(*b)))
    );
    // Without a limit the same run asks for far more.
    let free = run(&Scenario::paper_case2()).unwrap();
    assert!(free.summary.max_abs_tau.unwrap() > 100.0);
    assert!(free.summary.torque_saturated_time.is_none());
}

/// A limit nobody reaches changes nothing, bit for bit.
#[test]
fn an_unreached_limit_changes_nothing() {
    let a = run(&Scenario::paper_case2()).unwrap();
    let b = run(&limited(1e6)).unwrap();
    assert_eq!(a.trajectory.values, b.trajectory.values);
    assert_eq!(b.summary.torque_saturated_time, Some(vec![0.0; 8]));
}

/// The plant's derivative under a command beyond the limit is the forward dynamics (37) of the
/// clamped torques, computed independently.
#[test]
fn the_plant_applies_the_clamped_torques() {
    let p = prepare(&limited(5.0)).unwrap();
    let PlantChoice::Aiauv { .. } = p.plant else {
        panic!()
    };
    let mut plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
    let n = 8;
    let mut y = plant.initial(&p.q0, &p.qdot0);
    y[3..7].copy_from_slice(&[0.9, 0.2, -0.3, 0.1]);
    for (k, v) in y[7 + n..7 + n + 14].iter_mut().enumerate() {
        *v = 0.2 * ((k as f64) * 1.3).cos();
    }
    let command: Vec<f64> = (0..n).map(|i| 12.0 * ((i as f64) - 3.5)).collect();
    let mut dy = vec![0.0; y.len()];
    plant.derivative(&y, &command, &mut dy).unwrap();
    let clamped: Vec<f64> = command.iter().map(|t| t.clamp(-5.0, 5.0)).collect();
    assert_eq!(plant.applied_torques().unwrap(), &clamped[..]);
    let mut d = Dynamics::new(p.vehicle.clone()).unwrap();
    let quat = aiauv_model::quaternion::normalised(&y[3..7]);
    d.evaluate(&quat, &y[7..15], &y[15..29]);
    let mut tau = vec![0.0; 14];
    tau[6..].copy_from_slice(&clamped);
    let mut acc = vec![0.0; 14];
    d.forward(&tau, &mut acc).unwrap();
    // The same arithmetic in the same order: equal to rounding.
    for k in 0..14 {
        assert!(
            (dy[15 + k] - acc[k]).abs() <= 1e-12 * (1.0 + acc[k].abs()),
            "{k}"
        );
    }
}

#[test]
fn torque_limits_are_validated() {
    let problems = |s: &Scenario| match prepare(s) {
        Err(ScenarioError::Invalid(p)) => p.iter().map(|p| p.to_string()).collect::<String>(),
        other => panic!("{other:?}"),
    };
    let s = limited(40.0);
    assert_eq!(Scenario::from_toml(&s.to_toml()).unwrap(), s);
    let m = problems(&limited(-1.0));
    assert!(
        m.contains("plant.torque_limit:")
            && m.contains("-1 N·m")
            && m.contains("one value for all 8"),
        "{m}"
    );
    let mut di = Scenario::paper_case1();
    di.plant.torque_limit = Some(PerJoint::Scalar(10.0));
    assert!(problems(&di).contains("double integrator"));
    let mut wrong = limited(1.0);
    wrong.plant.torque_limit = Some(PerJoint::Vector(vec![1.0; 3]));
    assert!(problems(&wrong).contains("plant.torque_limit"));
}
