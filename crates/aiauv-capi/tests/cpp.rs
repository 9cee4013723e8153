//! The ABI from C++ and C, compiled with the system's g++/gcc (the Debian package `g++`, which
//! `scripts/test.sh` installs) against the library this test build produced: case 2's closed
//! loop from C++ against the Rust sampled-data run (≤ 1e-12), bad measurements and scenarios,
//! the ros2_control-shaped example, the overhead benchmark (run briefly, not timed here), and a
//! C99 program over the header. A missing compiler fails the test; it never skips.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The directory of the library built with this test (`target/<profile>/deps`).
fn lib_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("the test's path");
    let dir = exe.parent().expect("deps").to_path_buf();
    for f in ["libaiauv_capi.so", "libaiauv_capi.a"] {
        assert!(
            dir.join(f).exists(),
            "{f} is not in {}: the library's cdylib and staticlib are built with the tests",
            dir.display()
        );
    }
    dir
}

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Compiles `src` (relative to the crate) into `name` with `compiler`, linking the shared
/// library (or the static one), and returns the program's path.
fn build(compiler: &str, std: &str, src: &str, name: &str, link_static: bool) -> PathBuf {
    let lib = lib_dir();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("capi")
        .join(name);
    std::fs::create_dir_all(out.parent().unwrap()).unwrap();
    let mut cmd = Command::new(compiler);
    cmd.args([
        std,
        "-O2",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-ffp-contract=off",
    ])
    .arg("-I")
    .arg(crate_dir().join("include"))
    .arg(crate_dir().join(src));
    if std == "-std=c99" {
        cmd.arg("-pedantic");
    }
    if link_static {
        cmd.arg(lib.join("libaiauv_capi.a"))
            .args(["-lpthread", "-ldl", "-lm"]);
    } else {
        cmd.arg(format!("-L{}", lib.display()))
            .arg("-laiauv_capi")
            .arg(format!("-Wl,-rpath,{}", lib.display()));
    }
    cmd.arg("-o").arg(&out);
    let r = cmd.output().unwrap_or_else(|e| {
        panic!("cannot run {compiler} ({e}): install the Debian package g++ (scripts/test.sh does)")
    });
    assert!(
        r.status.success(),
        "{compiler} failed on {src}:\n{}",
        String::from_utf8_lossy(&r.stderr)
    );
    out
}

/// Runs a program, asserts it succeeded, and returns its standard output.
fn run(program: &Path, args: &[&str]) -> String {
    // Cargo's LD_LIBRARY_PATH (searched before the program's runpath) may hold another build's
    // copy of the library; the program must load the one it was linked with.
    let r = Command::new(program)
        .args(args)
        .env_remove("LD_LIBRARY_PATH")
        .output()
        .expect("run");
    let (out, err) = (
        String::from_utf8_lossy(&r.stdout).into_owned(),
        String::from_utf8_lossy(&r.stderr).into_owned(),
    );
    println!("{out}{err}");
    assert!(
        r.status.success(),
        "{} failed:\n{out}\n{err}",
        program.display()
    );
    out
}

#[test]
fn cpp_closed_loop_reproduces_the_rust_sampled_data_run_and_reports_bad_input() {
    let p = build(
        "g++",
        "-std=c++20",
        "tests/cpp/closed_loop.cpp",
        "closed_loop",
        false,
    );
    let out = run(&p, &["500"]);
    assert!(out.contains("3001 of 3001 Rust samples compared"), "{out}");
    assert!(out.contains("all C++ checks passed"), "{out}");
}

#[test]
fn ros2_style_example_runs_the_closed_loop() {
    let p = build(
        "g++",
        "-std=c++20",
        "examples/ros2_style_controller.cpp",
        "ros2_style_controller",
        false,
    );
    let out = run(&p, &["paper-case2", "2"]);
    assert!(out.contains("[aiauv] 1000 updates, t = 2 s"), "{out}");
}

#[test]
fn overhead_benchmark_builds_and_runs() {
    let p = build(
        "g++",
        "-std=c++20",
        "benches/call_overhead.cpp",
        "call_overhead",
        false,
    );
    let out = run(&p, &["paper-case2", "1000", "20", "3"]);
    assert!(out.contains("overhead"), "{out}");
}

#[test]
fn c99_program_over_the_header_links_the_static_library() {
    let p = build("gcc", "-std=c99", "tests/cpp/c_header.c", "c_header", true);
    let out = run(&p, &[]);
    assert!(
        out.contains("C: scenario: there is no built-in scenario"),
        "{out}"
    );
}
