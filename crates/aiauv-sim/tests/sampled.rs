//! The sampled-data loop against the continuous one, a rate too slow, tracking, the column
//! layout, and the continuous path against trajectories pinned from the earlier implementation.

use aiauv_sim::{
    LoopError, ObstacleSpec, Scenario, ScenarioError, ShapeSpec, SimError, XiMode, prepare, run,
    simulate, simulate_sampled,
};

fn xi0(p: &aiauv_sim::Prepared) -> Vec<f64> {
    let XiMode::Search { from, .. } = p.xi.clone() else {
        unreachable!()
    };
    from
}

fn max_q_deviation(a: &aiauv_sim::Trajectory, b: &aiauv_sim::Trajectory) -> f64 {
    assert_eq!(a.len(), b.len());
    let (ca, cb) = (&a.layout, &b.layout);
    (0..a.len())
        .flat_map(|r| (0..ca.n).map(move |i| (r, i)))
        .map(|(r, i)| (a.row(r)[ca.q.col(i)] - b.row(r)[cb.q.col(i)]).abs())
        .fold(0.0, f64::max)
}

/// The command held over a period is a first-order perturbation of the continuous loop: at
/// 1 kHz the joints follow the continuous run within 1e-3 rad (measured 3.3e-4 for case 1,
/// 8.2e-4 for case 2), at 500 Hz the deviation doubles (first order in the period), and the
/// derived HJI certificate still holds.
#[test]
fn sampled_data_at_1khz_follows_the_continuous_run() {
    for (s, tol) in [
        (Scenario::paper_case1(), 1e-3),
        (Scenario::paper_case2(), 2e-3),
    ] {
        let p = prepare(&s).unwrap();
        let xi = xi0(&p);
        let cont = simulate(&p, &xi);
        let fast = simulate_sampled(&p, &xi, 1000.0);
        let slow = simulate_sampled(&p, &xi, 500.0);
        assert!(
            fast.failure.is_none() && slow.failure.is_none(),
            "{:?}",
            fast.failure
        );
        assert_eq!(fast.controller_calls, 30_000);
        let (d1, d2) = (
            max_q_deviation(&cont.trajectory, &fast.trajectory),
            max_q_deviation(&cont.trajectory, &slow.trajectory),
        );
        assert!(d1 < tol, "{}: {d1:e}", s.name);
        let ratio = d2 / d1;
        assert!(
            (1.6..2.4).contains(&ratio),
            "{}: first order? ratio {ratio}",
            s.name
        );
        let hji1 =
            fast.trajectory.layout.derived.unwrap().clearance_min + aiauv_sim::record::scalar::HJI1;
        let min = fast
            .trajectory
            .series(hji1)
            .into_iter()
            .fold(f64::INFINITY, f64::min);
        assert!(min >= 0.0, "{}: HJI1 = {min}", s.name);
    }
}

/// A controller called far too slowly for its ξ step's budget cannot follow ξ's stiff start next
/// to the joint-limit poles: the run stops with a typed reason that says to call it faster, and
/// keeps its first row. (With the substeps grown back within a period, 2 000 of them now carry
/// ξ through a 50 ms period; 50 do not.)
#[test]
fn a_rate_too_slow_is_reported_as_such() {
    let mut s = Scenario::paper_case1();
    s.simulation.controller_rate = Some(20.0);
    s.simulation.xi_substeps = Some(50);
    let out = run(&s).unwrap();
    let f = out.failure.expect("20 Hz is too slow");
    match &f {
        SimError::Loop {
            error: LoopError::Controller(aiauv_control::ControlError::XiStepBudget { .. }),
            ..
        }
        | SimError::UnstableRate { .. } => {}
        other => panic!("{other:?}"),
    }
    assert!(f.to_string().contains("faster"), "{f}");
    assert!(!out.trajectory.is_empty());
    assert_eq!(out.summary.status, aiauv_sim::outcome::RunStatus::Stopped);
}

/// The same too-slow controller with a fall-back (`simulation.fallback`) gives a command in
/// every call: the calls whose ξ step ran out of substeps keep the partial step, and the run
/// counts them in `summary.json` (`degraded_calls`); a continuous run has no such count.
#[test]
fn calls_that_bound_their_work_are_counted() {
    let mut s = Scenario::paper_case1();
    s.simulation.controller_rate = Some(20.0);
    s.simulation.xi_substeps = Some(50);
    s.simulation.fallback = Some(2.0);
    let out = run(&s).unwrap();
    let d = out.summary.degraded_calls.expect("a sampled-data run");
    assert!(d.xi_truncated > 0, "{d:?}");
    assert!(d.xi_truncated <= out.summary.controller_calls);
    assert_eq!(d.filter_held, 0, "no filter");
    let json = aiauv_sim::summary_json(&out.summary);
    assert_eq!(
        json["degraded_calls"]["xi_truncated"].as_u64(),
        Some(d.xi_truncated as u64)
    );
    let continuous = run(&Scenario::paper_case1()).unwrap();
    assert!(continuous.summary.degraded_calls.is_none());
    assert!(
        aiauv_sim::summary_json(&continuous.summary)
            .get("degraded_calls")
            .is_none()
    );
}

/// The tracking built-in converges to its moving reference: with exact estimates the error
/// obeys the double integrator (13) again, and over the last quarter of the run it is below 1e-4
/// rad (measured 1.3e-5) from 0.28 rad at the start, settling to 1e-3 rad; the derived
/// certificate holds, no contact, joints within their limits. With M̂ = 0.5 M the feed-forward
/// q̈_d is mis-scaled and a periodic error remains, bounded by 0.02 rad (measured 0.0098).
#[test]
fn tracking_converges_to_the_moving_reference() {
    let out = run(&Scenario::tracking_sinusoid()).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let s = &out.summary;
    assert!(s.tracking_error_late < 1e-4, "{}", s.tracking_error_late);
    assert!(s.settle_time_1e_3.is_some());
    assert!(s.hji_held && s.physical_limits_respected);
    // It is a trajectory, not a setpoint: q_desired moves and the error is defined against it.
    let c = &out.trajectory.layout;
    let qd = out.trajectory.series(c.q_desired.unwrap().start());
    let spread =
        qd.iter().fold(0.0_f64, |a, v| a.max(*v)) - qd.iter().fold(0.0_f64, |a, v| a.min(*v));
    assert!(spread > 0.25, "{spread}");
    // Inexact estimates: bounded, not zero.
    let mut m = Scenario::tracking_sinusoid();
    m.plant.inertia_estimate = 0.5;
    m.plant.drag_estimate = 0.5;
    let out = run(&m).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let late = out.summary.tracking_error_late;
    assert!(late < 0.02 && late > 1e-3, "{late}");
}

/// Obstacles named `a` and `a_link` would share the column `obstacle_a_link`: refused, by name.
#[test]
fn colliding_column_names_are_refused() {
    let mut s = Scenario::paper_case1();
    let ball = |name: &str, y: f64| ObstacleSpec {
        name: name.into(),
        shape: ShapeSpec::Sphere {
            centre: [0.0, y, 2.0],
            radius: 0.05,
        },
        motion: Default::default(),
        weight: 1.0,
    };
    s.obstacles = vec![ball("a", 3.0), ball("a_link", -3.0)];
    let Err(ScenarioError::Invalid(p)) = prepare(&s) else {
        panic!("accepted")
    };
    let m = p
        .iter()
        .map(|p| p.to_string())
        .collect::<Vec<_>>()
        .join("\n");
    assert!(
        m.contains("obstacles[1]") && m.contains("obstacle_a_link"),
        "{m}"
    );
    // Distinct names give distinct columns, and each obstacle's clearance is its own.
    s.obstacles = vec![ball("a", 3.0), ball("b", -3.0)];
    let out = run(&s).unwrap();
    let o = &out.summary.obstacles;
    assert!((o["a"].min_clearance - o["b"].min_clearance).abs() > 1e-3);
}

/// Regression anchors: q(t) at t = 0, 1, …, 30 s of the paper's cases as the implementation
/// before the controller component computed them (case 1), and with the closed-form drag
/// (cases 2, 3). The rebuilt continuous path reproduces them to 2.4e-15 rad (measured); 1e-9 is
/// the bound asked for.
#[test]
fn continuous_path_reproduces_the_pinned_trajectories() {
    for (s, file) in [
        (
            Scenario::paper_case1(),
            include_str!("data/paper-case1-q.csv"),
        ),
        (
            Scenario::paper_case2(),
            include_str!("data/paper-case2-q.csv"),
        ),
        (
            Scenario::paper_case3(),
            include_str!("data/paper-case3-q.csv"),
        ),
    ] {
        let out = run(&s).unwrap();
        let c = &out.trajectory.layout;
        for (k, line) in file.lines().skip(1).enumerate() {
            let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
            let row = out.trajectory.row(100 * k);
            assert_eq!(row[0], v[0]);
            for i in 0..8 {
                let d = (row[c.q.col(i)] - v[1 + i]).abs();
                assert!(d < 1e-9, "{} t = {}: q{} off by {d:e}", s.name, v[0], i + 1);
            }
        }
    }
}
