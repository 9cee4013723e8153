//! Mutated scenarios at volume: field deletions, type swaps, extreme and non-finite numbers,
//! wrong lengths, empty and huge arrays, duplicated (colliding) obstacle names — none may panic,
//! every rejection names its field, every accepted scenario ends in a result or a typed stop
//! ([`aiauv_study::fuzzing`]). `PROPTEST_CASES` sets the number of inputs (5 000 per test by
//! default, two tests); failures shrink to the smallest mutation list and are kept in
//! `proptest-regressions/`.

#[path = "support/mutate.rs"]
#[allow(dead_code)]
mod mutate;

use aiauv_sim::{Scenario, WorldPreset};
use aiauv_study::fuzzing::{Outcome, check_scenario_text};
use mutate::{Edit, edit, mutated, mutated_text, scenario_edits};
use proptest::prelude::*;
use proptest::sample::Index;

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(5_000);
    ProptestConfig {
        cases,
        max_shrink_iters: 2_000,
        ..ProptestConfig::default()
    }
}

fn check(builtin: usize, edits: Vec<(Index, Edit)>) -> Result<(), TestCaseError> {
    let Some(text) = mutated(builtin, &edits) else {
        return Ok(());
    };
    match check_scenario_text(&text) {
        Ok(_) => Ok(()),
        Err(why) => Err(TestCaseError::fail(format!(
            "{why}\n--- scenario ---\n{text}"
        ))),
    }
}

proptest! {
    #![proptest_config(config())]

    /// The paper's cases and the tracking scenario (index 0–3 and 8 of the built-ins).
    #[test]
    fn mutated_paper_scenarios_keep_the_contract(
        (b, edits) in scenario_edits(prop::sample::select(vec![0usize, 1, 2, 3, 8])),
    ) {
        check(b, edits)?;
    }

    /// The obstacle scenes, with and without the safety filter (index 4–7).
    #[test]
    fn mutated_obstacle_scenarios_keep_the_contract((b, edits) in scenario_edits(4usize..8)) {
        check(b, edits)?;
    }
}

/// The scenes of the sections the paper's cases leave out: the filtered pipe, station-keeping
/// and the tip task, each in the ocean world (`[current]`, `[hardware]`,
/// `[perception]`, the 200 Hz held loop). A fifth of the other tests' inputs: each run is the
/// sampled-data loop with the tracker.
#[test]
fn mutated_ocean_scenarios_keep_the_contract() {
    use proptest::test_runner::{TestCaseError, TestRunner};
    let texts: Vec<String> = [
        "obstacle-pipe-filter",
        "paper-case2-station",
        "tip-beside-pipe",
    ]
    .iter()
    .map(|b| {
        WorldPreset::Ocean
            .apply(&Scenario::builtin(b).unwrap())
            .to_toml()
    })
    .collect();
    for t in &texts {
        for section in ["[current]", "[hardware]", "[perception]"] {
            assert!(t.contains(section), "{section}");
        }
    }
    let mut config = config();
    config.cases = (config.cases / 5).max(1);
    let strategy = (
        0..texts.len(),
        prop::collection::vec((any::<Index>(), edit()), 1..4),
    );
    let r = TestRunner::new(config).run(&strategy, |(k, edits)| {
        let Some(text) = mutated_text(&texts[k], &edits) else {
            return Ok(());
        };
        match check_scenario_text(&text) {
            Ok(_) => Ok(()),
            Err(why) => Err(TestCaseError::fail(format!(
                "{why}\n--- scenario ---\n{text}"
            ))),
        }
    });
    if let Err(e) = r {
        panic!("{e}");
    }
}

#[test]
fn every_builtin_keeps_the_contract_unmutated() {
    for (name, make) in aiauv_sim::BUILTINS {
        let r = check_scenario_text(&make().to_toml());
        assert!(
            matches!(
                r,
                Ok(Outcome::Ran | Outcome::Stopped | Outcome::SearchFailed)
            ),
            "{name}: {r:?}"
        );
    }
}

/// Inputs the long fuzzing session found breaking the contract, kept as regression cases.
#[test]
fn regressions_found_by_fuzzing() {
    let pipe = Scenario::builtin("obstacle-pipe").unwrap().to_toml();
    for (from, to) in [
        // A NaN physical limit reached the ξ(0) search, whose bounds panicked in `clamp`.
        (
            "physical_limit = 1.5707963267948966",
            "physical_limit = nan",
        ),
        (
            "physical_limit = 1.5707963267948966",
            "physical_limit = inf",
        ),
        // A NaN barrier pole was accepted and only failed the search.
        ("q_lim = 1.6707963267948966", "q_lim = nan"),
    ] {
        assert!(pipe.contains(from), "{from}");
        let text = pipe.replace(from, to);
        assert_eq!(check_scenario_text(&text), Ok(Outcome::Invalid), "{to}");
    }
    // A thruster on link 0 (links are numbered from 1) overflowed while its error message was
    // written.
    let filter = Scenario::builtin("obstacle-pipe-filter").unwrap();
    let text = filter.to_toml().replacen("link = 3", "link = 0", 1);
    assert_ne!(text, filter.to_toml());
    assert_eq!(check_scenario_text(&text), Ok(Outcome::Invalid));
    let err = aiauv_sim::prepare(&Scenario::from_toml(&text).unwrap())
        .err()
        .unwrap()
        .to_string();
    assert!(
        err.contains("is on link 0, but the vehicle has links 1..=9"),
        "{err}"
    );
    // A base sensor faster than the floats of time resolve (1e300 Hz: a period of 1e-300 s)
    // stalled its clock in the first call: the mutated ocean scenes hung there. Refused now.
    let ocean = WorldPreset::Ocean.apply(&filter).to_toml();
    let text = ocean.replacen("base_rate = 50.0", "base_rate = 1e300", 1);
    assert_ne!(text, ocean);
    assert_eq!(check_scenario_text(&text), Ok(Outcome::Invalid));
}
