//! Mutated study files at volume (the studies of `studies/` and a small one of every
//! distribution): field deletions, type swaps, extreme and non-finite numbers, wrong lengths,
//! huge sample counts and grids, paths into every kind of field — none may panic, every
//! rejection names its field, an accepted study stays within [`aiauv_study::sweep::MAX_RUNS`] and
//! its runs keep the scenario contract ([`aiauv_study::fuzzing::check_study_text`]).
//! `PROPTEST_CASES` sets the number of inputs (1 000 by default); a failure shrinks to the
//! smallest list of edits and is printed.

#[path = "support/mutate.rs"]
#[allow(dead_code)]
mod mutate;

use aiauv_study::fuzzing::{Outcome, check_study_text};
use mutate::{mutated_text, study_edit};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::{TestCaseError, TestRunner};

/// Every distribution, a grid and a fixed change, on a short case 2.
const SMALL: &str = r#"
name = "small"
base = "paper-case2"
samples = 3
seed = 5
[set]
"simulation.t_end" = 1.0
"barriers.link_shape" = "capsule"
[[param]]
path = "plant.inertia_estimate"
uniform = [0.3, 1.7]
[[param]]
path = "plant.drag_estimate"
normal = { mean = 0.5, std = 0.2, low = 0.1, high = 1.5 }
[[param]]
path = "vehicle.hydro.cdc"
log-uniform = [0.5, 2.0]
[[param]]
path = "goal.q_desired[3]"
choice = [0.1, 0.2]
[[param]]
path = "weights.beta_c"
grid = { low = 0.01, high = 0.03, count = 3 }
[report]
outcome = "final_error"
"#;

const STUDIES: [&str; 7] = [
    SMALL,
    include_str!("../../../studies/case2-inertia.toml"),
    include_str!("../../../studies/inertia-0.1-2.toml"),
    include_str!("../../../studies/robustness.toml"),
    include_str!("../../../studies/scenes-beta-o.toml"),
    include_str!("../../../studies/ocean-l2-gain.toml"),
    include_str!("../../../studies/ocean-l2-noise.toml"),
];

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|c| c.parse().ok())
        .unwrap_or(1_000);
    ProptestConfig {
        cases,
        max_shrink_iters: 2_000,
        ..ProptestConfig::default()
    }
}

/// The contract on mutated studies; the outcomes are counted so that the test also shows that
/// the mutations reach every kind of outcome (not only unreadable files).
#[test]
fn mutated_studies_keep_the_contract() {
    let counts = std::sync::Mutex::new([0usize; 5]);
    let mut runner = TestRunner::new(config());
    let strategy = (
        0..STUDIES.len(),
        prop::collection::vec((any::<Index>(), study_edit()), 1..4),
    );
    let r = runner.run(&strategy, |(study, edits)| {
        let Some(text) = mutated_text(STUDIES[study], &edits) else {
            return Ok(());
        };
        let k = match check_study_text(&text) {
            Err(why) => return Err(TestCaseError::fail(format!("{why}\n--- study ---\n{text}"))),
            Ok(Outcome::Unreadable) => 0,
            Ok(Outcome::Invalid) => 1,
            Ok(Outcome::SearchFailed) => 2,
            Ok(Outcome::Ran) => 3,
            Ok(Outcome::Stopped) => 4,
        };
        counts.lock().unwrap()[k] += 1;
        Ok(())
    });
    if let Err(e) = r {
        panic!("{e}");
    }
    let c = counts.into_inner().unwrap();
    let n: usize = c.iter().sum();
    eprintln!(
        "{n} studies: {} unreadable, {} invalid, {} search failed, {} ran, {} stopped",
        c[0], c[1], c[2], c[3], c[4]
    );
    // Measured with 1 000 inputs: see the closing lines of the output; each kind must occur.
    assert!(c[0] > 0 && c[1] > 0 && c[3] > n / 20, "{c:?}");
}

#[test]
fn every_study_keeps_the_contract_unmutated() {
    for (k, text) in STUDIES.iter().enumerate() {
        let r = check_study_text(text);
        assert!(
            matches!(
                r,
                Ok(Outcome::Ran | Outcome::Stopped | Outcome::SearchFailed)
            ),
            "study {k}: {r:?}"
        );
    }
}

/// Sizes past the bounds are refused by name before anything is built.
#[test]
fn huge_studies_are_refused_by_field() {
    for (from, to, field) in [
        ("samples = 3", "samples = 9223372036854775807", "samples"),
        ("samples = 3", "samples = 400000", "samples"),
        ("count = 3", "count = 100000000000", "param[4]"),
        ("samples = 3", "samples = 0", "samples"),
    ] {
        assert!(SMALL.contains(from), "{from}");
        let text = SMALL.replace(from, to);
        assert_eq!(check_study_text(&text), Ok(Outcome::Invalid), "{to}");
        let err = aiauv_study::sweep::Study::from_text(&text, "s.toml", |n| {
            Ok(aiauv_sim::Scenario::builtin(n).unwrap())
        })
        .err()
        .unwrap()
        .to_string();
        assert!(err.contains(field), "{to}: {err}");
    }
}

#[test]
fn a_study_without_its_seed_is_refused_with_a_line() {
    let text = SMALL.replace("seed = 5\n", "");
    assert_eq!(check_study_text(&text), Ok(Outcome::Unreadable));
}

/// A bad value in a section that the paper's scenarios leave out (here `[hardware]`, set by a
/// study on a sampled-data base) is a rejection by field, like one in `[simulation]`: the
/// shrunk input of a failure of `mutated_studies_keep_the_contract`.
#[test]
fn a_bad_value_in_an_optional_section_is_a_rejection_by_field() {
    let noise = include_str!("../../../studies/ocean-l2-noise.toml");
    let from = "\"hardware.computation_delay\" = 0.01";
    assert!(noise.contains(from));
    let text = noise.replace(from, "\"hardware.computation_delay\" = 1.5707963267948966");
    assert_eq!(check_study_text(&text), Ok(Outcome::Invalid));
}
