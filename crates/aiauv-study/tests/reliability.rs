//! Reliability: reruns are bit-identical, parallel work does not depend on the thread count,
//! numerical faults end in typed stop reasons that keep the output, and resource bounds refuse
//! a run before it starts.

use aiauv_sim::{FilterSpec, RunError, Scenario, ScenarioError, SimError, run};

/// The summary as JSON without its wall-clock fields (kept apart: they differ between runs).
fn summary_without_timing(s: &aiauv_sim::Summary) -> serde_json::Value {
    let mut v = serde_json::to_value(s).unwrap();
    v.as_object_mut().unwrap().remove("wall_time_s");
    v
}

fn bits(t: &aiauv_sim::Trajectory) -> Vec<u64> {
    (0..t.len())
        .flat_map(|i| t.row(i).iter().map(|v| v.to_bits()).collect::<Vec<_>>())
        .collect()
}

#[test]
fn a_rerun_is_bit_identical() {
    // The continuous loop, the sampled-data loop with the safety filter (a QP per call), and a
    // run with a ξ(0) search on its predicted run (parallel predictions).
    let mut sampled = Scenario::builtin("obstacle-moving-ball-filter").unwrap();
    sampled.simulation.t_end = 4.0;
    let mut searched = Scenario::builtin("obstacle-moving-ball").unwrap();
    searched.simulation.t_end = 2.0;
    searched.xi.predict_horizon = Some(1.0);
    searched.xi.search_max_evaluations = 20;
    for s in [Scenario::paper_case2(), sampled, searched] {
        let (a, b) = (run(&s), run(&s));
        match (a, b) {
            (Ok(a), Ok(b)) => {
                assert_eq!(a.trajectory.columns(), b.trajectory.columns());
                assert!(bits(&a.trajectory) == bits(&b.trajectory), "{}", s.name);
                assert_eq!(
                    summary_without_timing(&a.summary),
                    summary_without_timing(&b.summary),
                    "{}",
                    s.name
                );
            }
            (Err(a), Err(b)) => assert_eq!(a, b, "{}", s.name),
            (a, b) => panic!("{}: {a:?} vs {b:?}", s.name),
        }
    }
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn the_comparison_does_not_depend_on_the_thread_count() {
    let mut template = aiauv_study::compare::compare_template();
    template.simulation.t_end = 3.0;
    let go = || aiauv_study::compare::compare(&template, &FilterSpec::default(), 2, 7, 0).unwrap();
    let strip = |runs: Vec<aiauv_study::compare::CompareRun>| {
        runs.into_iter()
            .map(|r| {
                let mut v = serde_json::to_value(&r).unwrap();
                v.as_object_mut().unwrap().remove("wall_time_s");
                v
            })
            .collect::<Vec<_>>()
    };
    let one = strip(in_pool(1, go));
    let two = strip(in_pool(2, go));
    let per = aiauv_study::compare::AvoidMethod::ALL.len() - 1;
    assert_eq!(
        one.len(),
        2 * per,
        "2 scenes × every method but the predicted search"
    );
    assert_eq!(one, two);
}

#[test]
fn the_predicted_search_does_not_depend_on_the_thread_count() {
    // Its forward differences are predicted in parallel; each prediction is independent and
    // memoised by the bits of its point, so the search sees the same numbers on any pool.
    let mut s = Scenario::builtin("obstacle-moving-ball").unwrap();
    s.xi.predict_horizon = Some(1.0);
    s.xi.search_max_evaluations = 8;
    let search = || {
        let mut p = aiauv_sim::prepare(&s).unwrap();
        aiauv_sim::initial_xi(&mut p).map(|(xi, r)| {
            let r = r.map(|r| (r.distance.to_bits(), r.evaluations, r.predictions));
            (xi.iter().map(|v| v.to_bits()).collect::<Vec<_>>(), r)
        })
    };
    assert_eq!(in_pool(1, search), in_pool(2, search));
}

#[test]
fn a_mass_matrix_estimate_near_zero_ends_in_a_typed_stop_with_the_output_kept() {
    // M̂ = 1e-300 M: the controller's torques vanish, the robot falls, the ξ configuration is
    // driven to a pole of the weights — a named stop reason with its time, never a panic or NaN.
    let mut s = Scenario::paper_case2();
    s.plant.inertia_estimate = 1e-300;
    let out = run(&s).unwrap();
    let f = out.failure.expect("it stops early");
    assert!(
        matches!(f, SimError::BarrierCrossed { robot: false, .. }),
        "{f}"
    );
    assert!(f.to_string().contains("at t = "), "{f}");
    assert_eq!(out.summary.status, aiauv_sim::outcome::RunStatus::Stopped);
    assert_eq!(out.summary.samples, out.trajectory.len());
    assert!(out.trajectory.len() > 1);
    let last = out.trajectory.row(out.trajectory.len() - 1);
    assert!(last.iter().all(|v| v.is_finite() || v.is_nan()));
}

/// `simulation.max_wall_seconds`: a run past its wall-clock budget stops with the typed
/// `time-budget` stop and keeps the samples it computed; without the budget the same run
/// completes; a budget that is not positive is refused naming the field.
#[test]
fn a_run_past_its_wall_clock_budget_stops_typed_with_its_samples() {
    let mut s = Scenario::paper_case2();
    s.simulation.t_end = 3.0;
    let whole = run(&s).unwrap();
    assert!(whole.failure.is_none());
    // A budget far below what the run takes (tens of milliseconds here at the least).
    s.simulation.max_wall_seconds = Some(1e-4);
    let out = run(&s).unwrap();
    let f = out.failure.expect("it stops at its budget");
    assert!(matches!(f, SimError::OverBudget { .. }), "{f}");
    assert_eq!(f.kind(), aiauv_sim::outcome::StopKind::TimeBudget);
    assert!(f.time() < 3.0);
    assert_eq!(out.summary.samples, out.trajectory.len());
    assert!(!out.trajectory.is_empty() && out.trajectory.len() < whole.trajectory.len());
    // The samples it kept are those of the whole run.
    let k = out.trajectory.len() - 1;
    assert_eq!(out.trajectory.row(k), whole.trajectory.row(k));
    s.simulation.max_wall_seconds = Some(-1.0);
    let e = run(&s).unwrap_err().to_string();
    assert!(e.contains("simulation.max_wall_seconds"), "{e}");
}

#[test]
fn a_long_run_past_the_output_limit_is_refused_before_it_starts_with_the_estimate() {
    let mut s = Scenario::paper_case1();
    s.simulation.t_end = 1e9;
    let start = std::time::Instant::now();
    let Err(RunError::Scenario(ScenarioError::Invalid(p))) = run(&s) else {
        panic!("accepted");
    };
    assert!(start.elapsed().as_secs_f64() < 1.0);
    let out = p
        .iter()
        .find(|p| p.message.contains("simulation.max_output_mb"))
        .expect("output estimate");
    assert_eq!(out.field, "simulation.t_end");
    assert!(out.message.contains("MB"), "{}", out.message);
    assert!(
        p.iter()
            .any(|p| p.message.contains("simulation.max_memory_mb"))
    );
    // Raising the key admits it (then the step budget or the time bounds it).
    s.simulation.t_end = 1e5;
    s.simulation.dt_out = 1.0;
    assert!(aiauv_sim::prepare(&s).is_ok());
    s.simulation.max_output_mb = 1.0;
    assert!(aiauv_sim::prepare(&s).is_err());
}

#[test]
fn degenerate_and_huge_vehicles_get_one_clear_error() {
    let mut s = Scenario::paper_case2();
    s.vehicle.link_lengths.clear();
    let Err(ScenarioError::Invalid(p)) = aiauv_sim::prepare(&s) else {
        panic!("accepted");
    };
    assert_eq!(p.len(), 1, "no follow-on errors: {p:?}");
    assert_eq!(p[0].field, "vehicle.link_lengths");
    s.vehicle.link_lengths = vec![1.0; 10_000];
    let Err(ScenarioError::Invalid(p)) = aiauv_sim::prepare(&s) else {
        panic!("accepted");
    };
    assert_eq!(p.len(), 1, "{p:?}");
    assert!(
        p[0].message.contains("at most 65 links"),
        "{}",
        p[0].message
    );
    let mut s = Scenario::paper_case2();
    s.vehicle.link_masses[2] = -1.0;
    s.vehicle.link_masses[4] = f64::NAN;
    let Err(ScenarioError::Invalid(p)) = aiauv_sim::prepare(&s) else {
        panic!("accepted");
    };
    let fields: Vec<&str> = p.iter().map(|p| p.field.as_str()).collect();
    assert_eq!(
        fields,
        ["vehicle.link_masses[2]", "vehicle.link_masses[4]"],
        "every bad entry named"
    );
}

#[test]
fn a_mass_matrix_that_loses_definiteness_is_a_typed_error_not_a_panic() {
    // A NaN joint angle (a corrupted measurement reaching the plant) makes M non-finite: the
    // Cholesky factorisation names the pivot instead of returning NaN accelerations.
    let v = aiauv_model::Vehicle::paper(-0.0425);
    let n = v.links.len() - 1;
    let mut d = aiauv_model::Dynamics::new(v).unwrap();
    let mut q = vec![0.1; n];
    q[3] = f64::NAN;
    d.evaluate(&[1.0, 0.0, 0.0, 0.0], &q, &vec![0.0; 6 + n]);
    let mut acc = vec![0.0; 6 + n];
    let e = d.forward(&vec![0.0; 6 + n], &mut acc).unwrap_err();
    assert!(e.to_string().contains("of the mass matrix"), "{e}");
}

/// A predicted run of the ξ(0) search stops at the search's time budget: a stiff loop (roll
/// drag γ = 1e9, found by fuzzing; refused now above 1000, and the largest accepted γ = 1000 is
/// used here) took seconds per predicted run — longer than a whole budget by itself — because the
/// budget was checked only between runs. With 0.05 s of budget the
/// search now ends within it.
#[test]
fn predicted_runs_stop_at_the_search_time_budget() {
    let mut s = Scenario::builtin("obstacle-moving-ball").unwrap();
    s.vehicle.hydro.gamma = 1e3;
    s.xi.search_max_seconds = 0.05;
    let start = std::time::Instant::now();
    let r = aiauv_sim::run(&s);
    let took = start.elapsed().as_secs_f64();
    let Err(aiauv_sim::RunError::Search(aiauv_sim::SearchError::Infeasible {
        violated,
        stopped,
        ..
    })) = r
    else {
        panic!("{r:?}");
    };
    assert!(matches!(
        stopped,
        Some(aiauv_sim::outcome::SearchStop::TimeBudget { .. })
    ));
    // The best attempt is the cut-short prediction when that was the only one, or a complete
    // one the search had finished before (which of the two depends on the machine's load: under
    // load on 2 cores a complete attempt was best); either way it names what it violates.
    assert!(!violated.is_empty());
    // Without the deadline the first predicted run alone takes seconds.
    assert!(took < 3.0, "{took:.2} s");
}
