//! The linear MPC with obstacle constraints in the closed loop: a static ball in front of link 7,
//! a bad `[mpc]` section, and a comparison of a few scenes with the `mpc` method.

use aiauv_sim::{MpcSpec, run};
use aiauv_study::compare::{AvoidMethod, CompareSpec, compare_runs, compare_template};

// The avoidance baselines' scenes, shared with aiauv-sim's tests of the potential field.
#[path = "../../aiauv-sim/tests/support/scenes.rs"]
mod scenes;
use scenes::ball_in_front;

#[test]
fn the_mpc_keeps_the_link_off_the_ball_the_baseline_touches() {
    let s = ball_in_front();
    let bare = run(&s).unwrap();
    let touched = bare.summary.obstacles["pipe"].min_clearance;
    assert!(touched <= 1e-9, "baseline clearance {touched}");
    let mut m = s.clone();
    m.mpc = Some(MpcSpec {
        clearance: 0.02,
        ..MpcSpec::new(10, 0.05)
    });
    let out = run(&m).unwrap();
    assert!(out.failure.is_none(), "{:?}", out.failure);
    let kept = out.summary.obstacles["pipe"].min_clearance;
    // It keeps 0.02 m on its linearised prediction; the realised loop (the plant's inertia and
    // drag twice the controller's) is allowed 5 mm less.
    assert!(kept > 0.015, "MPC clearance {kept}");
}

#[test]
fn a_bad_mpc_section_is_a_field_problem() {
    let mut s = ball_in_front();
    s.mpc = Some(MpcSpec::new(0, 0.05));
    let e = aiauv_sim::prepare(&s).unwrap_err().to_string();
    assert!(e.contains("mpc.horizon") && e.contains("1..=50"), "{e}");
    s.mpc = Some(MpcSpec::new(10, -0.05));
    let e = aiauv_sim::prepare(&s).unwrap_err().to_string();
    assert!(e.contains("mpc.dt") && e.contains("-0.05"), "{e}");
}

/// Three scenes of seed 1 with the baseline and the MPC: a row per method, every run finished,
/// and the baseline's runs those of a comparison without the MPC (adding it changes nothing
/// else).
#[test]
fn a_comparison_with_the_mpc_runs_every_scene() {
    let spec = CompareSpec {
        template: compare_template(),
        filter: aiauv_sim::FilterSpec::default(),
        scenes: 3,
        seed: 1,
        predicted: 0,
        family: aiauv_study::scenes::SceneFamily::Default,
        potential: aiauv_study::compare::default_potential(),
        mpc: aiauv_study::compare::default_mpc(),
        only: vec![AvoidMethod::Baseline, AvoidMethod::Mpc],
        world: aiauv_sim::WorldPreset::Still,
        shard: None,
    };
    let runs = compare_runs(&spec, &[], &|_| Ok(())).unwrap().runs;
    assert_eq!(runs.len(), 6);
    for r in &runs {
        assert!(r.status != aiauv_sim::outcome::RunStatus::Invalid, "{r:?}");
    }
    let alone = compare_runs(
        &CompareSpec {
            only: vec![AvoidMethod::Baseline],
            ..spec.clone()
        },
        &[],
        &|_| Ok(()),
    )
    .unwrap()
    .runs;
    let base: Vec<_> = runs
        .iter()
        .filter(|r| r.method == AvoidMethod::Baseline)
        .map(aiauv_study::compare::CompareRun::without_time)
        .collect();
    let base_alone: Vec<_> = alone
        .iter()
        .map(aiauv_study::compare::CompareRun::without_time)
        .collect();
    assert_eq!(base, base_alone);
}
