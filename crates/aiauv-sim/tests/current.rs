//! The `[current]` section through the simulator: still water stays today's run bit for bit, a
//! seeded current reruns bit for bit, the plant sees the current and the controller does not,
//! and bad input is a typed error naming the field.

use aiauv_sim::closed_loop::SimPlant;
use aiauv_sim::{
    CurrentSpec, GaussMarkovSpec, Scenario, ScenarioError, initial_xi, prepare, simulate,
    simulate_sampled,
};

fn case2(t_end: f64) -> Scenario {
    let mut s = Scenario::paper_case2();
    s.simulation.t_end = t_end;
    s
}

fn constant(v: [f64; 3]) -> CurrentSpec {
    CurrentSpec {
        velocity: v,
        reference_z: 0.0,
        gradient: [0.0; 2],
        gauss_markov: None,
    }
}

fn gusts(seed: u64) -> CurrentSpec {
    CurrentSpec {
        gauss_markov: Some(GaussMarkovSpec {
            sigma: [0.05, 0.05, 0.01],
            time_constant: 2.0,
            seed,
            step: None,
        }),
        ..constant([0.2, 0.0, 0.0])
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// A `[current]` of zero velocity (and one with a Gauss–Markov part of zero σ) is still water:
/// the trajectory of the paper's case 2 is the one without the section, bit for bit.
#[test]
fn a_zero_current_is_still_water_bit_for_bit() {
    let s = case2(2.0);
    let mut prep = prepare(&s).unwrap();
    let (xi0, _) = initial_xi(&mut prep).unwrap();
    let still = simulate(&prep, &xi0);
    assert!(still.failure.is_none());
    let mut zero = s.clone();
    zero.current = Some(constant([0.0; 3]));
    let mut quiet = s.clone();
    quiet.current = Some(CurrentSpec {
        gauss_markov: Some(GaussMarkovSpec {
            sigma: [0.0; 3],
            time_constant: 5.0,
            seed: 3,
            step: None,
        }),
        ..constant([0.0; 3])
    });
    for sc in [zero, quiet] {
        let out = simulate(&prepare(&sc).unwrap(), &xi0);
        assert_eq!(out.trajectory.layout, still.trajectory.layout);
        assert!(bits(&out.trajectory.values) == bits(&still.trajectory.values));
        assert_eq!(out.stats, still.stats);
    }
}

/// A seeded current reruns bit for bit; another seed is another run; and the current moves the
/// vehicle (the base drifts downstream).
#[test]
fn a_seeded_current_reruns_bit_for_bit() {
    let mut s = case2(3.0);
    let mut prep = prepare(&s).unwrap();
    let (xi0, _) = initial_xi(&mut prep).unwrap();
    let still = simulate(&prep, &xi0);
    s.current = Some(gusts(7));
    let prep = prepare(&s).unwrap();
    let a = simulate(&prep, &xi0);
    let b = simulate(&prepare(&s).unwrap(), &xi0);
    assert!(a.failure.is_none(), "{:?}", a.failure);
    assert!(bits(&a.trajectory.values) == bits(&b.trajectory.values));
    s.current = Some(gusts(8));
    let c = simulate(&prepare(&s).unwrap(), &xi0);
    assert!(bits(&a.trajectory.values) != bits(&c.trajectory.values));
    let x = a
        .trajectory
        .layout
        .names()
        .iter()
        .position(|n| n == "base_x");
    let x = x.expect("a base_x column");
    let last = |tr: &aiauv_sim::Trajectory| tr.row(tr.len() - 1)[x];
    // 0.2 m/s for 3 s, the vehicle dragged from rest: well downstream of the still-water run.
    assert!(last(&a.trajectory) - last(&still.trajectory) > 0.05);
}

/// The sampled-data loop runs in a constant current and in a time-varying one (the plant
/// evaluated at each stage's time: a gusty run differs from the constant one and reruns bit for
/// bit), and the plant evaluated without a time in a varying current is an error, not a frozen
/// current.
#[test]
fn the_sampled_loop_runs_in_constant_and_varying_currents() {
    let mut s = case2(1.0);
    s.simulation.controller_rate = Some(500.0);
    s.current = Some(CurrentSpec {
        gradient: [0.01, 0.0],
        ..constant([0.2, 0.05, 0.0])
    });
    let mut prep = prepare(&s).unwrap();
    let (xi0, _) = initial_xi(&mut prep).unwrap();
    let out = simulate_sampled(&prep, &xi0, 500.0);
    assert!(out.failure.is_none(), "{:?}", out.failure);
    s.current = Some(gusts(1));
    let mut gusty = prepare(&s).unwrap();
    let (xi0, _) = initial_xi(&mut gusty).unwrap();
    let a = simulate_sampled(&gusty, &xi0, 500.0);
    assert!(a.failure.is_none(), "{:?}", a.failure);
    let b = simulate_sampled(&gusty, &xi0, 500.0);
    let bits = |t: &aiauv_sim::Trajectory| t.values.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.trajectory), bits(&b.trajectory));
    assert_ne!(bits(&a.trajectory), bits(&out.trajectory));
    s.simulation.controller_rate = None;
    let prep = prepare(&s).unwrap();
    let mut plant = SimPlant::new(&prep.plant, &prep.vehicle, &prep.q_d0()).unwrap();
    let y = plant.initial(&prep.q0, &prep.qdot0);
    let mut dy = vec![0.0; y.len()];
    let e = plant.derivative(&y, &[0.0; 8], &mut dy).unwrap_err();
    assert!(e.to_string().contains("current.gauss_markov"), "{e}");
    plant.derivative_at(0.5, &y, &[0.0; 8], &mut dy).unwrap();
    let at = plant.current().unwrap();
    assert!((at.velocity.x - 0.2).abs() < 0.5);
}

#[test]
fn bad_currents_name_the_field_the_value_and_what_is_valid() {
    type Edit = fn(&mut Scenario);
    let cases: Vec<(Edit, &str, &str)> = vec![
        (
            |s| s.current = Some(constant([0.2, 1e3, 0.0])),
            "current.velocity[1]",
            "1000",
        ),
        (
            |s| {
                s.current = Some(CurrentSpec {
                    gradient: [f64::NAN, 0.0],
                    ..constant([0.2, 0.0, 0.0])
                })
            },
            "current.gradient[0]",
            "NaN",
        ),
        (
            |s| {
                let mut c = gusts(1);
                c.gauss_markov.as_mut().unwrap().sigma[2] = -0.1;
                s.current = Some(c);
            },
            "current.gauss_markov.sigma[2]",
            "-0.1",
        ),
        (
            |s| {
                let mut c = gusts(1);
                c.gauss_markov.as_mut().unwrap().time_constant = 0.0;
                s.current = Some(c);
            },
            "current.gauss_markov.time_constant",
            "= 0 s",
        ),
        (
            |s| {
                let mut c = gusts(1);
                c.gauss_markov.as_mut().unwrap().step = Some(1.0);
                s.current = Some(c);
            },
            "current.gauss_markov.step",
            "quarter",
        ),
        (
            |s| {
                let mut c = gusts(1);
                c.gauss_markov.as_mut().unwrap().step = Some(1e-7);
                s.current = Some(c);
            },
            "current.gauss_markov.step",
            "grid nodes",
        ),
        (
            |s| {
                s.plant.model = aiauv_sim::PlantModel::DoubleIntegrator;
                s.current = Some(constant([0.2, 0.0, 0.0]));
            },
            "current",
            "AIAUV",
        ),
    ];
    for (edit, field, says) in cases {
        let mut s = case2(2.0);
        edit(&mut s);
        let Err(ScenarioError::Invalid(p)) = prepare(&s) else {
            panic!("{field}: accepted")
        };
        assert!(
            p.iter()
                .any(|p| p.field == field && p.message.contains(says)),
            "{field}: {p:?}"
        );
    }
    let text = case2(2.0).to_toml() + "\n[current]\nvelocity = [0.2, 0.0, 0.0]\nspeed = 1.0\n";
    let e = Scenario::from_toml(&text).unwrap_err();
    assert!(e.to_string().contains("speed"), "{e}");
}

/// `scenarios/paper-case2-current.toml` is the paper's case 2 with a `[current]` (and nothing
/// else changed), and it prepares.
#[test]
fn the_example_scenario_is_case2_in_a_current() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper-case2-current.toml"
    );
    let s = Scenario::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let paper = Scenario::paper_case2();
    let mut same = s.clone();
    same.name = paper.name.clone();
    same.description = paper.description.clone();
    same.current = None;
    assert_eq!(same, paper);
    let c = s.current.as_ref().unwrap();
    assert_eq!(c.velocity, [0.0, 0.2, 0.0]);
    assert!(c.gauss_markov.is_some());
    prepare(&s).unwrap();
}
