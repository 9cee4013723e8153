//! No module cycle in any crate of the workspace: within each crate, the top-level modules (a
//! file `src/x.rs` or a folder `src/x/`) and the `crate::x` paths between them (outside comments
//! and `#[cfg(test)]` modules) form a graph without a cycle, so each can be read after the ones
//! beneath it. A cycle found is named with its modules and, for each, the file that reaches the
//! next.

use std::collections::{BTreeMap, BTreeSet};
use std::fs;
use std::path::{Path, PathBuf};
use test_support::{before_test_module, rust_files};

/// The code of a file without its test module and its comments.
fn code(text: &str) -> String {
    before_test_module(text)
        .into_iter()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first identifier at the start of `s`.
fn ident(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(s.len());
    &s[..end]
}

/// The top-level modules `text` names through `crate::`: `crate::x`, and each item of
/// `crate::{x, y::z}`.
fn named_modules(text: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for (i, _) in text.match_indices("crate::") {
        let rest = &text[i + "crate::".len()..];
        if let Some(block) = rest.strip_prefix('{') {
            let block = &block[..block.find(';').unwrap_or(block.len())];
            // Items at the block's top level: after `{` or `,` (nested braces skipped).
            let mut depth = 0;
            let mut start = true;
            for (j, c) in block.char_indices() {
                match c {
                    '{' => depth += 1,
                    '}' => depth -= 1,
                    ',' if depth == 0 => start = true,
                    c if c.is_whitespace() => {}
                    _ if start && depth == 0 => {
                        out.insert(ident(&block[j..]).to_string());
                        start = false;
                    }
                    _ => {}
                }
            }
        } else {
            out.insert(ident(rest).to_string());
        }
    }
    out
}

/// The names the crate root re-exports from its modules (`pub use m::{A, B};`, `pub use m::A;`
/// in `lib.rs` or `main.rs`), each with its module: `crate::A` reaches `m`.
fn reexports(src: &Path) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for root in ["lib.rs", "main.rs"] {
        if let Ok(text) = fs::read_to_string(src.join(root)) {
            out.extend(reexports_of(&code(&text)));
        }
    }
    out
}

/// The names the crate root's `text` re-exports, each with its module.
fn reexports_of(text: &str) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for stmt in text.split(';') {
        let stmt = stmt.trim();
        let Some(path) = stmt
            .strip_prefix("pub use ")
            .or_else(|| stmt.strip_prefix("pub(crate) use "))
        else {
            continue;
        };
        let path = path.strip_prefix("crate::").unwrap_or(path);
        let Some((module, items)) = path.split_once("::") else {
            continue;
        };
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            // `a::B` re-exports `B`; `B as C` re-exports `C`.
            let item = item.trim();
            let name = item.rsplit(" as ").next().unwrap_or(item);
            let name = name.rsplit("::").next().unwrap_or(name).trim();
            if !name.is_empty() && name != "self" && name != "*" {
                out.insert(name.to_string(), ident(module).to_string());
            }
        }
    }
    out
}

/// The top-level modules of the crate at `src` and, for each, the modules it names with the
/// file that names each first: through `crate::m` paths, and through the names the crate root
/// re-exports from `m`.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeMap<String, PathBuf>> {
    let mut files: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for e in fs::read_dir(src).expect("a crate's src") {
        let p = e.expect("a directory entry").path();
        let name = p.file_stem().unwrap().to_string_lossy().to_string();
        if p.is_dir() {
            let mut fs_ = Vec::new();
            rust_files(&p, &mut fs_);
            files.insert(name, fs_);
        } else if p.extension().is_some_and(|x| x == "rs") && name != "lib" && name != "main" {
            files.insert(name, vec![p]);
        }
    }
    let reexported = reexports(src);
    let mut graph = BTreeMap::new();
    for (m, fs_) in &files {
        let mut edges = BTreeMap::new();
        for f in fs_ {
            let text = code(&fs::read_to_string(f).expect("a readable source file"));
            for u in named_modules(&text) {
                let u = reexported.get(&u).cloned().unwrap_or(u);
                if u != *m && files.contains_key(&u) {
                    edges.entry(u).or_insert_with(|| f.clone());
                }
            }
        }
        graph.insert(m.clone(), edges);
    }
    graph
}

/// A cycle of `graph`, if it has one (depth-first search, the path to the back edge).
fn find_cycle(graph: &BTreeMap<String, BTreeMap<String, PathBuf>>) -> Option<Vec<String>> {
    fn visit(
        v: &str,
        graph: &BTreeMap<String, BTreeMap<String, PathBuf>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(v.to_string(), 1);
        path.push(v.to_string());
        for w in graph[v].keys() {
            match state.get(w).copied().unwrap_or(0) {
                1 => {
                    let at = path.iter().position(|p| p == w).unwrap();
                    return Some(path[at..].to_vec());
                }
                0 => {
                    if let Some(c) = visit(w, graph, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(v.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for v in graph.keys() {
        if state.get(v).copied().unwrap_or(0) == 0
            && let Some(c) = visit(v, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_crate_has_a_module_cycle() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut crates: Vec<PathBuf> = fs::read_dir(&root)
        .expect("the crates folder")
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.is_dir())
        .collect();
    crates.push(root.join("../python/src"));
    crates.sort();
    assert!(crates.len() >= 9, "the workspace's crates: {crates:?}");
    let mut cycles = Vec::new();
    for src in &crates {
        let graph = module_graph(src);
        if let Some(c) = find_cycle(&graph) {
            let steps: Vec<String> = c
                .iter()
                .zip(c.iter().cycle().skip(1))
                .map(|(a, b)| format!("{a} → {b} ({})", graph[a][b].display()))
                .collect();
            cycles.push(format!("{}: {}", src.display(), steps.join(", ")));
        }
    }
    assert!(cycles.is_empty(), "module cycles:\n{}", cycles.join("\n"));
}

/// The parser finds what a reader sees: `crate::x` paths and the items of a `crate::{…}` list,
/// nested lists skipped, comments and the test module ignored (not code after a `#[cfg(test)]`
/// item), and the names the crate root re-exports with their modules.
#[test]
fn the_paths_are_read_as_written() {
    let text = code(
        "use crate::a::B;\nuse crate::{c, d::{E, F}, g};\n// crate::h in a comment\nfn f() { crate::i::j(); }\nimpl S {\n    #[cfg(test)]\n    fn t() {}\n}\nfn l() { crate::l::m(); }\n#[cfg(test)]\nmod tests { use crate::k; }",
    );
    let got: Vec<String> = named_modules(&text).into_iter().collect();
    assert_eq!(got, ["a", "c", "d", "g", "i", "l"]);
    let cyclic: BTreeMap<String, BTreeMap<String, PathBuf>> = [
        ("x", vec!["y"]),
        ("y", vec!["z"]),
        ("z", vec!["x"]),
        ("w", vec![]),
    ]
    .into_iter()
    .map(|(m, to)| {
        (
            m.to_string(),
            to.into_iter()
                .map(|t| (t.to_string(), PathBuf::from(format!("{m}.rs"))))
                .collect(),
        )
    })
    .collect();
    assert_eq!(
        find_cycle(&cyclic),
        Some(vec!["x".to_string(), "y".into(), "z".into()])
    );
    let reexported = reexports_of("pub use a::{B, c::D, E as F};\npub use g::H;\nuse i::J;\n");
    let pairs: Vec<(&str, &str)> = reexported
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
    assert_eq!(pairs, [("B", "a"), ("D", "a"), ("F", "a"), ("H", "g")]);
    let mut acyclic = cyclic.clone();
    acyclic.get_mut("z").unwrap().clear();
    assert_eq!(find_cycle(&acyclic), None);
}
