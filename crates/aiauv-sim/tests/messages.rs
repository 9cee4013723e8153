//! The words of a refused scenario: each bad value is reported once, under the field the user
//! wrote, with the value and what would be valid, and no other (follow-on) problem.

use aiauv_sim::{Diagnostic, Scenario, diagnose};

/// The problems of the built-in `base` with the line `from` (at the start of a line) replaced.
fn problems(base: Scenario, from: &str, to: &str) -> Vec<Diagnostic> {
    let text = base.to_toml();
    let line = format!("\n{from}");
    assert!(text.contains(&line), "the fixture has no line {from:?}");
    let text = text.replacen(&line, &format!("\n{to}"), 1);
    diagnose(&text).expect_err("refused")
}

/// Exactly one problem, of `field`, whose message holds every one of `words`.
#[track_caller]
fn one(d: &[Diagnostic], field: &str, words: &[&str]) {
    assert_eq!(d.len(), 1, "one problem expected: {d:#?}");
    assert_eq!(d[0].field, field, "{}", d[0]);
    assert!(d[0].line > 0, "located in the file: {}", d[0]);
    for w in words {
        assert!(d[0].message.contains(w), "{:?} lacks {w:?}", d[0].message);
    }
    assert!(!d[0].message.contains("NaN m apart"), "{}", d[0]);
}

#[test]
fn a_negative_density_is_the_density() {
    // Not `vehicle.link_volumes[0] = -2.86` (a field the user never wrote), nor the collision
    // pairs' "link radii has 0 entries".
    let d = problems(Scenario::paper_case2(), "rho = 1000.0", "rho = -5.0");
    one(&d, "vehicle.hydro.rho", &["-5", "kg/m³", "> 0"]);
}

#[test]
fn a_scalar_radius_is_reported_once() {
    let d = problems(
        Scenario::paper_case2(),
        "link_radius = 0.085",
        "link_radius = -0.085",
    );
    one(
        &d,
        "vehicle.link_radius",
        &["-0.085 m", "> 0", "one value for all 9"],
    );
    // A list: each bad entry by its index, the good ones not at all.
    let d = problems(
        Scenario::paper_case2(),
        "link_radius = 0.085",
        "link_radius = [0.085, 0.085, -0.085, 0.085, 0.085, 0.085, 0.085, 0.085, 0.085]",
    );
    one(&d, "vehicle.link_radius[2]", &["-0.085 m", "> 0"]);
}

#[test]
fn a_huge_radius_is_refused_with_its_range() {
    // It used to pass, and the start was said to be in collision with "cores NaN m apart".
    let d = problems(
        Scenario::paper_case2(),
        "link_radius = 0.085",
        "link_radius = 1e308",
    );
    one(&d, "vehicle.link_radius", &["1e308 m", "at most 1000 m"]);
}

#[test]
fn a_gamma_that_is_not_a_number_is_not_too_small() {
    for (v, shown) in [("nan", "NaN"), ("inf", "inf")] {
        let d = problems(
            Scenario::paper_case2(),
            "gamma = 1.2",
            &format!("gamma = {v}"),
        );
        one(
            &d,
            "controller.gamma",
            &[shown, "not a finite number", "2/√3"],
        );
        assert!(!d[0].message.contains("too small"), "{}", d[0]);
    }
    let d = problems(Scenario::paper_case2(), "gamma = 1.2", "gamma = 1e308");
    one(&d, "controller.gamma", &["1e308", "1e6"]);
}

#[test]
fn near_values_in_the_main_fields_name_the_field_once() {
    // (line, replacement, field, words): negative, zero, huge, NaN and inf where they mislead.
    let cases = [
        (
            "link_masses = [14.3",
            "link_masses = [1e308",
            "vehicle.link_masses[0]",
            &["1e308 kg", "at most 1e6 kg"][..],
        ),
        (
            "gravity = 9.81",
            "gravity = 1e308",
            "vehicle.hydro.gravity",
            &["1e308 m/s²", "at most 1000"][..],
        ),
        (
            "cdl = 0.1",
            "cdl = -1.0",
            "vehicle.hydro.cdl",
            &["-1", "≥ 0"][..],
        ),
        (
            "cg_z = -0.0425",
            "cg_z = nan",
            "vehicle.cg_z",
            &["NaN m", "between -1000 m and 1000 m"][..],
        ),
        (
            "kappa = 1.0",
            "kappa = 1e-308",
            "controller.kappa",
            &["1e-308", "1e-6"][..],
        ),
        (
            "alpha = 0.5",
            "alpha = inf",
            "weights.alpha",
            &["inf", "≥ 0", "one value for all 8"][..],
        ),
        (
            "q212 = 0.0",
            "q212 = nan",
            "weights.q212",
            &["NaN", "one value for all 8"][..],
        ),
        (
            "q_lim = 1.6707963267948966",
            "q_lim = -1.0",
            "barriers.q_lim",
            &["-1 rad", "> 0"][..],
        ),
        (
            "physical_limit = 1.5707963267948966",
            "physical_limit = 2.0",
            "barriers.physical_limit",
            &["2 rad", "below the barrier pole", "1.6707963267948966 rad"][..],
        ),
        (
            "t_end = 30.0",
            "t_end = -1.0",
            "simulation.t_end",
            &["-1", "> 0"][..],
        ),
        (
            "t_end = 30.0",
            "t_end = 1e308",
            "simulation.t_end",
            &["1e308 s"][..],
        ),
        (
            "rtol = 0.000000001",
            "rtol = 2.0",
            "simulation.rtol",
            &["2", "at most 1"][..],
        ),
    ];
    for (from, to, field, words) in cases {
        let d = problems(Scenario::paper_case2(), from, to);
        if field == "simulation.t_end" && to.contains("1e308") {
            // Both the output and the memory bound are exceeded: two problems, each of t_end.
            assert!(
                d.iter()
                    .all(|x| x.field == field && x.message.contains("1e308 s")),
                "{d:#?}"
            );
            continue;
        }
        one(&d, field, words);
    }
}

#[test]
fn a_torque_limit_may_be_inf_and_is_reported_once() {
    let base = Scenario::obstacle_pipe_filter();
    assert!(problems_or_none(&base, "torque_limit = 150.0", "torque_limit = inf").is_none());
    let d = problems(base, "torque_limit = 150.0", "torque_limit = nan");
    one(&d, "plant.torque_limit", &["NaN N·m", "inf for no limit"]);
}

#[test]
fn an_obstacle_beyond_the_world_is_its_own_field() {
    let d = problems(Scenario::obstacle_pipe(), "radius = 0.04", "radius = 1e308");
    one(
        &d,
        "obstacles[0] (\"pipe\").shape.radius",
        &["1e308 m", "at most 1e6 m"],
    );
}

fn problems_or_none(base: &Scenario, from: &str, to: &str) -> Option<Vec<Diagnostic>> {
    let text = base
        .to_toml()
        .replacen(&format!("\n{from}"), &format!("\n{to}"), 1);
    diagnose(&text).err()
}
