//! The sizes a newcomer reads in: no function outside the tests over 80 lines, and no source file
//! over 400 lines (its test module apart) but the tables that are data, named here with why.
//! The sources are rustfmt's (`cargo fmt --check` runs in CI), so a function's body closes on a
//! line of its own at the indentation of its `fn`.

use std::fs;
use std::path::{Path, PathBuf};
use test_support::{before_test_module, rust_files};

/// The longest function, in lines from its `fn` to its closing brace.
const MAX_FUNCTION: usize = 80;
/// The longest source file, in lines before its test module.
const MAX_FILE: usize = 400;
/// Files that are tables of data, exempt from [`MAX_FILE`].
const TABLES: [(&str, &str); 1] = [(
    "aiauv-scenario/src/reference/fields.rs",
    "the table of every scenario field (one entry a field), from which docs/scenario-reference.md is generated",
)];

/// Whether `line` starts a function with a body (its name returned), and its indentation.
fn function_start(line: &str) -> Option<(usize, &str)> {
    let indent = line.len() - line.trim_start().len();
    let mut rest = line.trim_start();
    for prefix in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "unsafe ",
        "extern \"C\" ",
    ] {
        rest = rest.strip_prefix(prefix).unwrap_or(rest);
    }
    if let Some(r) = rest.strip_prefix("pub(in ") {
        rest = r.split_once(") ").map_or(r, |(_, r)| r);
    }
    let name = rest.strip_prefix("fn ")?;
    let end = name
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(name.len());
    Some((indent, &name[..end]))
}

/// Every function of `lines` with its first line (1-based) and length.
fn functions<'a>(lines: &[&'a str]) -> Vec<(&'a str, usize, usize)> {
    let mut out = Vec::new();
    for (i, line) in lines.iter().enumerate() {
        let Some((indent, name)) = function_start(line) else {
            continue;
        };
        // The signature ends at its body's `{` or, for a declaration, at a `;` (a signature may
        // span lines); a one-line body closes on the same line.
        let Some(sig_end) = (i..lines.len()).find(|&k| {
            let t = lines[k].trim_end();
            t.ends_with('{') || t.ends_with(';') || t.ends_with('}')
        }) else {
            continue;
        };
        if !lines[sig_end].trim_end().ends_with('{') {
            continue;
        }
        let close = " ".repeat(indent) + "}";
        if let Some(k) = (i + 1..lines.len()).find(|&k| lines[k].trim_end() == close) {
            out.push((name, i + 1, k - i + 1));
        }
    }
    out
}

fn sources() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut files = Vec::new();
    for e in fs::read_dir(&root).expect("the crates folder") {
        let src = e.unwrap().path().join("src");
        if src.is_dir() {
            rust_files(&src, &mut files);
        }
    }
    rust_files(&root.join("../python/src"), &mut files);
    files.sort();
    files
}

#[test]
fn no_long_function_and_no_long_file_but_the_tables() {
    let files = sources();
    assert!(
        files.len() > 100,
        "the workspace's sources: {}",
        files.len()
    );
    let (mut long_fns, mut long_files) = (Vec::new(), Vec::new());
    for f in &files {
        let text = fs::read_to_string(f).expect("a readable source file");
        let lines = before_test_module(&text);
        let path = f.to_string_lossy();
        if lines.len() > MAX_FILE && !TABLES.iter().any(|(t, _)| path.ends_with(t)) {
            long_files.push(format!("{path}: {} lines", lines.len()));
        }
        for (name, at, len) in functions(&lines) {
            if len > MAX_FUNCTION {
                long_fns.push(format!("{path}:{at}: fn {name}, {len} lines"));
            }
        }
    }
    assert!(
        long_fns.is_empty() && long_files.is_empty(),
        "functions over {MAX_FUNCTION} lines:\n{}\nfiles over {MAX_FILE} lines:\n{}",
        long_fns.join("\n"),
        long_files.join("\n")
    );
}

/// The measure itself: a function from its `fn` line to its closing brace, at any indentation;
/// a declaration without a body (its signature on one line or several) and a one-line body are
/// not functions to measure; the test module is cut at its `#[cfg(test)]`.
#[test]
fn functions_are_measured_from_fn_to_brace() {
    let text = "\
pub fn a(x: f64) -> f64 {
    x
}
impl S {
    pub(crate) fn b(&self) {
        let y = 1;

        let z = 2;
    }
    fn c(&self) {}
    fn d(&self);
    fn g(
        &self,
    ) -> f64;
    pub(in crate::m) fn e() {
    }
}
#[cfg(test)]
mod tests {
    fn f() {
    }
}
";
    let lines = before_test_module(text);
    assert_eq!(lines.len(), 17);
    assert_eq!(functions(&lines), [("a", 1, 3), ("b", 5, 5), ("e", 15, 2)]);
}

/// The simulation core (`aiauv-sim`) stays a quarter of the code at most (lines before the test
/// modules, every crate's `src` and the Python package's), the studies, the CLI, the schema and
/// the bindings being above or beside it.
#[test]
fn the_simulation_core_is_at_most_a_quarter_of_the_code() {
    let (mut core, mut all) = (0usize, 0usize);
    for f in sources() {
        let n = before_test_module(&fs::read_to_string(&f).expect("a readable source file")).len();
        all += n;
        if f.to_string_lossy().contains("/aiauv-sim/src/") {
            core += n;
        }
    }
    let share = core as f64 / all as f64;
    assert!(core > 1000, "the core's sources were found: {core} lines");
    assert!(
        share <= 0.25,
        "aiauv-sim is {core} of {all} lines ({:.1} %), above 25 %",
        100.0 * share
    );
}
