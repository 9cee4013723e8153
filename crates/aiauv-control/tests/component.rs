//! The controller component: allocation-free and panic-free `update`, the stated discretisation
//! of (11), the reference and the tracking error state.

use aiauv_control::{
    ControlError, Controller, ControllerConfig, Measurement, Reference, XiIntegrator, fixtures,
};

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn config(dt: f64, xi: XiIntegrator) -> ControllerConfig {
    ControllerConfig {
        xi_integrator: xi,
        ..fixtures::paper_double_integrator(dt)
    }
}

use fixtures::near_goal;

#[test]
fn update_allocates_nothing() {
    // The counter sees an allocation when there is one.
    assert_eq!(
        test_support::count(|| drop(std::hint::black_box(vec![1u8]))),
        1
    );
    for cfg in [
        fixtures::paper_double_integrator(1e-3),
        fixtures::paper_case2(1e-3),
    ] {
        let mut c = Controller::new(cfg, &[]).unwrap();
        let (q, qdot, xi) = near_goal();
        c.set_xi(&xi).unwrap();
        let m = Measurement::joints(&q, &qdot);
        c.update(0.0, &m).unwrap();
        let n = test_support::count(|| {
            for k in 1..200 {
                c.update(k as f64 * 1e-3, &m).unwrap();
                c.certificate().unwrap();
                c.margins();
            }
        });
        assert_eq!(n, 0, "update allocated");
    }
}

/// Bad measurements are typed errors, never panics, and leave ξ as it was.
#[test]
fn bad_measurements_are_typed_errors() {
    let mut c = Controller::new(fixtures::paper_case2(1e-3), &[]).unwrap();
    let (q, qdot, xi) = near_goal();
    c.set_xi(&xi).unwrap();
    let mut bad_q = q;
    bad_q[3] = f64::NAN;
    let e = c
        .update(0.0, &Measurement::joints(&bad_q, &qdot))
        .unwrap_err();
    assert!(
        matches!(
            e,
            ControlError::NonFiniteMeasurement {
                what: "q",
                index: 3,
                ..
            }
        ),
        "{e}"
    );
    let e = c
        .update(0.0, &Measurement::joints(&q[..7], &qdot))
        .unwrap_err();
    assert!(
        matches!(
            e,
            ControlError::WrongLength {
                what: "q",
                expected: 8,
                found: 7
            }
        ),
        "{e}"
    );
    let mut m = Measurement::joints(&q, &qdot);
    m.base_orientation = [0.0; 4];
    assert!(matches!(
        c.update(0.0, &m),
        Err(ControlError::BadQuaternion { .. })
    ));
    m.base_orientation = [1.0, 0.0, 0.0, 0.0];
    m.base_twist[4] = f64::INFINITY;
    let e = c.update(0.0, &m).unwrap_err();
    assert!(e.to_string().contains("base_twist[4]"), "{e}");
    assert_eq!(c.xi(), &xi[..], "ξ changed on a refused call");
    // A period that is no period is refused at construction.
    let e = Controller::new(fixtures::paper_case2(0.0), &[]).unwrap_err();
    assert!(e.to_string().contains("dt = 0"), "{e}");
}

/// ξ over one period, `x` held: the fixed-step methods converge to the exact flow of (11) with
/// `x` frozen at their order (error ratio 2^p when dt halves), and the adaptive one meets its
/// tolerance. The reference is 4096 RK4 substeps.
#[test]
fn xi_step_is_the_stated_discretisation_of_eq11() {
    let (q, qdot, xi) = near_goal();
    let m = Measurement::joints(&q, &qdot);
    let after = |dt: f64, method: XiIntegrator| {
        let mut c = Controller::new(config(dt, method), &[]).unwrap();
        c.set_xi(&xi).unwrap();
        c.update(0.0, &m).unwrap();
        c.xi().to_vec()
    };
    let dist = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    };
    for (method, order) in [
        (XiIntegrator::Euler { substeps: 1 }, 1.0),
        (XiIntegrator::Heun { substeps: 1 }, 2.0),
        (XiIntegrator::Rk4 { substeps: 1 }, 4.0),
    ] {
        let dt = 2e-3;
        let e1 = dist(
            &after(dt, method),
            &after(dt, XiIntegrator::Rk4 { substeps: 4096 }),
        );
        let e2 = dist(
            &after(dt / 2.0, method),
            &after(dt / 2.0, XiIntegrator::Rk4 { substeps: 4096 }),
        );
        // One step: local error O(dt^(p+1)).
        let rate = (e1 / e2).log2();
        assert!(
            (rate - (order + 1.0)).abs() < 0.3,
            "{method:?}: local errors {e1:e}, {e2:e}, rate {rate}"
        );
    }
    let exact = after(0.02, XiIntegrator::Rk4 { substeps: 4096 });
    let got = after(0.02, XiIntegrator::default());
    let scale = 1.0 + exact.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    assert!(dist(&got, &exact) < 1e-5 * scale, "{}", dist(&got, &exact));
}

/// The reference's q̇_d and q̈_d are the derivatives of its q_d (central differences), waypoints
/// rest at each waypoint and hold outside their span.
#[test]
fn reference_derivatives_match_finite_differences() {
    let n = 2;
    let refs = [
        Reference::Waypoints {
            times: vec![1.0, 3.0, 4.5],
            points: vec![vec![0.0, 1.0], vec![0.5, -0.5], vec![0.2, 0.0]],
        },
        Reference::Sinusoid {
            centre: vec![0.1, -0.2],
            amplitude: vec![0.3, 0.2],
            period: 2.5,
            phase: vec![0.0, 1.0],
        },
    ];
    let eval = |r: &Reference, t: f64| {
        let (mut a, mut b, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        r.eval(t, &mut a, &mut b, &mut c);
        (a, b, c)
    };
    for r in &refs {
        r.validate(n).unwrap();
        for k in 0..200 {
            let t = 0.5 + 0.0237 * k as f64;
            let h = 1e-5;
            let (p, v, a) = eval(r, t);
            let (pp, vp, _) = eval(r, t + h);
            let (pm, vm, _) = eval(r, t - h);
            for i in 0..n {
                // Central differences of smooth functions: error ~ h² |q'''| ≈ 1e-9 here.
                assert!(
                    (v[i] - (pp[i] - pm[i]) / (2.0 * h)).abs() < 1e-7,
                    "{r:?} t={t}"
                );
                assert!(
                    (a[i] - (vp[i] - vm[i]) / (2.0 * h)).abs() < 1e-6,
                    "{r:?} t={t}"
                );
                assert!(p[i].is_finite());
            }
        }
    }
    let (p, v, a) = eval(&refs[0], 3.0);
    assert_eq!((p, v, a), (vec![0.5, -0.5], vec![0.0; 2], vec![0.0; 2]));
    assert_eq!(eval(&refs[0], 0.0).0, vec![0.0, 1.0]);
    assert_eq!(eval(&refs[0], 9.0).0, vec![0.2, 0.0]);
    let bad = Reference::Waypoints {
        times: vec![1.0, 1.0],
        points: vec![vec![0.0; 2], vec![1.0; 2]],
    };
    assert!(
        bad.validate(2)
            .unwrap_err()
            .to_string()
            .contains("increase")
    );
}

/// Tracking: the error state is `[q - q_d(t); q̇ - q̇_d(t)]` and the command of a double
/// integrator is `u* + w* + q̈_d(t)`.
#[test]
fn tracking_error_state_and_feed_forward() {
    let r = Reference::Sinusoid {
        centre: fixtures::Q_DESIRED.to_vec(),
        amplitude: vec![0.2; 8],
        period: 4.0,
        phase: vec![0.3; 8],
    };
    let mut c = Controller::new(
        ControllerConfig {
            reference: r.clone(),
            ..config(1e-3, XiIntegrator::default())
        },
        &[],
    )
    .unwrap();
    let (q, qdot, xi) = near_goal();
    c.set_xi(&xi).unwrap();
    let t = 1.3;
    let cmd = c
        .update(t, &Measurement::joints(&q, &qdot))
        .unwrap()
        .to_vec();
    let (mut qd, mut vd, mut ad) = (vec![0.0; 8], vec![0.0; 8], vec![0.0; 8]);
    r.eval(t, &mut qd, &mut vd, &mut ad);
    // The call reports the reference it used.
    assert_eq!(
        (c.q_desired(), c.qd_desired(), c.qdd_desired()),
        (&qd[..], &vd[..], &ad[..])
    );
    for i in 0..8 {
        assert_eq!(c.error_state()[i], q[i] - qd[i]);
        assert_eq!(c.error_state()[8 + i], qdot[i] - vd[i]);
        assert_eq!(cmd[i], c.u_star()[i] + c.w_star()[i] + ad[i]);
        assert!(ad[i] != 0.0);
    }
}

/// Time runs forward: a time that is not finite, or before the last update's, is a typed error
/// naming both times, and leaves ξ as it was; `set_xi` (a reset) starts time again.
#[test]
fn time_that_is_not_finite_or_runs_backwards_is_refused() {
    let mut c = Controller::new(fixtures::paper_case2(1e-3), &[]).unwrap();
    let (q, qdot, xi) = near_goal();
    c.set_xi(&xi).unwrap();
    let m = Measurement::joints(&q, &qdot);
    let e = c.update(f64::NAN, &m).unwrap_err();
    assert!(matches!(e, ControlError::BadTime { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "t = NaN s is invalid: a finite time is needed"
    );
    assert!(c.observe(f64::INFINITY, &m).is_err());
    c.update(0.5, &m).unwrap();
    c.update(0.5, &m).unwrap();
    let before = c.xi().to_vec();
    let e = c.update(0.25, &m).unwrap_err();
    assert!(
        e.to_string().starts_with(
            "t = 0.25 s is invalid: a finite time at or after the last update's (0.5 s)"
        ),
        "{e}"
    );
    assert_eq!(c.xi(), &before[..]);
    c.set_xi(&xi).unwrap();
    c.update(0.0, &m).unwrap();
}

/// With a fall-back the component commands in every call: ξ past a pole of the weights makes
/// the game refuse (an error without the fall-back), and the braking nominal `u = −k q̇` goes
/// out instead, ξ held, the status saying so; a ξ step out of substeps keeps the part it made.
#[test]
fn the_fallback_always_commands_and_says_why() {
    let (q, qdot, mut xi) = near_goal();
    // Joint 3's ξ configuration on its barrier limit q_lim: the pole of the weight (47).
    xi[2] = fixtures::Q_LIM - fixtures::Q_DESIRED[2];
    assert_eq!(xi[2] + fixtures::Q_DESIRED[2], fixtures::Q_LIM);
    let m = Measurement::joints(&q, &qdot);
    let mut plain =
        Controller::new(config(1e-3, XiIntegrator::Euler { substeps: 1 }), &[]).unwrap();
    plain.set_xi(&xi).unwrap();
    assert!(matches!(plain.update(0.0, &m), Err(ControlError::Game(_))));
    let cfg = ControllerConfig {
        fallback: Some(aiauv_control::Fallback { damping: 3.0 }),
        inject_worst_case: false,
        ..config(1e-3, XiIntegrator::Euler { substeps: 1 })
    };
    let mut c = Controller::new(cfg, &[]).unwrap();
    c.set_xi(&xi).unwrap();
    let a = c.update(0.0, &m).unwrap().to_vec();
    assert_eq!(
        c.status(),
        aiauv_control::UpdateStatus::Fallback { in_xi_step: false }
    );
    for i in 0..8 {
        assert_eq!(a[i], -3.0 * qdot[i]);
    }
    assert_eq!(c.xi(), &xi[..]);
    // Back off the pole: the game's command again.
    let (_, _, good) = near_goal();
    c.set_xi(&good).unwrap();
    c.update(1e-3, &m).unwrap();
    assert_eq!(c.status(), aiauv_control::UpdateStatus::Nominal);
    // An adaptive step allowed one substep where it needs more keeps what it reached.
    let cfg = ControllerConfig {
        fallback: Some(aiauv_control::Fallback::default()),
        xi0: fixtures::XI_0.to_vec(),
        ..config(
            0.1,
            XiIntegrator::Adaptive {
                tol: 1e-9,
                max_substeps: 1,
            },
        )
    };
    let mut c = Controller::new(cfg, &[]).unwrap();
    let (q0, z) = (fixtures::Q_INITIAL, [0.0; 8]);
    c.update(0.0, &Measurement::joints(&q0, &z)).unwrap();
    match c.status() {
        aiauv_control::UpdateStatus::XiTruncated { reached } => {
            assert!(reached < 0.1, "{reached}")
        }
        other => panic!("{other:?}"),
    }
}

/// An obstacle's velocity error bound that is no bound (negative, NaN, infinite) is refused,
/// naming the obstacle and the value; 0 and a positive bound are taken.
#[test]
fn a_velocity_error_that_is_no_bound_is_refused() {
    use aiauv_control::ObstacleState;
    use aiauv_model::geometry::Shape;
    use nalgebra::Vector3;
    let ball = Shape::Sphere {
        radius: 0.1,
        centre: Vector3::new(0.40, 1.09, -0.60),
    };
    let cfg = fixtures::paper_case2_filtered(1e-3, &[ball], None);
    let mut c = Controller::new(cfg, &["ball".to_string()]).unwrap();
    let (q, qdot, xi) = near_goal();
    c.set_xi(&xi).unwrap();
    for (bound, ok) in [
        (0.0, true),
        (0.05, true),
        (-0.01, false),
        (f64::NAN, false),
        (f64::INFINITY, false),
    ] {
        let obstacles = [ObstacleState {
            shape: ball,
            velocity: Vector3::new(0.0, -0.15, 0.0),
            velocity_error: bound,
        }];
        let m = Measurement {
            obstacles: &obstacles,
            ..Measurement::joints(&q, &qdot)
        };
        match c.update(0.0, &m) {
            Ok(_) => assert!(ok, "{bound} taken"),
            Err(e) => {
                assert!(!ok, "{bound}: {e}");
                assert!(
                    matches!(e, ControlError::BadVelocityError { index: 0, .. }),
                    "{e}"
                );
                let text = e.to_string();
                assert!(
                    text.contains("velocity_error") && text.contains("≥ 0"),
                    "{text}"
                );
            }
        }
    }
}
