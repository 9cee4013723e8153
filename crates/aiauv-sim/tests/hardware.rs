//! `[hardware]` and `held_integrator = "rk4"` of the sampled-data loop: an empty section changes
//! nothing, noisy reruns are bit-identical whatever the thread count, what was measured is
//! recorded beside the truth, the fixed step follows the adaptive integrator, the actuator
//! states follow their equations, and bad settings are typed errors.

use aiauv_sim::closed_loop::{ActuatorConfig, Hardware, HeldLoop, SensorConfig, SimPlant};
use aiauv_sim::ode::OdeSystem;
use aiauv_sim::{
    HardwareSpec, HeldIntegratorKind, Scenario, ScenarioError, Trajectory, XiMode, controller_for,
    prepare, run, simulate_sampled,
};

fn bits(t: &Trajectory) -> Vec<u64> {
    t.values.iter().map(|v| v.to_bits()).collect()
}

fn case2(rate: f64, t_end: f64) -> Scenario {
    let mut s = Scenario::paper_case2();
    s.simulation.controller_rate = Some(rate);
    s.simulation.t_end = t_end;
    s
}

fn noisy() -> HardwareSpec {
    HardwareSpec {
        seed: 11,
        encoder_noise: 1e-3,
        encoder_resolution: 1e-4,
        joint_velocity_noise: 1e-3,
        base_position_noise: 0.01,
        base_attitude_noise: 1e-3,
        base_velocity_noise: 1e-3,
        base_rate_noise: 1e-3,
        base_rate: Some(50.0),
        base_latency: 0.04,
        computation_delay: 0.003,
        torque_time_constant: 0.01,
        ..HardwareSpec::default()
    }
}

/// A `[hardware]` section that sets nothing is today's loop, bit for bit.
#[test]
fn an_empty_hardware_section_changes_nothing() {
    let s = case2(500.0, 2.0);
    let mut h = s.clone();
    h.hardware = Some(HardwareSpec::default());
    let (a, b) = (run(&s).unwrap(), run(&h).unwrap());
    assert!(a.failure.is_none() && b.failure.is_none());
    assert_eq!(a.trajectory.columns(), b.trajectory.columns());
    assert_eq!(bits(&a.trajectory), bits(&b.trajectory));
}

/// Noise on, a rerun is bit-identical, in a pool of one thread or two; the measured joints are
/// recorded beside the truth and differ from it by the encoder's noise (its sample standard
/// deviation within 10 % of σ over 8 × 1 001 readings, each rounded to 1e-4 rad).
#[test]
fn noisy_reruns_are_bit_identical_and_the_measurement_is_recorded() {
    let mut s = case2(500.0, 2.0);
    s.hardware = Some(noisy());
    let once = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            use rayon::prelude::*;
            (0..2)
                .into_par_iter()
                .map(|_| run(&s).unwrap())
                .collect::<Vec<_>>()
        })
    };
    let (one, two) = (once(1), once(2));
    let reference = bits(&one[0].trajectory);
    for r in one.iter().chain(&two) {
        assert!(r.failure.is_none(), "{:?}", r.failure);
        assert_eq!(bits(&r.trajectory), reference);
    }
    let t = &one[0].trajectory;
    let c = &t.layout;
    let m = c.measured.expect("the measured columns");
    assert_eq!(t.columns()[m.q.start()], "q_meas1");
    assert_eq!(t.columns()[m.qdot.start()], "qdot_meas1");
    assert_eq!(
        m.qdot.start(),
        m.q.end(),
        "the measured rates follow the measured angles"
    );
    // The row at a call time shows the reading of that call (the rows at 0.01 s steps fall on
    // calls at 500 Hz): q_meas − q is the encoder's noise, rounded.
    let (mut sum, mut sq, mut k): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for r in 0..t.len() {
        let row = t.row(r);
        for i in 0..8 {
            let d = row[m.q.col(i)] - row[c.q.col(i)];
            let counts = row[m.q.col(i)] / 1e-4;
            assert!((counts - counts.round()).abs() < 1e-6, "{counts}");
            sum += d;
            sq += d * d;
            k += 1.0;
        }
    }
    let sd = (sq / k - (sum / k).powi(2)).sqrt();
    assert!((sd / 1e-3 - 1.0).abs() < 0.1, "encoder noise σ = {sd:e}");
    // Another seed, another run.
    let mut other = s.clone();
    other.hardware.as_mut().unwrap().seed = 12;
    assert_ne!(bits(&run(&other).unwrap().trajectory), reference);
}

/// The fixed step (`held_integrator = "rk4"`, steps chosen from the default 1e-8 target: one a
/// period at 1 kHz and at 200 Hz) follows the adaptive integrator restarted at every call: case 2
/// over 30 s, the joints within 1e-7 rad of each other at every output sample (measured 1.6e-11
/// and 1.05e-8: the target of a period, accumulated over the run and damped by the closed loop;
/// the zero-order hold itself moves them 1e-3 from the continuous run), with fewer evaluations.
#[test]
fn the_fixed_step_follows_the_adaptive_loop() {
    for rate in [1000.0, 200.0] {
        let s = case2(rate, 30.0);
        let mut f = s.clone();
        f.simulation.held_integrator = HeldIntegratorKind::Rk4;
        let (ps, pf) = (prepare(&s).unwrap(), prepare(&f).unwrap());
        let XiMode::Search { from: xi, .. } = ps.xi.clone() else {
            unreachable!()
        };
        let (a, b) = (
            simulate_sampled(&ps, &xi, rate),
            simulate_sampled(&pf, &xi, rate),
        );
        assert!(
            a.failure.is_none() && b.failure.is_none(),
            "{:?}",
            b.failure
        );
        let (ta, tb) = (&a.trajectory, &b.trajectory);
        assert_eq!(ta.len(), tb.len());
        let c = &ta.layout;
        let d = (0..ta.len())
            .flat_map(|r| (0..8).map(move |i| (r, i)))
            .map(|(r, i)| (ta.row(r)[c.q.col(i)] - tb.row(r)[c.q.col(i)]).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{rate} Hz: max |Δq| = {d:e}; rhs evaluations {} (adaptive) against {} (rk4)",
            a.stats.rhs_evals, b.stats.rhs_evals
        );
        assert!(d < 1e-7, "{rate} Hz: {d:e}");
        assert_eq!(
            b.stats.rhs_evals,
            4 * (30.0 * rate) as usize,
            "one step a period"
        );
        assert!(b.stats.rhs_evals < a.stats.rhs_evals);
    }
}

/// The actuator states follow their equations: `τ̇ = (τ_c − τ) / T_τ` from τ = 0, and the
/// thrusters' `ḟ = sat_r((f_c − f) / T_f)`; the loop's state holds them after the plant.
#[test]
fn actuator_states_follow_their_equations() {
    let mut s = Scenario::paper_case2_station();
    s.simulation.controller_rate = Some(200.0);
    let p = prepare(&s).unwrap();
    let xi = match p.xi.clone() {
        XiMode::Fixed(v) => v,
        XiMode::Search { from, .. } => from,
    };
    let ctrl = controller_for(&p, &xi).unwrap();
    let plant = SimPlant::new(&p.plant, &p.vehicle, &p.q_d0()).unwrap();
    let (pd, n) = (plant.dim(), plant.n());
    let hw = Hardware {
        sensors: SensorConfig::ideal(),
        actuators: ActuatorConfig {
            delay: 0.0,
            torque_time_constant: 0.05,
            thruster_time_constant: 0.1,
            thruster_rate_limit: 20.0,
        },
    };
    let mut sys = HeldLoop::new(ctrl, plant, p.world.clone(), false).with_hardware(&hw, 0.005, 1.0);
    let y0 = sys.initial_state(&p.q0, &p.qdot0);
    let m = y0.len() - pd - n - 2;
    assert!(m > 0, "the scenario has thrusters");
    sys.call(0.0, &y0).unwrap();
    let command = sys.ctrl.command().to_vec();
    let thrust = sys.ctrl.thrust().to_vec();
    let mut dy = vec![0.0; y0.len()];
    sys.rhs(0.0, &y0, &mut dy).unwrap();
    for i in 0..n {
        assert_eq!(y0[pd + i], 0.0);
        assert!((dy[pd + i] - command[i] / 0.05).abs() <= 1e-12 * command[i].abs().max(1.0));
    }
    for k in 0..m {
        let f0 = y0[pd + n + k];
        let want = ((thrust[k] - f0) / 0.1).clamp(-20.0, 20.0);
        assert_eq!(dy[pd + n + k], want);
    }
    // The plant is driven by the lagged torques (0 at the start), not by the command.
    assert_eq!(sys.plant.applied_torques().unwrap(), &vec![0.0; n][..]);
}

/// Bad settings are typed errors naming the field, the value and what is valid.
#[test]
fn bad_hardware_settings_are_typed_errors() {
    let mut s = case2(500.0, 1.0);
    s.hardware = Some(HardwareSpec {
        encoder_noise: -1.0,
        computation_delay: 5.0,
        thruster_rate_limit: Some(10.0),
        // Faster than the fastest sensor: its period (1e-300 s) is below the spacing of the
        // floats of any time but 0, and its clock stalled the first call (found by fuzzing).
        base_rate: Some(1e300),
        ..HardwareSpec::default()
    });
    let Err(ScenarioError::Invalid(problems)) = prepare(&s) else {
        panic!("accepted")
    };
    let text: Vec<String> = problems
        .iter()
        .map(|p| format!("{}: {}", p.field, p.message))
        .collect();
    let has = |f: &str, what: &str| text.iter().any(|t| t.starts_with(f) && t.contains(what));
    assert!(
        has("hardware.encoder_noise", "= -1 must be a finite number ≥ 0"),
        "{text:?}"
    );
    assert!(has("hardware.computation_delay", "at most 1"), "{text:?}");
    assert!(
        has(
            "hardware.base_rate",
            "= 1e300 must be a number > 0 and at most 1e6 Hz"
        ),
        "{text:?}"
    );
    assert!(
        has("hardware.thruster_rate_limit", "thruster_time_constant"),
        "{text:?}"
    );
    let mut c = Scenario::paper_case2();
    c.hardware = Some(noisy());
    let Err(ScenarioError::Invalid(problems)) = prepare(&c) else {
        panic!("a continuous run with sensors accepted")
    };
    assert!(problems[0].field == "hardware" && problems[0].message.contains("controller_rate"));
    let mut r = case2(500.0, 1.0);
    r.simulation.held_integrator = HeldIntegratorKind::Rk4;
    r.simulation.held_steps = Some(0);
    let Err(ScenarioError::Invalid(problems)) = prepare(&r) else {
        panic!("0 steps accepted")
    };
    assert!(problems[0].field == "simulation.held_steps", "{problems:?}");
}
