//! No dead public function: every `pub fn` of the workspace's sources is named somewhere besides
//! its definition — by other code, a test, a bench, an example, a doc example, the Python
//! package's tests, the C++ wrapper and its tests, or the report's page. What is searched is the
//! tracked files (`git ls-files`): nothing a build or an environment leaves in the checkout. The
//! generated C header is left out, since it repeats every C function by construction, and so are
//! the vendored libraries of the report. In Rust files the prose of comments is not a use (an
//! intra-doc link keeps nothing alive); the code of a doc example is.
//!
//! The search is by name, so a dead function that shares its name with something else in use
//! escapes it: the test finds the functions nobody names at all, which is what a dead one
//! mostly is.

use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// The files searched for names: code, tests and scripts of every language here.
const SEARCHED: [&str; 7] = ["rs", "py", "pyi", "c", "cpp", "hpp", "js"];
/// Left out of the search: generated (a file), or vendored (a folder, ending in `/`).
const LEFT_OUT: [&str; 2] = [
    "crates/aiauv-capi/include/aiauv.h",
    "crates/aiauv-cli/assets/vendor/",
];

/// The tracked files of the repository at `root` (relative paths) with a searched extension.
fn tracked(root: &Path) -> Vec<String> {
    let out = Command::new("git")
        .arg("-C")
        .arg(root)
        .args(["ls-files", "-z"])
        .output()
        .expect("git, to list the tracked files (the test needs the repository's checkout)");
    assert!(
        out.status.success(),
        "git ls-files: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout)
        .expect("UTF-8 paths")
        .split('\0')
        .filter(|p| {
            Path::new(p)
                .extension()
                .is_some_and(|x| SEARCHED.contains(&x.to_string_lossy().as_ref()))
                && !LEFT_OUT.iter().any(|l| {
                    if l.ends_with('/') {
                        p.starts_with(l)
                    } else {
                        p == l
                    }
                })
        })
        .map(str::to_string)
        .collect()
}

/// The text of a Rust file that can name a function: its code, and the code of its doc
/// examples (the fenced blocks of its comments), not the comments' prose.
fn rust_code(text: &str) -> String {
    let mut out = String::new();
    let mut example = false;
    for line in text.lines() {
        let t = line.trim_start();
        let comment = t
            .strip_prefix("//!")
            .or_else(|| t.strip_prefix("///"))
            .or_else(|| t.strip_prefix("//"));
        match comment {
            Some(c) if c.trim_start().starts_with("```") => example = !example,
            Some(c) if example => out.push_str(c),
            Some(_) => {}
            None => out.push_str(line),
        }
        out.push('\n');
    }
    out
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
    let files = tracked(&root);
    assert!(files.len() > 200, "the tracked sources: {}", files.len());
    let mut counts = HashMap::new();
    let mut defined = Vec::new();
    for path in &files {
        let bytes = std::fs::read(root.join(path)).expect("a readable tracked file");
        let text = String::from_utf8_lossy(&bytes);
        if path.ends_with(".rs") {
            count_words(&rust_code(&text), &mut counts);
            let source = (path.starts_with("crates/") || path.starts_with("python/"))
                && path.split('/').nth(2) == Some("src");
            if source {
                defined.extend(
                    public_functions(&text)
                        .into_iter()
                        .map(|n| (n, path.clone())),
                );
            }
        } else {
            count_words(&text, &mut counts);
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

/// The parts: identifiers counted whole (not inside longer ones, not numbers), `pub fn`s found
/// with their qualifiers but not `pub(crate)` ones, and the code of a Rust file read without
/// its comments' prose but with its doc examples.
#[test]
fn names_are_counted_whole() {
    let mut c = HashMap::new();
    count_words("fn a_b(x) { a_b(1); a_bc(2); 2e3 }", &mut c);
    assert_eq!(c.get("a_b"), Some(&2));
    assert_eq!(c.get("a_bc"), Some(&1));
    assert_eq!(c.get("2e3"), None);
    let text = "pub fn one() {}\n    pub const fn two() {}\npub(crate) fn three() {}\n    pub unsafe extern \"C\" fn four() {}\n";
    assert_eq!(public_functions(text), ["one", "two", "four"]);
    let code = rust_code(
        "/// Calls [`gone`] in prose.\n/// ```\n/// kept();\n/// ```\nfn f() { used(); } // trailing\n",
    );
    let mut c = HashMap::new();
    count_words(&code, &mut c);
    assert_eq!(
        (c.get("gone"), c.get("kept"), c.get("used")),
        (None, Some(&1), Some(&1))
    );
}
