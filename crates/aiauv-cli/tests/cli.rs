//! The `aiauv` binary as a user runs it.

mod support;

use std::process::{Command, Output};
use support::{aiauv, stderr};

fn scratch(name: &str) -> std::path::PathBuf {
    support::scratch("test", name)
}

#[test]
fn list_names_the_builtin_scenario() {
    let o = aiauv(&["list"]);
    assert!(o.status.success());
    let out = String::from_utf8_lossy(&o.stdout);
    for name in [
        "paper-case1",
        "paper-case3",
        "obstacle-pipe",
        "obstacle-moving-ball",
    ] {
        assert!(out.contains(name), "{out}");
    }
}

#[test]
fn show_output_runs_back_and_writes_every_output() {
    let dir = scratch("roundtrip");
    let o = aiauv(&["show", "paper-case1"]);
    assert!(o.status.success());
    let file = dir.join("case1.toml");
    std::fs::write(&file, &o.stdout).unwrap();
    let out = dir.join("out");
    let o = aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let mut expected = vec!["t".to_string()];
    for p in ["q", "qdot", "u", "w"] {
        expected.extend((1..=8).map(|i| format!("{p}{i}")));
    }
    expected.extend((1..=16).map(|i| format!("xi{i}")));
    for c in expected.iter().map(String::as_str).chain([
        "clearance_1_5",
        "clearance_5_9",
        "clearance_min",
        "hji1",
        "hji2",
    ]) {
        assert!(header.contains(&c), "missing column {c}");
    }
    assert_eq!(csv.lines().count(), 3002);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    for k in [
        "final_error_norm",
        "settle_time_1e-2",
        "settle_time_1e-3",
        "min_clearance",
        "min_clearance_pair",
        "min_clearance_time",
        "max_abs_q",
        "hji1_min",
        "hji2_max",
        "hji_held",
        "control_effort",
        "xi_initial",
        "xi_search_distance",
        "solver",
        "timing",
        "units",
        "notes",
    ] {
        assert!(summary.get(k).is_some(), "summary lacks {k}");
    }
    assert_eq!(summary["units"]["final_error_norm"], "rad");
    assert!(summary["timing"]["wall_time_s"].as_f64().unwrap() > 0.0);
    assert_eq!(summary["hji_held"], serde_json::Value::Bool(true));
    for ext in ["png", "svg"] {
        let f = out.join("figures").join(format!("case.{ext}"));
        assert!(
            std::fs::metadata(&f).unwrap().len() > 10_000,
            "{} too small",
            f.display()
        );
    }
    // Nothing half-written is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with(".partial"))
        .collect();
    assert!(leftovers.is_empty());
}

fn run_modified(name: &str, from: &str, to: &str) -> Output {
    let dir = scratch(name);
    let text = String::from_utf8(aiauv(&["show", "paper-case1"]).stdout).unwrap();
    assert!(text.contains(from), "fixture lacks {from:?}");
    let file = dir.join("bad.toml");
    std::fs::write(&file, text.replacen(from, to, 1)).unwrap();
    aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
    ])
}

#[test]
fn bad_scenarios_fail_with_a_named_field_and_no_panic() {
    for (name, from, to, needle) in [
        ("gamma", "gamma = 1.2", "gamma = 1.1", "controller.gamma"),
        ("typo", "gamma = 1.2", "gama = 1.2", "gama"),
        (
            "length",
            "q_initial = [",
            "q_initial = [0.1, ",
            "goal.q_initial",
        ),
        // Four yaw joints at 90°: link 9 lands on link 1.
        (
            "collision",
            "q_initial = [0.7853981633974483, 0.5235987755982989, 1.5707963267948966, 0.5235987755982989, 1.5707963267948966, 0.5235987755982989, 0.7853981633974483, 0.5235987755982989]",
            "q_initial = [1.5707963267948966, 0.0, 1.5707963267948966, 0.0, 1.5707963267948966, 0.0, 1.5707963267948966, 0.0]",
            "collision",
        ),
    ] {
        let o = run_modified(name, from, to);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{name}: {e}");
        assert!(e.contains(needle) && e.starts_with("error:"), "{name}: {e}");
        assert!(!e.contains("panicked"), "{name}: {e}");
    }
}

/// A method name that is none of `compare`'s is refused before anything runs, by flag, with
/// every method's name (from the one list the tables use).
#[test]
fn an_unknown_method_is_refused_with_every_method_named() {
    let out = scratch("unknown-method");
    for args in [
        vec!["compare", "--methods", "mpc,potential", "--scenes", "1"],
        vec!["scene", "--method", "robust-thruster"],
    ] {
        let mut args = args;
        let dir = out.join("c");
        if args[0] == "compare" {
            args.extend(["--out", dir.to_str().unwrap()]);
        }
        let o = aiauv(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains(&format!("for '{}", args[1])), "{args:?}: {e}");
        for m in aiauv_study::compare::AvoidMethod::ALL {
            assert!(
                e.contains(m.name()),
                "{args:?} does not name {}: {e}",
                m.name()
            );
        }
        assert!(!dir.exists(), "{args:?} wrote {}", dir.display());
    }
}

#[test]
fn unknown_scenario_lists_the_builtins() {
    let o = aiauv(&["run", "no-such-case"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("paper-case1"));
    // A directory is there but cannot be read as a scenario: an input error (4), said so.
    let d = scratch("a-directory");
    for cmd in ["validate", "show"] {
        let o = aiauv(&[cmd, d.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(4), "{cmd}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("is a directory, not a scenario file") && e.contains("paper-case1"),
            "{e}"
        );
    }
}

#[test]
fn a_run_that_stops_early_keeps_its_output_and_exits_1() {
    let dir = scratch("early");
    let text = String::from_utf8(aiauv(&["show", "paper-case1"]).stdout).unwrap();
    // ξ_q̇ of joint 3 = +10: outside the region Ω, links 1 and 9 collide at t ≈ 0.375 s.
    let text = text.replacen(
        "-10.0, 0.0, -10.0, 0.0, -10.0",
        "-10.0, 0.0, 10.0, 0.0, -10.0",
        1,
    );
    let text = text.replacen("search_from", "initial", 1);
    let file = dir.join("early.toml");
    std::fs::write(&file, text).unwrap();
    let out = dir.join("out");
    let o = aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("links 1 and 9 collided"),
        "{}",
        stderr(&o)
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert!(csv.lines().count() > 30);
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"status\": \"stopped\""));
}

#[test]
fn reproduce_writes_the_claims_and_every_case() {
    let dir = scratch("reproduce");
    let o = aiauv(&["reproduce", "--out", dir.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(dir.join("claims.md")).unwrap();
    assert!(md.contains("case3-attenuation") && md.contains("claims hold"));
    let claims: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("claims.json")).unwrap()).unwrap();
    assert_eq!(claims.as_array().unwrap().len(), 22);
    assert!(md.contains("| barriers-avoid |"));
    for case in [
        "paper-case1",
        "paper-case1-plant",
        "paper-case2",
        "paper-case3",
    ] {
        assert!(
            dir.join(case).join("figures").join("case.png").is_file(),
            "{case}"
        );
    }
    let csv = std::fs::read_to_string(dir.join("paper-case2").join("trajectory.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for c in ["tau1", "tau8", "base_x", "quat_w", "roll", "pitch", "yaw"] {
        assert!(header.split(',').any(|h| h == c), "missing {c}");
    }
}

#[test]
fn compare_writes_its_table_and_figure() {
    let d = scratch("compare");
    let o = aiauv(&[
        "compare",
        "--scenes",
        "2",
        "--seed",
        "3",
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(d.join("table.md")).unwrap();
    for m in [
        "| baseline |",
        "| paper |",
        "| filter |",
        "| filter-baseline |",
        "| filter-thrusters |",
        "| robust |",
        "| robust-thrusters |",
        "| robust-observer-thrusters |",
        "| potential-field |",
        "| mpc |",
    ] {
        assert!(md.contains(m), "{md}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("table.json")).unwrap()).unwrap();
    // Two scenes, ten methods (every one but the predicted search).
    assert_eq!(json["runs"].as_array().unwrap().len(), 20);
    assert!(md.contains("| method | scenes | safe |"), "{md}");
    // Safe means it ran to the end, with no contact, no joint past its barrier, the margin
    // kept, no command clipped; every other run names why.
    for r in json["runs"].as_array().unwrap() {
        let flag = |k: &str| r[k].as_bool().unwrap();
        let all = r["status"] == "completed"
            && flag("collision_free")
            && flag("joints_within")
            && flag("kept_margin")
            && !flag("saturated");
        assert_eq!(flag("safe"), all, "{r}");
        assert_eq!(r["failure"].is_null(), all, "{r}");
    }
    let csv = std::fs::read_to_string(d.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 20);
    assert!(std::fs::metadata(d.join("clearances.png")).unwrap().len() > 1000);
    // The benchmark page: the tables, the figure inlined, and every method's worst run with its
    // report, its scenario and the command that replays it.
    let page = std::fs::read_to_string(d.join("benchmark.html")).unwrap();
    assert!(page.contains("<th>safe</th>"), "no safety table");
    assert!(
        page.contains("src=\"data:image/png;base64,iVBOR"),
        "no inlined PNG"
    );
    for r in json["runs"].as_array().unwrap() {
        let m = r["method"].as_str().unwrap();
        assert!(
            page.contains(&format!("href=\"worst/{m}/report.html\"")),
            "{m}"
        );
        assert!(d.join("worst").join(m).join("report.html").is_file(), "{m}");
    }
    // The worst run of robust-thrusters, replayed from its scene.toml, comes as near as it did
    // in the comparison (the summary prints 12 significant digits).
    let runs = json["runs"].as_array().unwrap();
    let worst = runs
        .iter()
        .filter(|r| r["method"] == "robust-thrusters")
        .min_by(|a, b| {
            let c = |r: &serde_json::Value| r["min_clearance"].as_f64().unwrap();
            c(a).total_cmp(&c(b))
        })
        .unwrap();
    let scene = d.join("worst/robust-thrusters/scene.toml");
    let again = d.join("again");
    let o = aiauv(&[
        "run",
        scene.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
        "--no-figures",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sm: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(again.join("summary.json")).unwrap())
            .unwrap();
    let closest = sm["obstacles"]
        .as_object()
        .unwrap()
        .values()
        .map(|o| o["min_clearance"].as_f64().unwrap())
        .fold(sm["min_clearance"].as_f64().unwrap(), f64::min);
    let want = worst["min_clearance"].as_f64().unwrap();
    assert!(
        (closest - want).abs() <= 1e-11 * want.abs(),
        "{closest} against {want}"
    );
    assert!(
        page.contains(&format!(
            "<td>robust-thrusters</td><td class=\"num\">{}</td>",
            worst["scene"]
        )),
        "the page names another scene"
    );
}

#[test]
fn scene_prints_a_runnable_scene_of_the_comparison() {
    let o = aiauv(&["scene", "--seed", "2", "--index", "3", "--method", "filter"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    let s = aiauv_sim::Scenario::from_toml(&text).unwrap();
    assert!(s.filter.is_some() && !s.obstacles.is_empty());
    let bad = aiauv(&["scene", "--method", "magic"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(
        stderr(&bad).contains("robust-thrusters"),
        "{}",
        stderr(&bad)
    );
}

/// A scene of a family, with the robust method's filter as `compare` runs it (the same flags and
/// defaults); an unknown family is refused naming the families.
#[test]
fn scene_prints_a_scene_of_a_family_with_compares_filter() {
    let args = [
        "scene", "--family", "clutter", "--seed", "3", "--index", "2",
    ];
    let o = aiauv(&[&args[..], &["--method", "robust-thrusters"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = aiauv_sim::Scenario::from_toml(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert!(
        s.name.contains("clutter") && s.obstacles.len() >= 5,
        "{}",
        s.name
    );
    let f = s.filter.unwrap();
    assert!(f.thrusters && f.braking == Some(0.5));
    assert_eq!(f.uncertainty.inertia, [1.5, 2.5]);
    let o = aiauv(&[&args[..], &["--method", "robust", "--inertia-range", "1,3"]].concat());
    let s = aiauv_sim::Scenario::from_toml(&String::from_utf8_lossy(&o.stdout)).unwrap();
    assert_eq!(s.filter.unwrap().uncertainty.inertia, [1.0, 3.0]);
    let bad = aiauv(&["compare", "--family", "warm"]);
    assert_eq!(bad.status.code(), Some(2));
    let e = stderr(&bad);
    assert!(
        e.contains("warm") && e.contains("squeeze") && e.contains("accelerating"),
        "{e}"
    );
}

/// A reader that closes the pipe early ends the program quietly.
#[test]
fn a_closed_pipe_ends_quietly() {
    use std::io::Read as _;
    let mut child = Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args([
            "export",
            "dynamics-samples",
            "paper-case2",
            "--count",
            "2000",
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Read one byte, then close the pipe while the program is still writing (its output is
    // far beyond a pipe buffer).
    let mut pipe = child.stdout.take().unwrap();
    let mut one = [0u8; 1];
    pipe.read_exact(&mut one).unwrap();
    drop(pipe);
    let o = child.wait_with_output().unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!stderr(&o).contains("panicked"), "{}", stderr(&o));
}

/// A ξ(0) search that finds nothing exits 3 (an invalid scenario is 2).
#[test]
fn a_failed_search_exits_3() {
    let mut s = hopeless_search();
    s.xi.search_max_evaluations = 1;
    let d = scratch("search3");
    let file = d.join("s.toml");
    std::fs::write(&file, s.to_toml()).unwrap();
    let o = aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(stderr(&o).contains("no admissible point"), "{}", stderr(&o));
}

/// A ball scene whose predicted-run search cannot succeed.
fn hopeless_search() -> aiauv_sim::Scenario {
    let mut s = aiauv_sim::Scenario::paper_case1();
    s.barriers.link_shape = aiauv_sim::LinkShapeSpec::Capsule;
    s.obstacles = vec![aiauv_sim::ObstacleSpec {
        name: "ball".into(),
        shape: aiauv_sim::ShapeSpec::Sphere {
            centre: [0.32, 1.0, 0.0],
            radius: 0.08,
        },
        motion: aiauv_sim::MotionSpec::Static,
        weight: 1.0,
    }];
    s.xi.predict_horizon = Some(5.0);
    s
}

#[test]
fn a_failed_search_says_what_was_closest_and_writes_its_best_attempt_marked() {
    let mut s = hopeless_search();
    s.xi.search_max_evaluations = 3;
    let d = scratch("attempt");
    let file = d.join("s.toml");
    std::fs::write(&file, s.to_toml()).unwrap();
    let out = d.join("out");
    let o = aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("the closest attempt") && e.contains("misses"),
        "{e}"
    );
    let sm: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sm["status"], "search-failed");
    assert!(sm["error"].as_str().unwrap().starts_with("not a result"));
    assert!(out.join("trajectory.csv").exists());
}

#[test]
fn the_search_keeps_to_its_time_budget() {
    // Without a time budget this search spends its 100000 evaluations (minutes); with 0.5 s it
    // stops within seconds (the prediction under way is finished, then the best attempt is
    // run: 5 s of a double integrator).
    let mut s = hopeless_search();
    s.xi.search_max_evaluations = 100_000;
    s.xi.search_max_seconds = 0.5;
    let d = scratch("budget");
    let file = d.join("s.toml");
    std::fs::write(&file, s.to_toml()).unwrap();
    let start = std::time::Instant::now();
    let o = aiauv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        d.join("out").to_str().unwrap(),
    ]);
    let took = start.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("xi.search_max_seconds = 0.5 s, ran out"),
        "{}",
        stderr(&o)
    );
    // Measured 4.3 s in a debug build.
    assert!(took < 20.0, "took {took} s");
}

#[test]
fn ctrl_c_stops_a_run_and_keeps_what_it_computed() {
    let s = aiauv_sim::Scenario::paper_case1();
    let mut text = s.to_toml();
    // Long enough not to end within the test; one sample a second keeps the 1e5 samples within the
    // output and memory limits.
    text = text
        .replace("t_end = 30.0", "t_end = 100000.0")
        .replace("dt_out = 0.01", "dt_out = 1.0");
    assert!(text.contains("t_end = 100000.0") && text.contains("dt_out = 1.0"));
    let d = scratch("ctrlc");
    let file = d.join("s.toml");
    std::fs::write(&file, text).unwrap();
    let out = d.join("out");
    let child = Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args([
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(1500));
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(stderr(&o).contains("interrupted at t = "), "{}", stderr(&o));
    let sm: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(sm["status"], "stopped");
    assert!(sm["error"].as_str().unwrap().starts_with("interrupted"));
    let rows = std::fs::read_to_string(out.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows as u64, sm["samples"].as_u64().unwrap());
    assert!(rows > 10, "{rows} samples");
}

#[test]
fn the_output_directory_is_checked_before_the_run_and_never_mixed() {
    let d = scratch("outdir");
    let out = d.join("out");
    let o = aiauv(&[
        "run",
        "paper-case1",
        "--out",
        out.to_str().unwrap(),
        "--no-figures",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // A rerun of the same scenario replaces it whole: a stale figure does not survive.
    std::fs::create_dir_all(out.join("figures")).unwrap();
    std::fs::write(out.join("figures/case.png"), "stale").unwrap();
    let o = aiauv(&[
        "run",
        "paper-case1",
        "--out",
        out.to_str().unwrap(),
        "--no-figures",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("figures/case.png").exists());
    // Another scenario's output is refused at once (before the 30 s search of obstacle-pipe),
    // then replaced whole with --force.
    let start = std::time::Instant::now();
    let o = aiauv(&["run", "obstacle-pipe", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("holds the output of `run paper-case1`"),
        "{}",
        stderr(&o)
    );
    assert!(start.elapsed().as_secs_f64() < 5.0);
    let o = aiauv(&[
        "run",
        "paper-case2",
        "--out",
        out.to_str().unwrap(),
        "--no-figures",
        "--force",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let sm = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(sm.contains("\"paper-case2\""));
    // A file in the way, and an unwritable place, are refused before the run.
    std::fs::write(d.join("file"), "x").unwrap();
    let o = aiauv(&[
        "run",
        "paper-case1",
        "--out",
        d.join("file").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a file"), "{}", stderr(&o));
    let o = aiauv(&["run", "paper-case1", "--out", "/proc/aiauv-out"]);
    assert_ne!(o.status.code(), Some(0), "{}", stderr(&o));
    // No temporaries anywhere.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
}

#[test]
fn a_failed_write_leaves_no_temporary() {
    let d = scratch("failedwrite");
    std::fs::create_dir_all(d.join("urdf")).unwrap();
    let o = aiauv(&[
        "export",
        "urdf",
        "paper-case2",
        "--out",
        d.join("urdf").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(4), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a directory"), "{}", stderr(&o));
    let count = |p: &std::path::Path| std::fs::read_dir(p).unwrap().count();
    assert_eq!(count(&d), 1);
    assert_eq!(count(&d.join("urdf")), 0);
}

#[test]
fn validate_reports_every_problem_with_its_line_and_runs_nothing() {
    let text = aiauv_sim::Scenario::paper_case2()
        .to_toml()
        .replace("gamma = 1.2", "gamma = 1.0\ngama = 3.0")
        .replace("t_end = 30.0", "t_end = \"long\"")
        .replace("rtol = 0.000000001", "rtol = -1.0");
    let line = |needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    let d = scratch("validate");
    let file = d.join("bad.toml");
    std::fs::write(&file, &text).unwrap();
    let o = aiauv(&["validate", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    for (needle, field) in [
        ("gamma = 1.0", "controller.gamma"),
        ("gama", "controller.gama"),
        ("t_end", "simulation.t_end"),
        ("rtol", "simulation.rtol"),
    ] {
        let at = format!("bad.toml:{}:", line(needle));
        assert!(
            e.lines().any(|l| l.contains(&at) && l.contains(field)),
            "{field} at {at}: {e}"
        );
    }
    assert!(e.contains("4 problem(s); nothing was run"), "{e}");
    let o = aiauv(&["validate", "paper-case2"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// An output directory holds one complete run: its summary, as many rows as it says, its
/// figures and its marker, and no temporary file.
fn assert_complete(out: &std::path::Path) {
    let sm: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().count() as u64 - 1,
        sm["samples"].as_u64().unwrap()
    );
    assert!(csv.ends_with('\n'));
    for f in ["figures/case.png", "figures/case.svg", ".aiauv-output.json"] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    for dir in [out.to_path_buf(), out.join("figures")] {
        for e in std::fs::read_dir(dir).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(!name.contains("partial"), "temporary {name} left");
        }
    }
}

#[test]
fn a_run_killed_at_any_moment_leaves_the_earlier_output_or_the_new_one_whole() {
    let d = scratch("sigkill");
    let out = d.join("out");
    let args = ["run", "paper-case1", "--out", out.to_str().unwrap()];
    let o = aiauv(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_complete(&out);
    let started = std::time::Instant::now();
    let o = aiauv(&args);
    assert!(o.status.success());
    let full = started.elapsed().as_millis() as u64;
    // Kill moments spread over a whole run (a fixed sequence, so a failure can be replayed).
    let mut x = 0x9e37_79b9_7f4a_7c15_u64;
    for _ in 0..12 {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let delay = x % (full + full / 4);
        let mut child = Command::new(env!("CARGO_BIN_EXE_aiauv"))
            .args(args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay));
        let _ = child.kill();
        let _ = child.wait();
        if out.exists() {
            assert_complete(&out);
        } else {
            // Killed between moving the earlier output aside and its own into place: the
            // earlier one is whole beside it, and the next run puts it back.
            let aside = std::fs::read_dir(&d).unwrap().find_map(|e| {
                let p = e.unwrap().path();
                p.file_name()?
                    .to_str()?
                    .starts_with(".out.replaced-")
                    .then_some(p)
            });
            assert_complete(&aside.expect("the earlier output is kept"));
        }
    }
    // The next run clears what the killed ones left beside it.
    let o = aiauv(&args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_complete(&out);
    let left: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(left, ["out"]);
}

/// `run --columns state`: the state columns alone in `trajectory.csv`, the summary saying so
/// and printing "not recorded" for what it did not record; a wrong value names the choices.
#[test]
fn run_with_the_state_columns_writes_the_state_and_says_what_it_left_out() {
    let dir = scratch("state-columns");
    let out = dir.join("out");
    let o = aiauv(&[
        "run",
        "paper-case2",
        "--columns",
        "state",
        "--no-figures",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let printed = String::from_utf8_lossy(&o.stdout);
    assert!(
        printed.contains("min clearance   not recorded (columns = state)"),
        "{printed}"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header[..3], ["t", "q1", "q2"]);
    assert!(header.contains(&"xi16") && header.contains(&"yaw") && header.contains(&"tip_z"));
    assert!(
        !header
            .iter()
            .any(|c| c.starts_with("u1") || c.starts_with("hji"))
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("\"columns\": \"state\""), "{summary}");
    assert!(out.join("report.html").exists());
    let o = aiauv(&[
        "run",
        "paper-case1",
        "--columns",
        "some",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("all, state"), "{}", stderr(&o));
}
