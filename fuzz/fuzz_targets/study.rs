//! Study file text → study → its first and last runs, shortened: the contract of
//! `aiauv_study::fuzzing::check_study_text` on arbitrary bytes. Seed the corpus with the studies
//! (`cp studies/*.toml fuzz/corpus/study/`).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        if let Err(why) = aiauv_study::fuzzing::check_study_text(text) {
            panic!("{why}");
        }
    }
});
