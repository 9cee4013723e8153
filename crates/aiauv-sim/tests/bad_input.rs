//! Bad scenarios give one clear error naming the field, never a panic.

use aiauv_sim::{RunError, Scenario, ScenarioError, prepare, run};

fn toml_with(replace: &str, by: &str) -> String {
    let t = Scenario::paper_case1().to_toml();
    assert!(t.contains(replace), "fixture lacks {replace:?}");
    t.replacen(replace, by, 1)
}

fn invalid(s: &Scenario) -> String {
    match prepare(s) {
        Err(e @ ScenarioError::Invalid(_)) => e.to_string(),
        Err(other) => panic!("expected Invalid, got {other}"),
        Ok(_) => panic!("expected Invalid, the scenario was accepted"),
    }
}

#[test]
fn gamma_below_bound_names_the_field_and_bound() {
    let mut s = Scenario::paper_case1();
    s.controller.gamma = 1.1;
    let m = invalid(&s);
    assert!(
        m.contains("controller.gamma") && m.contains("1.1") && m.contains("2/sqrt(3)"),
        "{m}"
    );
}

#[test]
fn initial_configuration_in_collision_is_refused() {
    let mut s = Scenario::paper_case1();
    // Four yaw joints at 90°: the chain curls into a square and link 9 lands on link 1.
    let h = std::f64::consts::FRAC_PI_2;
    s.goal.q_initial = vec![h, 0.0, h, 0.0, h, 0.0, h, 0.0];
    let m = invalid(&s);
    assert!(
        m.contains("goal.q_initial") && m.contains("collision") && m.contains("links"),
        "{m}"
    );
}

#[test]
fn typo_in_a_key_is_reported_with_line_and_column() {
    let text = toml_with("gamma = 1.2", "gama = 1.2");
    let e = Scenario::from_toml(&text).unwrap_err().to_string();
    assert!(
        e.contains("gama") && e.contains("line") && e.contains("column"),
        "{e}"
    );
}

#[test]
fn wrong_length_vector_names_the_field_and_lengths() {
    let mut s = Scenario::paper_case1();
    s.goal.q_desired.pop();
    let m = invalid(&s);
    assert!(
        m.contains("goal.q_desired") && m.contains("7 entries") && m.contains('8'),
        "{m}"
    );
}

#[test]
fn every_problem_is_listed_at_once() {
    let mut s = Scenario::paper_case1();
    s.controller.gamma = 1.0;
    s.simulation.dt_out = -1.0;
    s.vehicle.joint_axes[0] = "x".into();
    let m = invalid(&s);
    assert!(
        m.contains("controller.gamma")
            && m.contains("simulation.dt_out")
            && m.contains("joint_axes[0]"),
        "{m}"
    );
}

#[test]
fn r2_that_violates_theorem1_is_refused() {
    let mut s = Scenario::paper_case1();
    s.controller.r2 = vec![vec![1.0, 2.0], vec![1.0, 2.0]]; // the literal OCR reading
    let m = invalid(&s);
    assert!(m.contains("controller.r") && m.contains("symmetric"), "{m}");
}

#[test]
fn non_diagonal_q1_is_refused() {
    let mut s = Scenario::paper_case1();
    let mut q1 = vec![vec![0.0; 16]; 16];
    for (i, row) in q1.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    q1[0][1] = 0.1;
    q1[1][0] = 0.1;
    s.weights.q1 = aiauv_sim::ScalarOrMatrix::Matrix(q1);
    let m = invalid(&s);
    assert!(m.contains("weights.q1") && m.contains("couples"), "{m}");
}

#[test]
fn xi_search_that_finds_nothing_is_an_error() {
    let mut s = Scenario::paper_case1();
    // Links 1 and 2 are neighbours: their spheres touch when straight and overlap when bent, so
    // no ξ configuration is collision-free. (The robot's own configurations are checked with the
    // paper's pairs; the search constraint sees the extra pair.)
    s.barriers.collision_pairs.push([1, 2]);
    s.goal.q_initial = vec![0.0; 8];
    s.goal.q_desired = vec![0.0; 8];
    match run(&s) {
        Err(RunError::Scenario(e)) => assert!(e.to_string().contains("links 1 and 2"), "{e}"),
        Err(RunError::Search(e)) => assert!(e.to_string().contains("no admissible point"), "{e}"),
        other => panic!("unexpected {:?}", other.map(|o| o.summary)),
    }
}
