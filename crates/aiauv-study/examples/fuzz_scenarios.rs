//! A long fuzzing session on the stable toolchain: mutated built-in scenarios (the strategies of
//! the property test) checked against [`aiauv_study::fuzzing`]'s contract, on every core, with a
//! count of the outcomes. The first contract violation is shrunk and printed.
//!
//! ```text
//! cargo run --profile test -p aiauv-study --example fuzz_scenarios -- 100000 [seed]
//! ```
//!
//! The test profile optimises and keeps overflow checks and debug assertions, which a release
//! build would not: an arithmetic overflow is a panic, and so a contract violation.

#[path = "../tests/support/mutate.rs"]
#[allow(dead_code)]
mod mutate;

use aiauv_study::fuzzing::{Outcome, check_scenario_text};
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use rayon::prelude::*;
use std::sync::Mutex;
use std::time::Instant;

fn main() {
    let mut args = std::env::args().skip(1);
    let total: u32 = args.next().and_then(|a| a.parse().ok()).unwrap_or(10_000);
    let seed: u64 = args.next().and_then(|a| a.parse().ok()).unwrap_or(1);
    let chunks = 64u32;
    let counts = Mutex::new([0usize; 6]);
    let start = Instant::now();
    let failures: Vec<String> = (0..chunks)
        .into_par_iter()
        .filter_map(|c| {
            let mut key = [0u8; 32];
            key[..8].copy_from_slice(&seed.to_le_bytes());
            key[8..12].copy_from_slice(&c.to_le_bytes());
            // The first `total mod chunks` chunks take one input more: `total` in all.
            let config = Config {
                cases: total / chunks + u32::from(c < total % chunks),
                failure_persistence: None,
                ..Config::default()
            };
            let rng = TestRng::from_seed(RngAlgorithm::ChaCha, &key);
            let mut runner = TestRunner::new_with_rng(config, rng);
            let r = runner.run(&mutate::scenario_edits(0usize..9), |(b, edits)| {
                let Some(text) = mutate::mutated(b, &edits) else {
                    counts.lock().unwrap()[5] += 1;
                    return Ok(());
                };
                let outcome = check_scenario_text(&text)
                    .map_err(|why| TestCaseError::fail(format!("{why}\n{text}")))?;
                let k = match outcome {
                    Outcome::Unreadable => 0,
                    Outcome::Invalid => 1,
                    Outcome::SearchFailed => 2,
                    Outcome::Ran => 3,
                    Outcome::Stopped => 4,
                };
                counts.lock().unwrap()[k] += 1;
                Ok(())
            });
            r.err().map(|e| e.to_string())
        })
        .collect();
    let c = counts.into_inner().unwrap();
    println!(
        "{} inputs in {:.0} s: {} unreadable, {} invalid, {} search failed, {} ran, {} stopped, {} not serialisable",
        c.iter().sum::<usize>(),
        start.elapsed().as_secs_f64(),
        c[0],
        c[1],
        c[2],
        c[3],
        c[4],
        c[5]
    );
    for f in &failures {
        println!("contract broken:\n{f}");
    }
    if !failures.is_empty() {
        std::process::exit(1);
    }
}
