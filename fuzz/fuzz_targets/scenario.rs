//! Scenario text → validation → a shortened run: the contract of `aiauv_study::fuzzing` on
//! arbitrary bytes. Seed the corpus with the built-ins (`aiauv show NAME > corpus/scenario/NAME`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(why) = aiauv_study::fuzzing::check_scenario_text(text) {
            panic!("{why}");
        }
    }
});
