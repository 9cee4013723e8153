//! Reading the workspace's own sources, for the tests of the code's shape (module graph, sizes):
//! the Rust files under a folder, and a file's lines before its test module.

use std::fs;
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`, depth first, into `out`.
///
/// # Panics
/// When a folder or an entry cannot be read (a test has nothing to check without it).
pub fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in fs::read_dir(dir).expect("a readable source folder") {
        let p = e.expect("a directory entry").path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The lines of `text` before its test module: a top-level `#[cfg(test)]` on a `mod` (one on
/// an item inside the code, a method say, does not end it).
///
/// ```
/// let text = "fn a() {}\n    #[cfg(test)]\n    fn b() {}\n#[cfg(test)]\nmod tests {}\n";
/// assert_eq!(test_support::before_test_module(text), ["fn a() {}", "    #[cfg(test)]", "    fn b() {}"]);
/// ```
pub fn before_test_module(text: &str) -> Vec<&str> {
    let lines: Vec<&str> = text.lines().collect();
    let end = (0..lines.len())
        .find(|&i| {
            lines[i] == "#[cfg(test)]"
                && lines
                    .get(i + 1)
                    .is_some_and(|l| l.starts_with("mod ") || l.starts_with("pub mod "))
        })
        .unwrap_or(lines.len());
    lines[..end].to_vec()
}
