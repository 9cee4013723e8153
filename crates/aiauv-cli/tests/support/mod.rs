//! Helpers shared by the CLI's test files: the binary, a scratch directory, its stderr.
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::{Command, Output};

/// Runs the `aiauv` binary with `args`.
pub fn aiauv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// A fresh, empty directory for one test (`kind` keeps the test files apart).
pub fn scratch(kind: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aiauv-cli-{kind}-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The standard error of a finished command, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}
