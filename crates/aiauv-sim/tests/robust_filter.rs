//! The robust safety filter on whole runs: the margin it keeps for every plant of the model
//! error it is told.

use aiauv_sim::{FilterSpec, Scenario, UncertaintySpec, run};

/// The closest approach of a run over the pairs and the obstacles (m), and whether it ran to the
/// end.
fn closest(s: &Scenario) -> (f64, bool) {
    let out = run(s).unwrap();
    let sm = &out.summary;
    let obstacles = sm
        .obstacles
        .values()
        .map(|o| o.min_clearance)
        .fold(f64::INFINITY, f64::min);
    (sm.min_clearance.min(obstacles), out.failure.is_none())
}

/// The moving-ball scene (a ball rising into link 7's path at 0.2 m/s) with the joints-only
/// filter at its 0.02 m clearance, with braking rows, told that the true inertia and drag are
/// 1.5 to 2.5 times its estimates. The same scene is run with the estimates at each end of that
/// range and inside it (`M̂ = M/μ` for μ ∈ {1.5, 2, 2.5}, `D̂ = D/δ` for δ ∈ {1.5, 2.5}): every
/// run keeps the clearance to within the integration's error (closest measured 0.020036 m).
/// Today's rows (told nothing, no braking) lose 8 mm of it at μ = δ = 2 (case 2: 0.0119 m).
#[test]
fn the_margin_holds_for_every_plant_in_the_box() {
    let d_safe = 0.02;
    let mut base = Scenario::obstacle_moving_ball_filter();
    base.filter = Some(FilterSpec {
        clearance: d_safe,
        thrusters: false,
        uncertainty: UncertaintySpec {
            inertia: [1.5, 2.5],
            drag: [1.5, 2.5],
            thrust: 0.0,
        },
        braking: Some(0.5),
        ..FilterSpec::default()
    });
    base.simulation.t_end = 12.0;
    let mut worst = f64::INFINITY;
    for mu in [1.5, 2.0, 2.5] {
        for delta in [1.5, 2.5] {
            let mut s = base.clone();
            s.plant.inertia_estimate = 1.0 / mu;
            s.plant.drag_estimate = 1.0 / delta;
            let (c, completed) = closest(&s);
            assert!(completed, "μ = {mu}, δ = {delta}");
            worst = worst.min(c);
        }
    }
    assert!(worst >= d_safe - 1e-5, "closest {worst} m");
    let mut nominal = base.clone();
    let f = nominal.filter.as_mut().unwrap();
    f.uncertainty = UncertaintySpec::default();
    f.braking = None;
    let (c, _) = closest(&nominal);
    assert!(c < d_safe - 1e-3, "the nominal rows keep {c} m");
}
