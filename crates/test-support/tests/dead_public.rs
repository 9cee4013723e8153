//! No dead public function: every `pub fn` of the workspace's sources is named somewhere besides
//! its definition — by other code, a test, a bench, an example, a doc example, the Python
//! package's tests, the C++ wrapper and its tests, or the report's page. The generated C header
//! is left out of the search, since it repeats every C function by construction.
//!
//! The search is by name, so a dead function that shares its name with something else in use
//! escapes it: the test finds the functions nobody names at all, which is what a dead one
//! mostly is.

use std::collections::HashMap;
use std::fs;
use std::path::{Path, PathBuf};

/// The files searched for names: code, tests and scripts of every language here.
const SEARCHED: [&str; 7] = ["rs", "py", "pyi", "c", "cpp", "hpp", "js"];
/// Generated, and so left out of the search.
const GENERATED: [&str; 1] = ["aiauv-capi/include/aiauv.h"];

fn files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).expect("a readable folder") {
        let p = e.expect("a directory entry").path();
        let name = p.file_name().unwrap().to_string_lossy();
        if p.is_dir() {
            if !(name.starts_with('.') || name == "target" || name == "node_modules") {
                files(&p, out);
            }
        } else if p
            .extension()
            .is_some_and(|x| SEARCHED.contains(&x.to_string_lossy().as_ref()))
        {
            out.push(p);
        }
    }
}

/// Every identifier of `text`, counted into `counts`.
fn count_words(text: &str, counts: &mut HashMap<String, usize>) {
    let mut word = String::new();
    for c in text.chars().chain(std::iter::once(' ')) {
        if c.is_alphanumeric() || c == '_' {
            word.push(c);
        } else if !word.is_empty() {
            if !word.starts_with(|c: char| c.is_ascii_digit()) {
                *counts.entry(std::mem::take(&mut word)).or_default() += 1;
            }
            word.clear();
        }
    }
}

/// The names of the `pub fn`s of `text` (not `pub(crate)` and the like).
fn public_functions(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| {
            let mut rest = l.trim_start().strip_prefix("pub ")?;
            for prefix in ["const ", "unsafe ", "extern \"C\" "] {
                rest = rest.strip_prefix(prefix).unwrap_or(rest);
            }
            let name = rest.strip_prefix("fn ")?;
            let end = name
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(name.len());
            Some(name[..end].to_string())
        })
        .collect()
}

#[test]
fn every_public_function_is_named_somewhere_else() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let mut all = Vec::new();
    files(&root, &mut all);
    let mut counts = HashMap::new();
    let mut defined = Vec::new();
    for f in &all {
        let path = f.to_string_lossy().replace('\\', "/");
        if GENERATED.iter().any(|g| path.ends_with(g)) {
            continue;
        }
        let text = fs::read_to_string(f).expect("a readable file");
        count_words(&text, &mut counts);
        let source = (path.contains("/crates/") || path.contains("/python/src/"))
            && path.contains("/src/")
            && path.ends_with(".rs");
        if source {
            defined.extend(
                public_functions(&text)
                    .into_iter()
                    .map(|n| (n, path.clone())),
            );
        }
    }
    assert!(
        defined.len() > 500,
        "the public functions: {}",
        defined.len()
    );
    let dead: Vec<String> = defined
        .iter()
        .filter(|(name, _)| counts.get(name).copied().unwrap_or(0) <= 1)
        .map(|(name, path)| format!("{path}: pub fn {name}"))
        .collect();
    assert!(
        dead.is_empty(),
        "public functions nobody names:\n{}",
        dead.join("\n")
    );
}

/// The parts: identifiers counted whole (not inside longer ones, not numbers), and `pub fn`s
/// found with their qualifiers but not `pub(crate)` ones.
#[test]
fn names_are_counted_whole() {
    let mut c = HashMap::new();
    count_words("fn a_b(x) { a_b(1); a_bc(2); 2e3 }", &mut c);
    assert_eq!(c.get("a_b"), Some(&2));
    assert_eq!(c.get("a_bc"), Some(&1));
    assert_eq!(c.get("2e3"), None);
    let text = "pub fn one() {}\n    pub const fn two() {}\npub(crate) fn three() {}\n    pub unsafe extern \"C\" fn four() {}\n";
    assert_eq!(public_functions(text), ["one", "two", "four"]);
}
