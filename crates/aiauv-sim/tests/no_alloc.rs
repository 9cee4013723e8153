//! The control step and the integration step allocate nothing.

use aiauv_sim::ode::{Method, Stepper};
use aiauv_sim::{DoubleIntegratorLoop, Scenario, XiMode, prepare};

#[global_allocator]
static A: alloc_counter::Counting = alloc_counter::Counting;

#[test]
fn controller_evaluation_and_integration_steps_allocate_nothing() {
    let mut p = prepare(&Scenario::paper_case1()).unwrap();
    let XiMode::Search { from: xi, .. } = p.xi.clone() else {
        unreachable!()
    };
    let mut y = p.x0();
    y.extend_from_slice(&xi);
    y.extend_from_slice(&[0.0, 0.0]);
    let x = p.x0();
    p.controller.evaluate(&x, &xi).unwrap();
    let n = alloc_counter::count(|| {
        for _ in 0..100 {
            p.controller.evaluate(&x, &xi).unwrap();
        }
    });
    assert_eq!(n, 0, "controller evaluation allocated");
    let n = alloc_counter::count(|| {
        for _ in 0..100 {
            p.controller.certify(&x, &xi).unwrap();
        }
    });
    assert_eq!(n, 0, "controller certificate allocated");
    for method in [
        Method::Dopri5 {
            rtol: 1e-9,
            atol: 1e-9,
        },
        Method::Rk4 { h: 1e-3 },
    ] {
        let mut stepper = Stepper::new(method, 0.0, &y, 1e-4);
        let mut sys = DoubleIntegratorLoop {
            ctrl: &mut p.controller,
            worst_case: true,
        };
        stepper.step(&mut sys, 30.0).unwrap();
        let mut out = vec![0.0; y.len()];
        let n = alloc_counter::count(|| {
            for _ in 0..50 {
                stepper.step(&mut sys, 30.0).unwrap();
                stepper.interpolate(0.5 * (stepper.t_prev() + stepper.t()), &mut out);
            }
        });
        assert_eq!(n, 0, "{method:?} step allocated");
    }
    // The closed loop on the AIAUV with inexact estimates (case 2).
    let mut p2 = prepare(&Scenario::paper_case2()).unwrap();
    let x0 = p2.x0();
    let mut sys = aiauv_sim::plant_loop(&mut p2, false);
    let y = aiauv_sim::ClosedLoop::initial_state(&sys, &x0, &xi);
    let mut dy = vec![0.0; y.len()];
    aiauv_sim::ode::OdeSystem::rhs(&mut sys, 0.0, &y, &mut dy).unwrap();
    let n = alloc_counter::count(|| {
        for _ in 0..50 {
            aiauv_sim::ode::OdeSystem::rhs(&mut sys, 0.0, &y, &mut dy).unwrap();
        }
    });
    assert_eq!(n, 0, "plant loop allocated");
}
