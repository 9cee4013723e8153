//! How the filter's rows give way: a row that cannot hold relaxes itself alone, and a row that
//! starts approaching too fast for its α gets its own α₁ so that ψ₁(0) ≥ 0.

use aiauv_control::filter::RowKind;
use aiauv_control::{Controller, MarginId, Measurement, ObstacleState, fixtures};
use aiauv_model::geometry::Shape;
use nalgebra::Vector3;

/// The double integrator (a fixed base) among two obstacles, torques free, the worst-case
/// disturbance off: the filter's rows on every link.
fn controller(ball: Shape, rock: Shape) -> Controller {
    Controller::new(config(ball, rock), &["ball".into(), "rock".into()]).unwrap()
}

/// The settings of [`controller`].
fn config(ball: Shape, rock: Shape) -> aiauv_control::ControllerConfig {
    let mut cfg = fixtures::paper_case2_filtered(1e-3, &[ball, rock], None);
    cfg.vehicle = None;
    cfg.inject_worst_case = false;
    cfg.filter.as_mut().unwrap().torque_limit = None;
    cfg
}

/// A rock beside link 9 at the start pose (0.175 m off its middle), and a ball 0.005 m from
/// link 1's capsule (radius 0.085), inside the 0.02 m clearance.
fn rock_and_grazing_ball() -> (Shape, Shape) {
    let ch = aiauv_model::Chain::paper();
    let mut pose = ch.new_pose();
    ch.pose_into(&fixtures::Q_INITIAL, &mut pose);
    let (a, b) = (
        pose.origins[8],
        pose.origins[8] + pose.rotations[8].column(0) * ch.lengths()[8],
    );
    let rock = Shape::Sphere {
        radius: 0.05,
        centre: (a + b) * 0.5 - Vector3::x() * 0.175,
    };
    let grazing = Shape::Sphere {
        radius: 0.05,
        centre: Vector3::new(0.3, -0.14, 0.0),
    };
    (rock, grazing)
}

fn row_of(c: &Controller, obstacle: usize, link: usize) -> usize {
    c.filter()
        .unwrap()
        .rows()
        .iter()
        .position(|k| {
            *k == RowKind::Barrier {
                id: MarginId::Obstacle { obstacle, link },
                upper: false,
            }
        })
        .unwrap()
}

/// A ball grazing link 1 (on a fixed base: its rows have `a_h ≡ 0`, nothing can move it) at
/// 1.5 m/s while link 9 brakes against a rock: the ball's row relaxes alone, and the input is
/// the one the filter gives with the ball far away, the rock's row held exactly. With one slack
/// shared by every contact row (the filter before) this relaxed the rock's row too.
#[test]
fn a_row_that_cannot_hold_relaxes_only_itself() {
    let (rock, grazing) = rock_and_grazing_ball();
    let far = Shape::Sphere {
        radius: 0.05,
        centre: Vector3::new(50.0, 0.0, 0.0),
    };
    let qdot = [0.0; 8];
    let command = |ball: Shape, v: Vector3<f64>| {
        let mut c = controller(ball, rock);
        let obs = [
            ObstacleState {
                shape: ball,
                velocity: v,
                velocity_error: 0.0,
            },
            ObstacleState {
                shape: rock,
                velocity: Vector3::zeros(),
                velocity_error: 0.0,
            },
        ];
        let m = Measurement {
            obstacles: &obs,
            ..Measurement::joints(&fixtures::Q_INITIAL, &qdot)
        };
        let u = c.update(0.0, &m).unwrap().to_vec();
        (c, u)
    };
    let (free, u_free) = command(far, Vector3::zeros());
    let (c, u) = command(grazing, Vector3::new(0.0, 1.5, 0.0));
    let f = c.filter().unwrap();
    let (ball_row, rock_row) = (row_of(&c, 0, 0), row_of(&c, 1, 8));
    assert!(free.filter().unwrap().multipliers()[rock_row] > 0.0);
    assert!(f.slacks()[ball_row] > 0.0, "{:?}", f.report());
    assert_eq!(f.report().relaxed_rows, 1, "{:?}", f.report());
    // The ball is inside the clearance: its rows are outside their safe sets (h < 0), counted
    // from the rows' own h; one relaxed row needs no slack shared by its class.
    let outside = (0..f.rows().len())
        .filter_map(|k| f.row_terms(k))
        .filter(|t| t.h < -1e-9)
        .count();
    assert!(outside >= 1);
    assert_eq!(f.report().outside, outside);
    assert!(!f.report().shared_slack);
    let (ar, br) = f.row(rock_row);
    let held: f64 = ar.iter().zip(c.u_applied()).map(|(x, y)| x * y).sum();
    assert!(
        (held - br).abs() <= 1e-9 * br.abs().max(1.0),
        "{held} vs {br}"
    );
    for i in 0..8 {
        assert!(
            (u[i] - u_free[i]).abs() < 1e-9,
            "{i}: {} vs {}",
            u[i],
            u_free[i]
        );
    }
}

/// An obstacle 0.03 m from link 9 closing at 0.3 m/s: with α₁ = 5, ψ₁(0) = ḣ + α₁h < 0 and the
/// row is broken from the first instant whatever the input. The first call gives the row
/// α₁ = −ḣ/h, which makes ψ₁(0) = 0; later calls keep it; the other rows keep the class's α.
#[test]
fn a_fast_close_start_gets_its_own_alpha() {
    let ch = aiauv_model::Chain::paper();
    let mut pose = ch.new_pose();
    ch.pose_into(&fixtures::Q_INITIAL, &mut pose);
    let (a, b) = (
        pose.origins[8],
        pose.origins[8] + pose.rotations[8].column(0) * ch.lengths()[8],
    );
    let (mid, e) = ((a + b) * 0.5, (b - a).normalize());
    // 0.03 m clearance (h = 0.01 m), perpendicular to the capsule's axis (radius 0.085).
    let out = (-Vector3::x() + e * e.x).normalize();
    let ball = Shape::Sphere {
        radius: 0.05,
        centre: mid + out * (0.085 + 0.05 + 0.03),
    };
    let far = Shape::Sphere {
        radius: 0.05,
        centre: Vector3::new(50.0, 0.0, 0.0),
    };
    let mut c = controller(ball, far);
    let obs = [
        ObstacleState {
            shape: ball,
            velocity: -out * 0.3,
            velocity_error: 0.0,
        },
        ObstacleState {
            shape: far,
            velocity: Vector3::zeros(),
            velocity_error: 0.0,
        },
    ];
    let qdot = [0.0; 8];
    let m = Measurement {
        obstacles: &obs,
        ..Measurement::joints(&fixtures::Q_INITIAL, &qdot)
    };
    c.update(0.0, &m).unwrap();
    let f = c.filter().unwrap();
    let k = row_of(&c, 0, 8);
    let t = f.row_terms(k).unwrap();
    assert!(
        t.hdot < 0.0 && t.h > 0.0 && t.hdot + 5.0 * t.h < 0.0,
        "{t:?}"
    );
    let alpha1 = f.row_alpha()[k];
    assert!((alpha1 - (-t.hdot / t.h)).abs() < 1e-9 * alpha1, "{alpha1}");
    assert!((t.hdot + alpha1 * t.h).abs() < 1e-12);
    assert!(f.report().raised_alpha >= 1);
    let unchanged = row_of(&c, 1, 8);
    assert_eq!(f.row_alpha()[unchanged], 5.0);
    c.update(1e-3, &m).unwrap();
    assert_eq!(c.filter().unwrap().row_alpha()[k], alpha1);
    assert_eq!(c.filter().unwrap().report().raised_alpha, 0);
}

/// The QP budget (`max_qp_iterations`): the grazing ball of the test above, measured twice in
/// the same state. Unbounded, the second call solves the relaxed program again (the ball's row
/// cannot hold; ξ has moved, so its input is not the first one). With a budget of one iteration
/// the second call cannot reach the relaxed program: it holds the first call's input bit for
/// bit and says so; the first call is never bounded (it checks ψ₁(0)).
#[test]
fn a_call_out_of_its_qp_budget_holds_the_last_input() {
    let (rock, grazing) = rock_and_grazing_ball();
    let obs = [
        ObstacleState {
            shape: grazing,
            velocity: Vector3::new(0.0, 1.5, 0.0),
            velocity_error: 0.0,
        },
        ObstacleState {
            shape: rock,
            velocity: Vector3::zeros(),
            velocity_error: 0.0,
        },
    ];
    let qdot = [0.0; 8];
    let m = Measurement {
        obstacles: &obs,
        ..Measurement::joints(&fixtures::Q_INITIAL, &qdot)
    };
    let run = |budget: Option<usize>| {
        let mut cfg = config(grazing, rock);
        cfg.filter.as_mut().unwrap().max_qp_iterations = budget;
        let mut c = Controller::new(cfg, &["ball".into(), "rock".into()]).unwrap();
        c.update(0.0, &m).unwrap();
        let first = c.filter().unwrap();
        assert!(!first.report().held);
        assert!(first.report().relaxed_rows >= 1, "{:?}", first.report());
        let u_first = first.input().to_vec();
        c.update(1e-3, &m).unwrap();
        (c, u_first)
    };
    let (free, u0) = run(None);
    let f = free.filter().unwrap();
    assert!(!f.report().held);
    assert!(f.qp_work() > 1, "the relaxed program takes {}", f.qp_work());
    assert!(f.report().relaxed_rows >= 1, "{:?}", f.report());
    // ξ moved over the period: the solved input is not the first one (holding is visible).
    assert!(f.input().iter().zip(&u0).any(|(x, y)| (x - y).abs() > 1e-3));
    let (held, u0) = run(Some(1));
    let f = held.filter().unwrap();
    assert!(f.report().held, "{:?}", f.report());
    assert!(f.qp_work() <= 2, "{} iterations", f.qp_work());
    assert_eq!(f.input(), &u0[..]);
    assert_eq!(f.report().relaxed_rows, 0);
}

/// `evaluate_game` (what a recorded row of a held command evaluates) leaves the command, `u*`
/// and the filter — its disturbance observer included — as the last update left them, and gives
/// the certificate a full evaluation at the same measurement and ξ gives, bit for bit.
#[test]
fn evaluating_the_game_alone_leaves_the_command_and_the_filter() {
    let ball = Shape::Sphere {
        radius: 0.05,
        centre: Vector3::new(0.3, -0.14, 0.0),
    };
    let obs = [ObstacleState {
        shape: ball,
        velocity: Vector3::new(0.0, 1.5, 0.0),
        velocity_error: 0.0,
    }];
    let qdot = [0.0; 8];
    let m = Measurement {
        obstacles: &obs,
        ..Measurement::joints(&fixtures::Q_INITIAL, &qdot)
    };
    let make = || {
        let mut cfg = fixtures::paper_case2_filtered(1e-3, &[ball], None);
        cfg.vehicle = None;
        let f = cfg.filter.as_mut().unwrap();
        f.torque_limit = None;
        f.observer = Some(aiauv_control::filter::ObserverConfig {
            gain: 50.0,
            rate_bound: 5.0,
        });
        let mut c = Controller::new(cfg, &["ball".into()]).unwrap();
        c.update(0.0, &m).unwrap();
        c
    };
    let mut c = make();
    let (command, u_star) = (c.command().to_vec(), c.u_star().to_vec());
    let (input, report) = (
        c.filter().unwrap().input().to_vec(),
        c.filter().unwrap().report(),
    );
    let observer = format!("{:?}", c.filter().unwrap().observer());
    let xi = c.xi().to_vec();
    let later = [0.1; 8];
    let moved = Measurement {
        obstacles: &obs,
        ..Measurement::joints(&fixtures::Q_DESIRED, &later)
    };
    c.evaluate_game(0.005, &moved, &xi).unwrap();
    assert_eq!(c.command(), &command[..]);
    assert_eq!(c.u_star(), &u_star[..]);
    assert_eq!(c.filter().unwrap().input(), &input[..]);
    assert_eq!(c.filter().unwrap().report(), report);
    assert_eq!(format!("{:?}", c.filter().unwrap().observer()), observer);
    let k = c.certificate().unwrap();
    let mut full = make();
    full.evaluate(0.005, &moved, &xi).unwrap();
    assert_eq!(full.certificate().unwrap(), k);
    // The full evaluation re-solved the filter at the new measurement, and gave the observer
    // the prediction of a command that was never applied.
    assert_ne!(full.filter().unwrap().input(), &input[..]);
    assert_ne!(format!("{:?}", full.filter().unwrap().observer()), observer);
}
