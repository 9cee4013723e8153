//! A barrier kind is its file and the registry: the code that is no kind's names none. Each
//! `MarginId` variant is written only in the registry (`margins/mod.rs`), in its kind's file, and
//! where a reader maps recorded columns back to margins (the report's contact); and the weights'
//! evaluation, the values, the names and events, and the safety filter name no kind's field —
//! they call the registry, which sends each question to its kind. What breaks it is named with
//! its line, so that a kind's code goes back into its file.

use std::fs;
use std::path::{Path, PathBuf};
use test_support::{before_test_module, rust_files};

/// Each kind's variant and its file in `aiauv-control/src/margins/`.
const KINDS: [(&str, &str); 3] = [
    ("MarginId::Pair", "pair.rs"),
    ("MarginId::Joint", "joint.rs"),
    ("MarginId::Obstacle", "obstacle.rs"),
];

/// Files besides the registry and the kind's own that may name a variant, with why.
const READERS: [(&str, &str); 1] = [(
    "aiauv-cli/src/report/data/contact.rs",
    "maps the recorded pair and obstacle clearance columns back to their margins",
)];

/// The kinds' fields of the weights, the cache and the values.
const KIND_FIELDS: [&str; 14] = [
    "collision",
    "beta_c",
    "gc",
    "grad_gc",
    "q_lim",
    "beta_l",
    "dgl",
    "obstacles",
    "go",
    "grad_go",
    "cores",
    "pair_pole",
    "pair_clearance",
    "obstacle_clearance",
];

/// The code that is no kind's, under `aiauv-control/src/` (a folder ends in `/`).
const GENERIC: [&str; 5] = [
    "weights.rs",
    "margins/barrier_weights.rs",
    "margins/values.rs",
    "margins/layout.rs",
    "filter/",
];

fn crates() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the crates folder")
        .to_path_buf()
}

/// `(path under crates/, line number, code)` of every code line before the test modules, with
/// comments cut.
fn code_lines() -> Vec<(String, usize, String)> {
    let root = crates();
    let mut files = Vec::new();
    for e in fs::read_dir(&root).expect("the crates folder") {
        let src = e.expect("an entry").path().join("src");
        if src.is_dir() {
            rust_files(&src, &mut files);
        }
    }
    let mut out = Vec::new();
    for f in files {
        let text = fs::read_to_string(&f).expect("a readable source");
        let rel = f
            .strip_prefix(&root)
            .expect("under crates/")
            .to_string_lossy()
            .replace('\\', "/");
        for (i, line) in before_test_module(&text).into_iter().enumerate() {
            let code = line.split("//").next().unwrap_or("").to_string();
            out.push((rel.clone(), i + 1, code));
        }
    }
    out
}

/// Whether `code` names `.field` as a whole word.
fn names_field(code: &str, field: &str) -> bool {
    let pat = format!(".{field}");
    code.match_indices(&pat).any(|(at, _)| {
        let next = code[at + pat.len()..].chars().next();
        !next.is_some_and(|c| c.is_alphanumeric() || c == '_')
    })
}

#[test]
fn each_variant_is_named_in_the_registry_and_its_kind_only() {
    let mut stray = Vec::new();
    for (file, line, code) in code_lines() {
        for (variant, own) in KINDS {
            if !code.contains(variant) {
                continue;
            }
            let allowed = file == "aiauv-control/src/margins/mod.rs"
                || file == format!("aiauv-control/src/margins/{own}")
                || READERS.iter().any(|(f, _)| *f == file);
            if !allowed {
                stray.push(format!("{file}:{line}: {variant}: {}", code.trim()));
            }
        }
    }
    assert!(
        stray.is_empty(),
        "a kind's variant outside the registry and its file (move the question into \
         `margins/<kind>.rs` and send it from `margins/mod.rs`):\n{}",
        stray.join("\n")
    );
}

#[test]
fn the_code_that_is_no_kinds_names_no_kinds_field() {
    let mut stray = Vec::new();
    let mut seen = [0; GENERIC.len()];
    for (file, line, code) in code_lines() {
        let Some(rel) = file.strip_prefix("aiauv-control/src/") else {
            continue;
        };
        let generic = GENERIC.iter().position(|g| {
            if g.ends_with('/') {
                rel.starts_with(g)
            } else {
                rel == *g
            }
        });
        let Some(g) = generic else {
            continue;
        };
        seen[g] += 1;
        for field in KIND_FIELDS {
            if names_field(&code, field) {
                stray.push(format!("{file}:{line}: .{field}: {}", code.trim()));
            }
        }
    }
    for (g, lines) in GENERIC.iter().zip(seen) {
        assert!(
            lines > 10,
            "only {lines} lines of aiauv-control/src/{g} were read (moved?)"
        );
    }
    assert!(
        stray.is_empty(),
        "a kind's field in code that is no kind's (ask the registry, `margins/mod.rs`):\n{}",
        stray.join("\n")
    );
}

#[test]
fn a_field_is_found_as_a_whole_word() {
    assert!(names_field("w.beta_c[i] * c.gc", "gc"));
    assert!(names_field("w.beta_c[i] * c.gc", "beta_c"));
    assert!(!names_field("c.gc_old", "gc"));
    assert!(!names_field("w.obstacles_seen", "obstacles"));
}
