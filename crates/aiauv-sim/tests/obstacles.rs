//! Obstacles: the barrier's gradient, collision detection naming link and obstacle, bad input,
//! and the scenario syntax.

use aiauv_sim::{
    MotionSpec, ObstacleSpec, PerJoint, Scenario, ScenarioError, ShapeSpec, SimError, prepare, run,
};
use h2hinf::{StateWeights, WeightBlocks};
use nalgebra::Vector3;

/// The paper's case 1 with one static ball.
fn with_ball(centre: [f64; 3], radius: f64) -> Scenario {
    let mut s = Scenario::paper_case1();
    s.obstacles = vec![ObstacleSpec {
        weight: 1.0,
        name: "rock".into(),
        shape: ShapeSpec::Sphere { centre, radius },
        motion: MotionSpec::Static,
    }];
    s
}

/// Every problem `prepare` reports, one per line (panics if the scenario is accepted).
fn problems(s: &Scenario) -> String {
    let Err(ScenarioError::Invalid(p)) = prepare(s) else {
        panic!("accepted")
    };
    p.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join("\n")
}

fn with_obstacles(shape: aiauv_sim::LinkShapeSpec) -> Scenario {
    let mut s = Scenario::paper_case1();
    s.barriers.link_shape = shape;
    s.obstacles = vec![
        ObstacleSpec {
            weight: 2.5,
            name: "ball".into(),
            shape: ShapeSpec::Sphere {
                centre: [0.3, 1.1, 0.1],
                radius: 0.08,
            },
            motion: MotionSpec::ConstantVelocity {
                velocity: [0.0, 0.0, 0.01],
            },
        },
        ObstacleSpec {
            weight: 1.0,
            name: "pipe".into(),
            shape: ShapeSpec::Capsule {
                a: [-1.0, -0.6, 0.2],
                b: [2.0, -0.5, 0.3],
                radius: 0.05,
            },
            motion: MotionSpec::Periodic {
                amplitude: [0.0, 0.1, 0.0],
                period: 5.0,
                phase: 0.3,
            },
        },
        ObstacleSpec {
            weight: 0.5,
            name: "seabed".into(),
            shape: ShapeSpec::HalfSpace {
                point: [0.0, 0.0, -1.2],
                normal: [0.0, 0.1, 1.0],
            },
            motion: MotionSpec::Waypoints {
                times: vec![0.0, 10.0],
                offsets: vec![[0.0; 3], [0.0, 0.0, 0.1]],
            },
        },
    ];
    s
}

/// ∂g^o/∂q through the weights' pull-back against central differences of Q211, for both link
/// shapes, a tilted and shifted base, and a moving obstacle at t = 2 s.
#[test]
fn obstacle_barrier_gradient_matches_finite_difference() {
    for shape in [
        aiauv_sim::LinkShapeSpec::Sphere,
        aiauv_sim::LinkShapeSpec::Capsule,
    ] {
        let mut p = prepare(&with_obstacles(shape)).unwrap();
        let shapes = p.world.shapes(2.0);
        let w = p.game.weights_mut();
        w.context.t = 2.0;
        w.context.obstacles = shapes;
        w.context.base_p = Vector3::new(0.05, -0.02, 0.1);
        w.context.base_r = aiauv_model::dynamics::quat_to_matrix(&[0.9, 0.1, -0.2, 0.3]);
        w.model_mut().beta_c = vec![0.0; 8]; // isolate the obstacle term
        w.model_mut().beta_l = vec![0.0; 8];
        let w = p.game.weights().clone();
        let x: Vec<f64> = (0..16).map(|i| 0.2 * ((i as f64) * 1.3).sin()).collect();
        let mut cache = w.new_cache();
        let mut out = WeightBlocks::zeros(8);
        w.eval(&x, &mut out, &mut cache);
        assert!(cache.go > 0.0);
        let mut cot = WeightBlocks::zeros(8);
        for k in 0..8 {
            cot.q2.q11[k] = 1.0 + 0.1 * k as f64;
        }
        let mut g = vec![0.0; 16];
        w.pullback(&cache, &cot, &mut g);
        let f = |z: &[f64]| {
            let mut o = WeightBlocks::zeros(8);
            let mut c = w.new_cache();
            w.eval(z, &mut o, &mut c);
            (0..8).map(|k| cot.q2.q11[k] * o.q2.q11[k]).sum::<f64>()
        };
        for j in 0..16 {
            let h = 1e-6;
            let (mut zp, mut zm) = (x.clone(), x.clone());
            zp[j] += h;
            zm[j] -= h;
            let fd = (f(&zp) - f(&zm)) / (2.0 * h);
            assert!(
                (fd - g[j]).abs() < 1e-5 * (1.0 + fd.abs()),
                "{shape:?}, x[{j}]: {fd} vs {}",
                g[j]
            );
        }
    }
}

/// A ball in the sweep of link 7: the collision is detected, located and named (link, obstacle,
/// time), with and without the barrier weights (the baseline).
#[test]
fn obstacle_collision_is_detected_and_named() {
    let mut s = Scenario::paper_case1();
    s.barriers.link_shape = aiauv_sim::LinkShapeSpec::Capsule;
    s.obstacles = vec![ObstacleSpec {
        weight: 1.0,
        name: "ball".into(),
        shape: ShapeSpec::Sphere {
            centre: [0.32, 1.0, 0.0],
            radius: 0.08,
        },
        motion: MotionSpec::Static,
    }];
    for sc in [s.clone(), s.baseline()] {
        let out = run(&sc).unwrap();
        let Some(SimError::BarrierCrossed { time, what, .. }) = &out.failure else {
            panic!("{:?}", out.failure)
        };
        assert!(what.contains("link 7 hit obstacle \"ball\""), "{what}");
        assert!(*time > 0.8 && *time < 1.2, "{time}");
        // The closest approach is the clearance at the located contact (not positive).
        let o = &out.summary.obstacles["ball"];
        assert!(
            o.min_clearance <= 0.0 && o.min_clearance > -1e-9 && o.link == 7 && o.time == *time,
            "{o:?}"
        );
        assert_eq!(out.summary.clearance_at_contact, Some(o.min_clearance));
    }
    assert_eq!(s.baseline().weights.beta_o, PerJoint::Scalar(0.0));
}

#[test]
fn obstacle_overlapping_the_initial_configuration_is_refused() {
    // Link 9's centre at t = 0 is near (0.13, -0.01, -0.51).
    let m = problems(&with_ball([0.13, 0.0, -0.5], 0.1));
    assert!(
        m.contains("goal.q_initial") && m.contains("\"rock\"") && m.contains("link"),
        "{m}"
    );
}

#[test]
fn obstacle_overlapping_the_goal_is_refused() {
    // Mirror image: at the goal link 9 is near (0.13, -0.01, 0.51).
    let m = problems(&with_ball([0.13, 0.0, 0.5], 0.1));
    assert!(
        m.contains("goal.q_desired") && m.contains("\"rock\""),
        "{m}"
    );
}

#[test]
fn obstacles_round_trip_through_toml_and_bad_values_are_named() {
    let s = with_obstacles(aiauv_sim::LinkShapeSpec::Capsule);
    let text = s.to_toml();
    assert!(text.contains("[[obstacles]]") && text.contains("kind = \"half-space\""));
    assert!(text.contains("weight = 2.5") && text.contains("weight = 0.5"));
    assert_eq!(Scenario::from_toml(&text).unwrap(), s);
    let mut bad = s.clone();
    bad.obstacles[0].shape = ShapeSpec::Sphere {
        centre: [5.0, 5.0, 5.0],
        radius: -1.0,
    };
    bad.obstacles[1].name = "ball".into();
    bad.obstacles[2].weight = -1.0;
    let m = problems(&bad);
    assert!(
        m.contains("shape.radius") && m.contains("unique") && m.contains("(\"seabed\").weight"),
        "{m}"
    );
    // The link shape is a keyword: anything else is refused when the file is read, by name.
    let text = s
        .to_toml()
        .replace("link_shape = \"capsule\"", "link_shape = \"ellipsoid\"");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("ellipsoid") && e.contains("sphere") && e.contains("capsule"),
        "{e}"
    );
}

/// A wall sweeping in from −y meets whichever configuration reaches out furthest that way. With
/// β^o ≠ 0 the ξ configuration has a pole there too: its crossing stops the run with an error
/// naming the link and the obstacle (it used to index past the joint weights and panic).
#[test]
fn a_moving_wall_reaching_the_xi_configuration_stops_the_run_with_a_named_error() {
    for (dir, who) in [(1.0, "the ξ configuration of link"), (-1.0, "link")] {
        let mut s = Scenario::paper_case1();
        s.weights.beta_o = PerJoint::Scalar(1e-6);
        s.obstacles = vec![ObstacleSpec {
            weight: 1.0,
            name: "wall".into(),
            shape: ShapeSpec::HalfSpace {
                point: [0.0, -3.0 * dir, 0.0],
                normal: [0.0, dir, 0.0],
            },
            // In to y = 0 at 4 s and back out: clear of the start and of the goal.
            motion: MotionSpec::Waypoints {
                times: vec![0.0, 4.0, 8.0],
                offsets: vec![[0.0; 3], [0.0, 3.0 * dir, 0.0], [0.0; 3]],
            },
        }];
        let out = run(&s).unwrap();
        // Next to the ξ configuration's pole the loop is so stiff that the step size may
        // collapse first: then the error says which pole it is next to.
        let what = match &out.failure {
            Some(SimError::BarrierCrossed { what, .. }) => what.clone(),
            Some(SimError::StepSizeTooSmall { cause: Some(c), .. }) => c.clone(),
            other => panic!("{other:?}"),
        };
        assert!(what.contains(who) && what.contains("\"wall\""), "{what}");
    }
}

/// The built-in obstacle scenarios. With the barrier weights the ξ(0) search constrains the
/// predicted run: no collision, every clearance at least 0.02 m, joints within their limits,
/// convergence. The baseline (β = 0: no pole, so nothing to keep off) hits the obstacle, and the
/// error names link, obstacle and time.
fn builtin_avoids_and_baseline_collides(s: Scenario, obstacle: &str, hit: (usize, f64, f64)) {
    let out = run(&s).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let sm = &out.summary;
    let o = &sm.obstacles[obstacle];
    assert!(o.min_clearance > 0.0199, "{o:?}");
    assert!(
        sm.min_clearance > 0.0199 && sm.physical_limits_respected,
        "{sm:?}"
    );
    assert!(
        sm.final_error_norm < 1e-2 && sm.settle_time_1e_2.is_some(),
        "{sm:?}"
    );
    let se = sm.xi_search.as_ref().unwrap();
    assert!(!se.start_feasible && se.predictions > 0);
    for m in &se.predicted {
        assert!(m.margin >= m.required - aiauv_sim::PREDICTED_TOL, "{m:?}");
    }

    let b = run(&s.baseline()).unwrap();
    let Some(SimError::BarrierCrossed { time, what, .. }) = &b.failure else {
        panic!("{:?}", b.failure)
    };
    let want = format!("link {} hit obstacle {obstacle:?}", hit.0);
    assert!(what.contains(&want), "{what}");
    assert!(*time > hit.1 && *time < hit.2, "{time}");
}

#[test]
fn obstacle_pipe_is_avoided_and_hit_without_barriers() {
    builtin_avoids_and_baseline_collides(Scenario::obstacle_pipe(), "pipe", (7, 5.6, 6.0));
}

#[test]
fn obstacle_moving_ball_is_avoided_and_hit_without_barriers() {
    builtin_avoids_and_baseline_collides(Scenario::obstacle_moving_ball(), "ball", (7, 4.3, 4.7));
}
