//! The safety filter in the closed loop: what the barrier weights cannot do, it does.

use aiauv_sim::{FilterSpec, PerJoint, Scenario, SimError, prepare, run};

/// Case 1 on the AIAUV started from ξ(0) = x(0): links 1 and 9 collide (the weights pull toward
/// q_d, nothing pushes the links apart).
fn from_xi_at_the_state() -> Scenario {
    let mut s = Scenario::paper_case1_plant();
    let x0 = prepare(&s).unwrap().x0();
    s.xi.search_from = None;
    s.xi.initial = Some(x0);
    s
}

/// With the filter the same run keeps the pair at its 0.02 m, needs no slack, and converges.
#[test]
fn the_filter_keeps_the_links_apart_where_the_weights_do_not() {
    let s = from_xi_at_the_state();
    let bare = run(&s).unwrap();
    let Some(SimError::BarrierCrossed {
        robot: true, what, ..
    }) = &bare.failure
    else {
        panic!("{:?}", bare.failure)
    };
    assert!(what.contains("links 1 and 9"), "{what}");

    let mut f = s.clone();
    f.filter = Some(FilterSpec::default());
    let out = run(&f).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let sum = &out.summary;
    // The integration tolerance (1e-9) bounds how far below 0.02 m the sampled clearance goes.
    assert!(sum.min_clearance > 0.02 - 1e-6, "{}", sum.min_clearance);
    assert!(sum.final_error_norm < 1e-3, "{}", sum.final_error_norm);
    assert!(sum.physical_limits_respected);
    let fs = sum.filter.as_ref().unwrap();
    assert_eq!(fs.max_slack, [0.0; 3]);
    assert!(fs.active_time_s > 0.5 && fs.max_change > 1.0, "{fs:?}");
    // The trajectory carries the filtered input and the filter's activity.
    let c = &out.trajectory.layout;
    let fc = c.filter.unwrap();
    let names = out.trajectory.columns();
    assert_eq!(names[fc.u_applied.start()], "u_applied1");
    assert_eq!(names[fc.change], "filter_du");
    assert_eq!(names[fc.active_rows], "filter_active_rows");
    assert_eq!(names[fc.slack], "filter_slack_contact");
    // u_applied differs from u* exactly where the filter was active.
    for r in 0..out.trajectory.len() {
        let row = out.trajectory.row(r);
        let du = (0..8)
            .map(|i| (row[fc.u_applied.col(i)] - row[c.derived.unwrap().u.col(i)]).powi(2))
            .sum::<f64>()
            .sqrt();
        assert!((du - row[fc.change]).abs() < 1e-12);
        if row[fc.active_rows] == 0.0 {
            assert_eq!(du, 0.0, "row {r}");
        }
    }
}

/// A bad filter setting is named.
#[test]
fn filter_settings_are_validated() {
    let mut s = Scenario::paper_case2();
    s.filter = Some(FilterSpec {
        alpha: [0.0, 5.0],
        w_bar: PerJoint::Scalar(-1.0),
        ..FilterSpec::default()
    });
    let e = prepare(&s).unwrap_err().to_string();
    assert!(
        e.contains("filter.alpha[0]") && e.contains("filter.w_bar"),
        "{e}"
    );
    let mut ok = Scenario::paper_case2();
    ok.filter = Some(FilterSpec::default());
    assert_eq!(Scenario::from_toml(&ok.to_toml()).unwrap(), ok);
}

/// The obstacle built-ins avoided online, from ξ_0 with the t = 0 search only (no predicted
/// run): no contact (the clearance dips below the filter's 0.02 m under the model mismatch
/// M̂ = 0.5 M, to 0.0195 m at the pipe and 0.0119 m at the ball, with w̄ = 0), convergence by
/// 20 s, torques within 150 N·m, no slack. The joint limits hold to 6 mrad: at the ball the
/// mismatch carries joint 5 5.3 mrad past π/2 (a w̄ > 0 would keep it off the limit, but the
/// paper's goal lies on that limit and could then not be reached).
#[test]
fn the_obstacle_built_ins_are_avoided_online() {
    for s in [
        Scenario::obstacle_pipe_filter(),
        Scenario::obstacle_moving_ball_filter(),
    ] {
        let out = run(&s).unwrap();
        assert!(out.failure.is_none(), "{}: {:?}", s.name, out.failure);
        let sum = &out.summary;
        assert_eq!(sum.xi_search_distance, 0.0, "{}", s.name);
        for (name, o) in &sum.obstacles {
            assert!(
                o.min_clearance > 0.01,
                "{} {name}: {}",
                s.name,
                o.min_clearance
            );
        }
        assert!(sum.min_clearance > 0.0);
        assert!(
            sum.final_error_norm < 1e-2,
            "{}: {}",
            s.name,
            sum.final_error_norm
        );
        assert!(sum.max_abs_tau.unwrap() <= 150.0, "{}", s.name);
        assert_eq!(sum.filter.as_ref().unwrap().max_slack, [0.0; 3]);
        assert!(
            sum.max_abs_q < std::f64::consts::FRAC_PI_2 + 6e-3,
            "{}",
            sum.max_abs_q
        );
    }
}

/// The paper's cases with the filter on: joints 3 and 5 start (and end) exactly on their physical
/// limits, so the filter acts there (at t = 0 in case 1, by 0.5 rad/s²) and nowhere else that
/// matters: the runs converge as without it (final error within 5 %: measured 0, 0.6 and 4.2 %;
/// settle time within 0.02 s),
/// clear, with the derived certificate held and no slack.
#[test]
fn the_paper_cases_reproduce_with_the_filter_on() {
    for s in [
        Scenario::paper_case1_plant(),
        Scenario::paper_case2(),
        Scenario::paper_case3(),
    ] {
        let bare = run(&s).unwrap().summary;
        let mut f = s.clone();
        f.filter = Some(FilterSpec::default());
        let out = run(&f).unwrap();
        assert!(out.failure.is_none(), "{}: {:?}", s.name, out.failure);
        let sum = &out.summary;
        let rel = (sum.final_error_norm - bare.final_error_norm).abs() / bare.final_error_norm;
        assert!(
            rel < 0.05,
            "{}: {} vs {}",
            s.name,
            sum.final_error_norm,
            bare.final_error_norm
        );
        let (a, b) = (
            sum.settle_time_1e_2.unwrap(),
            bare.settle_time_1e_2.unwrap(),
        );
        assert!((a - b).abs() <= 0.02, "{}: {a} vs {b}", s.name);
        assert!(sum.hji_held, "{}", s.name);
        assert_eq!(sum.filter.as_ref().unwrap().max_slack, [0.0; 3]);
    }
}

/// A scene where the joints alone cannot keep the filter's rows (the first of seed 2's scenes of
/// `scenes::random_scene` where filtering u only drives a joint past its barrier): with the
/// thrusters as inputs of the filter too the run completes, clear of every obstacle, the joints
/// within their limits and the torques within 150 N·m, and converges.
#[test]
fn the_thrusters_take_the_body_where_the_joints_cannot() {
    use aiauv_study::compare::{AvoidMethod, compare_template};
    let squeezed = (0..60).find_map(|k| {
        let scene = aiauv_study::scenes::random_scene(&compare_template(), 2, k).unwrap();
        let joints_only =
            run(&AvoidMethod::FilterBaseline.apply(&scene, &FilterSpec::default())).unwrap();
        match &joints_only.failure {
            Some(SimError::BarrierCrossed { what, .. }) if what.contains("joint") => Some(scene),
            _ => None,
        }
    });
    let scene = squeezed.expect("a scene among seed 2's first 60 squeezes the joints");
    let s = AvoidMethod::FilterThrusters.apply(&scene, &FilterSpec::default());
    assert!(s.filter.as_ref().unwrap().thrusters);
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let sum = &out.summary;
    for (name, o) in &sum.obstacles {
        assert!(o.min_clearance > 0.0, "{name}: {}", o.min_clearance);
    }
    // The thrust applied, in the trajectory and the summary, within the thrusters' 50 N.
    let c = &out.trajectory.layout;
    let j = c.thrust.unwrap();
    assert_eq!(out.trajectory.columns()[j.start()], "thrust1");
    assert_eq!(j.len(), 7);
    let peak = sum.filter.as_ref().unwrap().max_abs_thrust.unwrap();
    assert!(peak > 1.0 && peak <= 50.0, "{peak}");
    // Measured: joints within π/2, 118 N·m, ‖q̃(20 s)‖ = 1.6e-3 rad, no slack.
    assert!(sum.physical_limits_respected, "{}", sum.max_abs_q);
    assert!(sum.max_abs_tau.unwrap() <= 150.0);
    assert!(sum.final_error_norm < 1e-2, "{}", sum.final_error_norm);
    assert_eq!(sum.filter.as_ref().unwrap().max_slack, [0.0; 3]);
}

/// `filter.thrusters` needs a vehicle with thrusters.
#[test]
fn thruster_inputs_need_thrusters() {
    let mut s = Scenario::paper_case1();
    s.filter = Some(FilterSpec {
        thrusters: true,
        ..FilterSpec::default()
    });
    let e = prepare(&s).unwrap_err().to_string();
    assert!(e.contains("filter.thrusters"), "{e}");
    let mut s = Scenario::paper_case2();
    s.vehicle.thrusters.clear();
    s.filter = Some(FilterSpec {
        thrusters: true,
        thrust_weight: 0.0,
        ..FilterSpec::default()
    });
    let e = prepare(&s).unwrap_err().to_string();
    assert!(
        e.contains("filter.thrusters") && e.contains("filter.thrust_weight"),
        "{e}"
    );
    // The weight is not read (nor checked) while the thrusters are not inputs.
    let mut s = Scenario::paper_case2();
    s.filter = Some(FilterSpec {
        thrust_weight: 0.0,
        ..FilterSpec::default()
    });
    assert!(prepare(&s).is_ok());
}

#[test]
fn the_filtered_methods_are_those_whose_scene_has_a_filter() {
    use aiauv_study::compare::{AvoidMethod, compare_template};
    let scene = compare_template();
    let filter = FilterSpec::default();
    for m in AvoidMethod::ALL {
        let s = m.apply(&scene, &filter);
        assert_eq!(m.is_filtered(), s.filter.is_some(), "{}", m.name());
    }
}
