//! The predicted run of the trajectory-constrained ξ(0) search: it is the run itself, it tracks
//! exactly the poles the weights have, and its constraints are named when they cannot be met.

use aiauv_control::{MarginId, MarginLayout};
use aiauv_sim::xi::predict::{MarginKind, MarginSet, predictor};
use aiauv_sim::{
    MotionSpec, ObstacleSpec, PerJoint, PredictSettings, Prepared, RunError, Scenario,
    ScenarioError, SearchError, ShapeSpec, XiMode, prepare, run,
};

fn margins_of(prep: &Prepared) -> (MarginSet, MarginLayout) {
    let layout = MarginLayout::new(prep.weights(), &prep.world.names());
    (MarginSet::of(prep.weights(), &layout), layout)
}

fn settings(horizon: f64) -> PredictSettings {
    PredictSettings {
        horizon,
        clearance: 0.02,
        max_torque: None,
    }
}

/// The barrier a margin of the set measures, or `None` for a torque margin.
fn id_of(layout: &MarginLayout, k: &MarginKind) -> Option<MarginId> {
    match k {
        MarginKind::Barrier(j) => Some(layout.ids()[*j]),
        MarginKind::Torque(..) => None,
    }
}

/// Case 1 with a ball clear of the robot's sweep (≈0.3 m away at its closest).
fn case1_with_ball(centre: [f64; 3], radius: f64) -> Scenario {
    let mut s = Scenario::paper_case1();
    s.barriers.link_shape = aiauv_sim::LinkShapeSpec::Capsule;
    s.obstacles = vec![ObstacleSpec {
        weight: 1.0,
        name: "ball".into(),
        shape: ShapeSpec::Sphere { centre, radius },
        motion: MotionSpec::Static,
    }];
    s
}

/// The prediction from ξ_0 integrates the same loop with the same integrator and samples: its
/// smallest margins are the run's own smallest clearances and joint excursion.
#[test]
fn the_prediction_is_the_run() {
    let s = case1_with_ball([0.0, -1.2, 0.3], 0.1);
    let prep = prepare(&s).unwrap();
    let XiMode::Search { from, .. } = prep.xi.clone() else {
        panic!("case 1 searches")
    };
    let (set, layout) = margins_of(&prep);
    let p = predictor(&prep, settings(s.simulation.t_end)).expect("barriers to keep");
    let pred = (p.predict)(&from);
    assert!(pred.failure.is_none(), "{:?}", pred.failure);

    let out = run(&s).unwrap();
    assert!(out.failure.is_none());
    let sum = &out.summary;
    let w = prep.weights();
    let mut seen = [0usize; 3];
    for (k, kind) in set.kinds.iter().enumerate() {
        let (want, tol) = match id_of(&layout, kind).expect("no torque limit was asked for") {
            MarginId::Pair(j) => {
                seen[0] += 1;
                let pr = w.model.collision.pairs()[j];
                (
                    sum.min_clearance_per_pair[&format!("{}-{}", pr.i + 1, pr.j + 1)],
                    1e-9,
                )
            }
            MarginId::Joint(_) => {
                seen[1] += 1;
                continue;
            }
            MarginId::Obstacle { .. } => {
                seen[2] += 1;
                continue;
            }
            other => panic!("a margin this test does not know: {other:?}"),
        };
        assert!((pred.margins[k] - want).abs() < tol, "{}", set.names[k]);
    }
    // The smallest margin of one kind over all its members.
    let min_of = |joint: bool| {
        set.kinds
            .iter()
            .zip(&pred.margins)
            .filter(|(k, _)| match id_of(&layout, k) {
                Some(MarginId::Joint(_)) => joint,
                Some(MarginId::Obstacle { .. }) => !joint,
                _ => false,
            })
            .map(|(_, m)| *m)
            .fold(f64::INFINITY, f64::min)
    };
    // Joints: the smallest distance to the physical limit is the run's largest |q_i|.
    let joint_min = min_of(true);
    assert!((joint_min - (std::f64::consts::FRAC_PI_2 - sum.max_abs_q)).abs() < 1e-9);
    let obst_min = min_of(false);
    assert!((obst_min - sum.obstacles["ball"].min_clearance).abs() < 1e-9);
    assert_eq!(seen, [6, 8, 9]);
}

/// Only the poles the weights have are tracked; without barrier weights there is nothing.
#[test]
fn the_margins_are_the_poles_of_the_weights() {
    let s = case1_with_ball([0.0, -1.2, 0.3], 0.1);
    let (all, _) = margins_of(&prepare(&s).unwrap());
    assert_eq!(all.len(), 6 + 8 + 9);
    assert!(
        all.names
            .contains(&"predicted clearance of link 7 to obstacle \"ball\"".to_string())
    );

    // An obstacle of weight 0 has no pole: it is monitored, not constrained.
    let mut quiet = s.clone();
    quiet.obstacles[0].weight = 0.0;
    assert_eq!(margins_of(&prepare(&quiet).unwrap()).0.len(), 6 + 8);

    let mut b = s.baseline();
    let base = prepare(&b).unwrap();
    assert!(margins_of(&base).0.is_empty());
    assert!(
        predictor(&base, settings(5.0)).is_none(),
        "nothing to predict"
    );
    b.weights.beta_l = PerJoint::Vector(vec![0.0, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
    let (one, layout) = margins_of(&prepare(&b).unwrap());
    assert_eq!(one.kinds.len(), 1);
    assert_eq!(id_of(&layout, &one.kinds[0]), Some(MarginId::Joint(1)));
    assert_eq!(one.names, vec!["predicted physical limit of joint 2"]);
}

/// A ball in link 7's sweep with too small a budget: the search reports which predicted margins
/// it could not reach, by how much, and does not run the simulation.
#[test]
fn an_unmet_predicted_margin_is_named() {
    let mut s = case1_with_ball([0.32, 1.0, 0.0], 0.08);
    s.xi.predict_horizon = Some(5.0);
    s.xi.search_max_evaluations = 1;
    let Err(RunError::Search(SearchError::Infeasible { violated, .. })) = run(&s) else {
        panic!("expected an infeasible search")
    };
    let all = violated.join("; ");
    assert!(
        all.contains("predicted clearance of link 7 to obstacle \"ball\" >= 0.02"),
        "{all}"
    );
}

#[test]
fn bad_prediction_settings_are_named() {
    let problems = |s: &Scenario| match prepare(s) {
        Err(e @ ScenarioError::Invalid(_)) => e.to_string(),
        other => panic!("accepted: {:?}", other.map(|_| ())),
    };
    let mut s = Scenario::paper_case1();
    s.xi.predict_horizon = Some(31.0);
    s.xi.predict_clearance = -0.01;
    let m = problems(&s);
    assert!(
        m.contains("xi.predict_horizon") && m.contains("31") && m.contains("simulation.t_end"),
        "{m}"
    );
    assert!(
        m.contains("xi.predict_clearance") && m.contains("-0.01"),
        "{m}"
    );

    let mut f = Scenario::paper_case1();
    f.xi.initial = f.xi.search_from.take();
    f.xi.predict_horizon = Some(5.0);
    let m = problems(&f);
    assert!(
        m.contains("xi.predict_horizon") && m.contains("search_from"),
        "{m}"
    );
}

/// An actuator limit on the predicted run: case 2 from the paper's ξ_0 asks joint 3 for 127 N·m
/// at the start; with `predict_max_torque = 100` the search moves ξ(0) until no joint needs more
/// than 100 N·m, and the run then keeps to it.
#[test]
fn a_torque_limit_on_the_predicted_run_is_kept_by_the_run() {
    let peak = |out: &aiauv_sim::RunOutput| {
        (1..=8)
            .map(|i| {
                let c = out.trajectory.column(&format!("tau{i}")).unwrap();
                c.iter().fold(0.0f64, |a, v| a.max(v.abs()))
            })
            .fold(0.0, f64::max)
    };
    let mut s = Scenario::paper_case2();
    s.simulation.t_end = 6.0;
    let free = run(&s).unwrap();
    assert!(peak(&free) > 120.0, "{}", peak(&free));

    s.xi.predict_horizon = Some(3.0);
    s.xi.predict_max_torque = Some(100.0);
    s.xi.search_max_evaluations = 200;
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let p = peak(&out);
    assert!(p <= 100.0 + 1e-6 && p > 99.0, "{p}");
    let se = out.summary.xi_search.as_ref().unwrap();
    assert!(se.distance > 0.1);
    assert!(
        se.predicted
            .iter()
            .any(|m| m.name.contains("torque margin of joint 3") && m.margin.abs() < 1e-6),
        "{:?}",
        se.predicted
    );
}

#[test]
fn a_torque_limit_needs_the_aiauv_and_a_positive_value() {
    let mut s = Scenario::paper_case1();
    s.xi.predict_horizon = Some(5.0);
    s.xi.predict_max_torque = Some(-1.0);
    let Err(e @ ScenarioError::Invalid(_)) = prepare(&s) else {
        panic!("accepted")
    };
    let m = e.to_string();
    assert!(
        m.contains("xi.predict_max_torque") && m.contains("-1") && m.contains("aiauv"),
        "{m}"
    );
}
