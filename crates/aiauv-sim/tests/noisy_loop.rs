//! A user's own loop around the controller component (the way a vehicle runs it): the paper's
//! case 2, the plant stepped with RK4 between calls, the measurements noisy.

use aiauv_control::{Controller, Measurement};
use aiauv_sim::closed_loop::SimPlant;
use aiauv_sim::{Scenario, controller_for, initial_xi, prepare};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn normal(r: &mut ChaCha8Rng) -> f64 {
    let u = |r: &mut ChaCha8Rng| (r.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let (u1, u2) = (1.0 - u(r), u(r));
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Noise levels of a run.
#[derive(Debug, Clone, Copy, Default)]
struct Noise {
    q: f64,
    qdot: f64,
    twist: f64,
}

/// What the loop reached: the time it stopped at (t_end if it ran through), why, and the
/// final joint error of the truth.
struct Outcome {
    t: f64,
    error: Option<aiauv_control::ControlError>,
    final_error: f64,
    truncated: usize,
}

/// Case 2 at `rate` Hz for `t_end` s, two RK4 plant steps a period.
fn user_loop(
    ctrl: &mut Controller,
    plant: &mut SimPlant,
    y0: &[f64],
    rate: f64,
    t_end: f64,
    noise: Noise,
    seed: u64,
) -> Outcome {
    let n = ctrl.n();
    let dt = 1.0 / rate;
    let mut y = y0.to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let dim = y.len();
    let (mut k1, mut k2, mut k3, mut k4, mut tmp) = (
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
        vec![0.0; dim],
    );
    let calls = (t_end * rate).round() as usize;
    let mut tau = vec![0.0; n];
    let mut truncated = 0;
    for k in 0..calls {
        let t = k as f64 * dt;
        let m = plant.measure(&y, &[]);
        for i in 0..n {
            q[i] = m.q[i] + noise.q * normal(&mut rng);
            qd[i] = m.qdot[i] + noise.qdot * normal(&mut rng);
        }
        let mut twist = m.base_twist;
        for v in &mut twist {
            *v += noise.twist * normal(&mut rng);
        }
        let meas = Measurement {
            q: &q,
            qdot: &qd,
            base_twist: twist,
            ..m
        };
        match ctrl.update(t, &meas) {
            Ok(c) => tau.copy_from_slice(c),
            Err(e) => {
                return Outcome {
                    t,
                    error: Some(e),
                    final_error: f64::NAN,
                    truncated,
                };
            }
        }
        if matches!(
            ctrl.status(),
            aiauv_control::UpdateStatus::XiTruncated { .. }
        ) {
            truncated += 1;
        }
        let h = 0.5 * dt;
        for _ in 0..2 {
            plant.derivative(&y, &tau, &mut k1).unwrap();
            for i in 0..dim {
                tmp[i] = y[i] + 0.5 * h * k1[i];
            }
            plant.derivative(&tmp, &tau, &mut k2).unwrap();
            for i in 0..dim {
                tmp[i] = y[i] + 0.5 * h * k2[i];
            }
            plant.derivative(&tmp, &tau, &mut k3).unwrap();
            for i in 0..dim {
                tmp[i] = y[i] + h * k3[i];
            }
            plant.derivative(&tmp, &tau, &mut k4).unwrap();
            for i in 0..dim {
                y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    let m = plant.measure(&y, &[]);
    let final_error = (0..n)
        .map(|i| (m.q[i] - aiauv_control::fixtures::Q_DESIRED[i]).abs())
        .fold(0.0, f64::max);
    Outcome {
        t: t_end,
        error: None,
        final_error,
        truncated,
    }
}

/// The paper's case 2 with ξ(0) searched, its controller called at `rate` Hz.
fn case2(rate: f64) -> (aiauv_sim::Prepared, Vec<f64>) {
    let mut s = Scenario::paper_case2();
    s.simulation.controller_rate = Some(rate);
    let mut p = prepare(&s).unwrap();
    let (xi0, _) = initial_xi(&mut p).unwrap();
    (p, xi0)
}

/// A user's loop at 500 Hz with 1 mrad of encoder noise (and then rate and twist noise too):
/// it used to stop with "ξ too stiff" (here at t = 2.872 s: the adaptive ξ step had been handed
/// a sliver of a step by the previous period and never grew it back); now it runs through the
/// 30 s and converges to within the noise.
#[test]
fn a_users_noisy_loop_runs_through_and_converges() {
    let (p, xi0) = case2(500.0);
    for noise in [
        Noise {
            q: 1e-3,
            ..Noise::default()
        },
        Noise {
            q: 1e-3,
            qdot: 1e-3,
            twist: 1e-3,
        },
    ] {
        let mut ctrl = controller_for(&p, &xi0).unwrap();
        let mut plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
        let y0 = plant.initial(&p.q0, &p.qdot0);
        let o = user_loop(&mut ctrl, &mut plant, &y0, 500.0, 30.0, noise, 1);
        assert!(
            o.error.is_none(),
            "{noise:?}: stopped at {} s: {:?}",
            o.t,
            o.error
        );
        assert_eq!(o.truncated, 0, "{noise:?}: the ξ step was truncated");
        // Measured 1.7e-4 rad with either noise: within σ = 1e-3.
        assert!(
            o.final_error < 1e-3,
            "{noise:?}: final error {:e}",
            o.final_error
        );
    }
}

/// The scenario's own sampled-data loop with `[hardware]`: case 2 at 200 and 500 Hz, encoder
/// noise 1e-3 rad, joint-rate and base-twist noise 1e-3, and 10 ms of computation delay: it runs
/// to the end and converges to within the noise.
#[test]
fn noisy_delayed_case2_in_the_scenario_loop() {
    for rate in [200.0, 500.0] {
        let mut s = Scenario::paper_case2();
        s.simulation.controller_rate = Some(rate);
        s.hardware = Some(aiauv_sim::HardwareSpec {
            seed: 7,
            encoder_noise: 1e-3,
            joint_velocity_noise: 1e-3,
            base_velocity_noise: 1e-3,
            base_rate_noise: 1e-3,
            computation_delay: 0.01,
            ..aiauv_sim::HardwareSpec::default()
        });
        let out = aiauv_sim::run(&s).unwrap();
        let tr = &out.trajectory;
        let last = tr.row(tr.len() - 1);
        let c = &tr.layout;
        let e = (0..8)
            .map(|i| (last[c.q.col(i)] - aiauv_control::fixtures::Q_DESIRED[i]).abs())
            .fold(0.0, f64::max);
        assert!(out.failure.is_none(), "{rate} Hz: {:?}", out.failure);
        assert_eq!(last[0], 30.0);
        // Measured 1.13e-3 (200 Hz) and 0.98e-3 rad (500 Hz): within 2σ of the encoder noise.
        assert!(e < 2e-3, "{rate} Hz: final error {e:e}");
    }
}
