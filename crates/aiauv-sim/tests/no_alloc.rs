//! The control step and the integration step allocate nothing.

use aiauv_sim::closed_loop::{ContinuousLoop, SimPlant};
use aiauv_sim::ode::{Method, OdeSystem, Stepper};
use aiauv_sim::{Scenario, XiMode, prepare};

#[global_allocator]
static A: test_support::Counting = test_support::Counting;

fn xi_0(p: &aiauv_sim::Prepared) -> Vec<f64> {
    let XiMode::Search { from, .. } = p.xi.clone() else {
        unreachable!()
    };
    from
}

#[test]
fn controller_evaluation_and_integration_steps_allocate_nothing() {
    let mut p = prepare(&Scenario::paper_case1()).unwrap();
    let xi = xi_0(&p);
    let x = p.x0();
    p.game.evaluate(&x, &xi).unwrap();
    let n = test_support::count(|| {
        for _ in 0..100 {
            p.game.evaluate(&x, &xi).unwrap();
        }
    });
    assert_eq!(n, 0, "controller evaluation allocated");
    let n = test_support::count(|| {
        for _ in 0..100 {
            p.game.certify(&x, &xi).unwrap();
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
        let ctrl = p.controller(&xi, 1e-3).unwrap();
        let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
        let mut sys = ContinuousLoop::new(ctrl, plant, p.world.clone(), true);
        let y = sys.initial_state(&p.q0, &p.qdot0, &xi);
        let mut stepper = Stepper::new(method, 0.0, &y, 1e-4);
        stepper.step(&mut sys, 30.0).unwrap();
        let mut out = vec![0.0; y.len()];
        let n = test_support::count(|| {
            for _ in 0..50 {
                stepper.step(&mut sys, 30.0).unwrap();
                stepper.interpolate(0.5 * (stepper.t_prev() + stepper.t()), &mut out);
            }
        });
        assert_eq!(n, 0, "{method:?} step allocated");
    }
}

#[test]
fn continuous_loop_on_the_aiauv_allocates_nothing() {
    // The closed loop on the AIAUV with inexact estimates and an obstacle (the pipe).
    // Case 2 also in a current with a depth profile and gusts (the plant at its time).
    let mut ocean = Scenario::paper_case2();
    ocean.current = Some(aiauv_sim::CurrentSpec {
        velocity: [0.2, 0.0, 0.0],
        reference_z: 0.0,
        gradient: [0.01, 0.0],
        gauss_markov: Some(aiauv_sim::GaussMarkovSpec {
            sigma: [0.05, 0.05, 0.01],
            time_constant: 10.0,
            seed: 1,
            step: None,
        }),
    });
    // The pipe with the artificial potential field's command added to u*.
    let mut field = Scenario::obstacle_pipe();
    field.name = "obstacle-pipe-potential".into();
    field.potential = Some(aiauv_sim::PotentialSpec {
        gain: 1e-4,
        range: 0.5,
        clearance: 0.02,
    });
    // The pipe with the MPC's first input change added to u* (its rows screened in: the pipe
    // is within its range of the start).
    let mut mpc = Scenario::obstacle_pipe();
    mpc.name = "obstacle-pipe-mpc".into();
    mpc.mpc = Some(aiauv_sim::MpcSpec {
        range: 1.0,
        clearance: 0.02,
        ..aiauv_sim::MpcSpec::new(10, 0.05)
    });
    for s in [
        Scenario::paper_case2(),
        Scenario::obstacle_pipe(),
        ocean,
        field,
        mpc,
    ] {
        let p = prepare(&s).unwrap();
        let xi = xi_0(&p);
        let ctrl = p.controller(&xi, 1e-3).unwrap();
        let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
        let mut sys = ContinuousLoop::new(ctrl, plant, p.world.clone(), false);
        let y = sys.initial_state(&p.q0, &p.qdot0, &xi);
        let mut dy = vec![0.0; y.len()];
        sys.rhs(0.0, &y, &mut dy).unwrap();
        let n = test_support::count(|| {
            for k in 0..50 {
                sys.rhs(0.1 + 0.3 * k as f64, &y, &mut dy).unwrap();
            }
        });
        assert_eq!(n, 0, "{}: plant loop allocated", s.name);
    }
}

/// The held loop with `[hardware]` (sensors with a latency queue, a delayed command, torque and
/// thruster lags) allocates nothing in its calls, its right-hand side and its fixed steps with
/// a lazy stop.
#[test]
fn held_loop_with_hardware_allocates_nothing() {
    use aiauv_sim::closed_loop::{ActuatorConfig, Hardware, HeldLoop, SensorConfig};
    let p = prepare(&Scenario::paper_case2_station()).unwrap();
    let xi = xi_0(&p);
    let period = 2e-3;
    let ctrl = p.controller(&xi, period).unwrap();
    let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
    let hw = Hardware {
        sensors: SensorConfig {
            seed: 3,
            encoder_noise: 1e-3,
            encoder_resolution: 1e-4,
            differentiated: true,
            joint_velocity_noise: 1e-3,
            base_position_noise: 0.01,
            base_attitude_noise: 1e-3,
            base_velocity_noise: 1e-3,
            base_rate_noise: 1e-3,
            base_period: Some(0.01),
            base_latency: 0.05,
        },
        actuators: ActuatorConfig {
            delay: 0.005,
            torque_time_constant: 0.02,
            thruster_time_constant: 0.1,
            thruster_rate_limit: 50.0,
        },
    };
    let mut sys =
        HeldLoop::new(ctrl, plant, p.world.clone(), false).with_hardware(&hw, period, 1.0);
    let y0 = sys.initial_state(&p.q0, &p.qdot0);
    let mut stepper = Stepper::new(Method::Rk4 { h: period }, 0.0, &y0, 0.0);
    stepper.set_lazy_stop(true);
    let mut y = y0.clone();
    // Past the first calls (ξ's stiff start) and the latencies, so the queues are in use.
    for k in 0..40 {
        let t = k as f64 * period;
        y.copy_from_slice(stepper.y());
        sys.call(t, &y).unwrap();
        stepper.reset(t, &y, period);
        stepper.step(&mut sys, t + period).unwrap();
    }
    let n = test_support::count(|| {
        for k in 40..80 {
            let t = k as f64 * period;
            y.copy_from_slice(stepper.y());
            sys.call(t, &y).unwrap();
            sys.deliver(t + 0.5 * period);
            stepper.reset(t, &y, period);
            stepper.step(&mut sys, t + period).unwrap();
        }
    });
    assert_eq!(n, 0, "the held loop with hardware allocated");
}

#[test]
fn held_loop_with_perception_allocates_nothing() {
    use aiauv_sim::closed_loop::{HeldLoop, PerceptionConfig};
    let p = prepare(&Scenario::obstacle_moving_ball_filter()).unwrap();
    let xi = xi_0(&p);
    let period = 5e-3;
    let ctrl = p.controller(&xi, period).unwrap();
    let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
    let cfg = PerceptionConfig {
        seed: 1,
        period: 0.05,
        position_noise: 0.01,
        latency: 0.03,
        dropout: 0.2,
        range: f64::INFINITY,
        process_noise: 1e-4,
        initial_speed_sigma: 1.0,
        k_sigma: 3.0,
        velocity_horizon: 0.4,
        max_inflation: 0.1,
        warm_up: 0.5,
    };
    let mut sys = HeldLoop::new(ctrl, plant, p.world.clone(), false)
        .with_perception(&cfg, period)
        .unwrap();
    let y0 = sys.initial_state(&p.q0, &p.qdot0);
    // The first call primes the tracks over the warm-up (ten sonar ticks before t = 0); it
    // allocates what the first call without a warm-up does (the controller's first update),
    // nothing more.
    let mut fresh = sys.clone();
    let n0 = test_support::count(|| fresh.call(0.0, &y0).unwrap());
    let primed = fresh.perception().unwrap().detections();
    assert!(primed >= 5, "{primed} detections");
    let blind = HeldLoop::new(
        p.controller(&xi, period).unwrap(),
        SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap(),
        p.world.clone(),
        false,
    )
    .with_perception(
        &PerceptionConfig {
            warm_up: 0.0,
            ..cfg.clone()
        },
        period,
    )
    .unwrap();
    // A clone as well (clones of the controller's buffers may grow at their first use).
    let mut blind = blind.clone();
    let n_blind = test_support::count(|| blind.call(0.0, &y0).unwrap());
    assert_eq!(n0, n_blind, "the warm-up of the perception allocated");
    let mut stepper = Stepper::new(Method::Rk4 { h: period }, 0.0, &y0, 0.0);
    stepper.set_lazy_stop(true);
    let mut y = y0.clone();
    // Past the first detections' delivery, so the tracks exist and the queue is in use.
    for k in 0..40 {
        let t = k as f64 * period;
        y.copy_from_slice(stepper.y());
        sys.call(t, &y).unwrap();
        stepper.reset(t, &y, period);
        stepper.step(&mut sys, t + period).unwrap();
    }
    let fused = sys.perception().unwrap().detections();
    assert!(fused > 0);
    let n = test_support::count(|| {
        for k in 40..120 {
            let t = k as f64 * period;
            y.copy_from_slice(stepper.y());
            sys.call(t, &y).unwrap();
            stepper.reset(t, &y, period);
            stepper.step(&mut sys, t + period).unwrap();
        }
    });
    assert!(sys.perception().unwrap().detections() > fused);
    assert_eq!(n, 0, "the held loop with perception allocated");
}
