//! Monte Carlo sweeps: rows that depend on nothing but the study (threads, order, shards),
//! resumption, failing runs as rows, and every bad study refused before anything runs.

use aiauv_sim::{PerJoint, ShapeSpec};
use aiauv_study::sweep::{
    Cell, Options, Row, Shard, Study, StudyProblem, SweepError, load_base, merge, run_sweep,
};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// 4 s at looser tolerances: short enough for many runs, long enough to move.
const SHORT: &str = r#""simulation.t_end" = 4.0
"simulation.rtol" = 1e-7
"simulation.atol" = 1e-7
"#;

/// A study of `body`, its `[set]` (added if missing) made [`SHORT`].
fn study(body: &str) -> Result<Study, SweepError> {
    let text = match body.find("[set]\n") {
        Some(i) => format!("{}{SHORT}{}", &body[..i + 6], &body[i + 6..]),
        None => format!("{body}\n[set]\n{SHORT}"),
    };
    Study::from_text(&text, "test", |name| load_base(name, Path::new(".")))
}

/// Uniform, normal, log-uniform, choice and a two-value grid: 2 × 9 = 18 runs.
fn mixed() -> Study {
    study(
        r#"
name = "mixed"
base = "paper-case2"
samples = 9
seed = 11
[[param]]
path = "plant.inertia_estimate"
uniform = [0.3, 1.7]
[[param]]
path = "plant.drag_estimate"
normal = { mean = 0.7, std = 0.2, low = 0.3, high = 1.2 }
[[param]]
path = "vehicle.hydro.cdc"
log-uniform = [0.5, 2.0]
[[param]]
path = "barriers.link_shape"
choice = ["sphere", "capsule"]
[[param]]
path = "weights.beta_c"
grid = [0.01, 0.03]
"#,
    )
    .unwrap()
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aiauv-sweep-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn identity(rows: &[Row]) -> Vec<Vec<Cell>> {
    rows.iter().map(|r| r.identity().to_vec()).collect()
}

/// `runs.csv` without its last column (the wall time).
fn csv_without_wall(dir: &Path) -> String {
    std::fs::read_to_string(dir.join("runs.csv"))
        .unwrap()
        .lines()
        .map(|l| &l[..l.rfind(',').unwrap()])
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn rows_do_not_depend_on_threads_order_or_shards() {
    let s = mixed();
    assert_eq!(s.runs(), 18);
    let one = scratch("threads1");
    let a = pool(1)
        .install(|| run_sweep(&s, &one, &Options::default()))
        .unwrap();
    let two = scratch("threads2");
    let b = pool(2)
        .install(|| run_sweep(&s, &two, &Options::default()))
        .unwrap();
    assert_eq!(a.rows.len(), 18);
    assert_eq!(identity(&a.rows), identity(&b.rows));
    assert_eq!(csv_without_wall(&one), csv_without_wall(&two));
    let agg = std::fs::read(one.join("aggregate.json")).unwrap();
    assert_eq!(agg, std::fs::read(two.join("aggregate.json")).unwrap());
    // A grid parameter is reported per value, not as stretches of one value each; a drawn one
    // as stretches.
    let report = a.aggregate.as_ref().unwrap();
    let grid = report
        .params
        .iter()
        .find(|p| p.path == "weights.beta_c")
        .unwrap();
    assert!(grid.converged.is_empty() && grid.hji_held.is_empty());
    assert_eq!(grid.values.len(), 2);
    let drawn = &report.params[0];
    assert_eq!(drawn.path, "plant.inertia_estimate");
    assert!(!drawn.converged.is_empty());
    let md = report.markdown();
    assert!(!md.contains("[0.0100, 0.0100]"), "{md}");
    assert!(!md.contains(" (1 runs)"), "{md}");
    // The runs differ: the sampled values do, and so do their outcomes.
    let j = a.layout.index("plant.inertia_estimate").unwrap();
    let f = a.layout.index("final_error").unwrap();
    assert!(a.rows.windows(2).all(|w| w[0].0[j] != w[1].0[j]));
    assert!(a.rows.windows(2).any(|w| w[0].0[f] != w[1].0[f]));
    for n in [1u64, 3, 7] {
        let dir = scratch(&format!("shards{n}"));
        // Shards in reverse order, on pools of different sizes.
        for i in (0..n).rev() {
            let opts = Options {
                shard: Some(Shard { index: i, count: n }),
                ..Options::default()
            };
            let f = pool(1 + (i as usize % 2))
                .install(|| run_sweep(&s, &dir, &opts))
                .unwrap();
            assert!(f.aggregate.is_none());
            assert!(f.rows.iter().all(|r| r.run() % n == i));
            assert!(dir.join(format!("shard-{i}-of-{n}.parquet")).is_file());
        }
        let m = merge(&dir).unwrap();
        assert_eq!(identity(&m.rows), identity(&a.rows), "{n} shards");
        assert_eq!(csv_without_wall(&dir), csv_without_wall(&one), "{n} shards");
        assert_eq!(
            std::fs::read(dir.join("aggregate.json")).unwrap(),
            agg,
            "{n} shards"
        );
        assert_eq!(
            std::fs::read(dir.join("aggregate.md")).unwrap(),
            std::fs::read(one.join("aggregate.md")).unwrap()
        );
    }
    // The Parquet table reads back to the same rows, wall times included.
    let t = aiauv_study::sweep::read_table(&one.join("runs.parquet")).unwrap();
    assert_eq!(t.rows, a.rows);
}

#[test]
fn every_path_kind_reaches_its_field() {
    let s = study(
        r#"
name = "paths"
base = "obstacle-pipe"
samples = 3
seed = 5
[set]
"xi.predict_horizon" = 2.0
[[param]]
path = "goal.q_desired[3]"
uniform = [0.1, 0.2]
[[param]]
path = "obstacles[0].shape.radius"
uniform = [0.03, 0.05]
[[param]]
path = "weights.beta_c[2]"
grid = [0.02]
[[param]]
path = "simulation.max_steps"
choice = [200000, 300000]
[[param]]
path = "filter.clearance"
grid = [0.03]
"#,
    )
    .unwrap();
    for r in 0..3 {
        let x = s.sample(r).unwrap();
        let v = |k: usize| x.values[k].as_float().unwrap();
        assert_eq!(x.scenario.goal.q_desired[3], v(0));
        let ShapeSpec::Capsule { radius, .. } = x.scenario.obstacles[0].shape else {
            panic!("the pipe is a capsule")
        };
        assert_eq!(radius, v(1));
        // A scalar per-joint value indexed is spread over the joints first.
        let PerJoint::Vector(b) = &x.scenario.weights.beta_c else {
            panic!("beta_c became per joint")
        };
        assert_eq!(b.len(), 8);
        assert_eq!(b[2], 0.02);
        assert_eq!(b[0], aiauv_control::fixtures::BETA_C);
        let m = x.values[3].as_integer().unwrap();
        assert_eq!(x.scenario.simulation.max_steps as i64, m);
        // An optional section comes into being with its defaults.
        let f = x.scenario.filter.as_ref().unwrap();
        assert_eq!(f.clearance, 0.03);
        assert_eq!(f.alpha, aiauv_sim::FilterSpec::default().alpha);
    }
    // Same run, same values; another run, other values.
    assert_eq!(s.sample(1).unwrap(), s.sample(1).unwrap());
    assert_ne!(s.sample(1).unwrap().values, s.sample(2).unwrap().values);
}

fn problems(e: SweepError) -> Vec<StudyProblem> {
    match e {
        SweepError::Invalid(p) => p,
        other => panic!("expected Invalid, got {other}"),
    }
}

fn refused(body: &str) -> String {
    let full = format!("name = \"bad\"\nbase = \"paper-case2\"\nsamples = 40\nseed = 1\n{body}");
    let e = study(&full).and_then(|s| s.samples(|_| true).map(|_| ()));
    let p = problems(e.unwrap_err());
    assert!(!p.is_empty());
    p.iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn bad_studies_are_refused_before_anything_runs() {
    let m = refused("[[param]]\npath = \"plant.inertia_estimat\"\nuniform = [0.3, 1.7]");
    assert!(
        m.contains("plant.inertia_estimat") && m.contains("unknown field"),
        "{m}"
    );
    assert!(m.contains("inertia_estimate"), "names what is valid: {m}");
    let m = refused("[[param]]\npath = \"goal.q_desired[9]\"\nuniform = [0.1, 0.2]");
    assert!(
        m.contains("index 9 is out of range: goal.q_desired has 8 elements"),
        "{m}"
    );
    let m = refused("[[param]]\npath = \"plant.inertia_estimate\"\nuniform = [-0.5, 1.0]");
    assert!(
        m.contains("param plant.inertia_estimate") && m.contains("at -0.5"),
        "{m}"
    );
    let m = refused("[[param]]\npath = \"weights.beta_c\"\nlog-uniform = [0.0, 1.0]");
    assert!(m.contains("0 < low"), "{m}");
    let m = refused("[[param]]\npath = \"plant.inertia_estimate\"\nuniform = [1.0, 0.5]");
    assert!(m.contains("low < high"), "{m}");
    let m = refused(
        "[[param]]\npath = \"plant.inertia_estimate\"\nuniform = [0.5, 1.0]\nchoice = [1.0]",
    );
    assert!(m.contains("more than one distribution"), "{m}");
    let m = refused("[[param]]\npath = \"xi.search_max_evaluations\"\nuniform = [10, 20]");
    assert!(m.contains("integer field"), "{m}");
    let m = refused("[[param]]\npath = \"barriers.link_shape\"\nchoice = [\"sphere\", \"cube\"]");
    assert!(m.contains("at \"cube\"") && m.contains("sphere"), "{m}");
    let m = refused("[set]\n\"controller.gamma_\" = 2.0");
    assert!(m.contains("gamma_"), "{m}");
    let m = refused("[[param]]\npath = \"plant..x\"\nuniform = [0.1, 0.2]");
    assert!(m.contains("not a field path"), "{m}");
    let m = refused("[report]\noutcome = \"colour\"");
    assert!(
        m.contains("report.outcome") && m.contains("settle_time_1e-2"),
        "{m}"
    );
    // Unbounded normal: the bounds are fine at no point, but some draws are negative. The
    // failing runs are named, with their values.
    let m = refused(
        "[[param]]\npath = \"plant.inertia_estimate\"\nnormal = { mean = 0.15, std = 0.2 }",
    );
    assert!(
        m.contains("run ") && m.contains("plant.inertia_estimate = -"),
        "{m}"
    );
    // Nothing ran, nothing was written.
    let s = study(
        "name = \"n\"\nbase = \"paper-case2\"\nsamples = 40\nseed = 1\n[[param]]\npath = \"plant.inertia_estimate\"\nnormal = { mean = 0.15, std = 0.2 }",
    )
    .unwrap();
    let dir = scratch("refused");
    assert!(matches!(
        run_sweep(&s, &dir, &Options::default()),
        Err(SweepError::Invalid(_))
    ));
    assert!(!dir.exists());
    // A study file that is not TOML, and an unknown key, name the file and the line.
    let e = Study::from_text("name = ", "f.toml", |n| load_base(n, Path::new("."))).unwrap_err();
    assert!(e.to_string().contains("f.toml"), "{e}");
    let e = Study::from_text(
        "name = \"x\"\nbase = \"paper-case2\"\nseed = 1\nsample = 3",
        "f.toml",
        |n| load_base(n, Path::new(".")),
    )
    .unwrap_err();
    assert!(e.to_string().contains("unknown field `sample`"), "{e}");
    let e = Study::from_text("name = \"x\"\nbase = \"nope\"\nseed = 1", "f.toml", |n| {
        load_base(n, Path::new("."))
    })
    .unwrap_err();
    assert!(
        e.to_string().contains("paper-case2"),
        "lists the built-ins: {e}"
    );
    for bad in ["3", "3/3", "-1/2", "a/b", "1/0"] {
        assert!(
            matches!(bad.parse::<Shard>(), Err(SweepError::Shard { .. })),
            "{bad}"
        );
    }
}

#[test]
fn a_failing_run_is_a_row_with_its_reason() {
    let s = study(
        r#"
name = "failing"
base = "paper-case2"
seed = 3
[[param]]
path = "simulation.max_steps"
grid = [20, 1000000]
"#,
    )
    .unwrap();
    let dir = scratch("failing");
    let f = run_sweep(&s, &dir, &Options::default()).unwrap();
    let col = |n: &str| f.layout.index(n).unwrap();
    let (st, stop, reason) = (col("status"), col("stop"), col("reason"));
    assert_eq!(f.rows[0].0[st].text(), Some("stopped"));
    assert_eq!(f.rows[0].0[stop].text(), Some("max-steps"));
    assert!(
        f.rows[0].0[reason]
            .text()
            .unwrap()
            .contains("max_steps = 20")
    );
    assert_eq!(f.rows[0].0[col("converged")].flag(), Some(false));
    assert_eq!(f.rows[1].0[st].text(), Some("completed"));
    assert_eq!(f.rows[1].0[reason].text(), None);
    let agg = f.aggregate.unwrap();
    assert_eq!(agg.rates.completed, 0.5);
    assert_eq!(agg.stops.get("max-steps"), Some(&1));
}

#[test]
fn an_interrupted_sweep_resumes_to_the_same_rows() {
    let s = mixed();
    let whole = scratch("whole");
    let a = run_sweep(&s, &whole, &Options::default()).unwrap();
    let dir = scratch("interrupted");
    let stop = AtomicBool::new(false);
    let tick = |done: usize, _total: usize| {
        if done >= 5 {
            stop.store(true, Ordering::Relaxed);
        }
    };
    let opts = Options {
        cancel: Some(&stop),
        progress: Some(&tick),
        ..Options::default()
    };
    let e = pool(2).install(|| run_sweep(&s, &dir, &opts)).unwrap_err();
    let SweepError::Interrupted { done, total } = e else {
        panic!("expected Interrupted, got {e}")
    };
    assert!((5..18).contains(&done) && total == 18, "{done}/{total}");
    assert!(!dir.join("runs.csv").exists());
    // Without --resume the unfinished sweep is refused, with its count.
    let e = run_sweep(&s, &dir, &Options::default()).unwrap_err();
    assert!(
        matches!(e, SweepError::Unfinished { done: d, .. } if d == done),
        "{e}"
    );
    // A line cut short by the interruption is dropped.
    let journal = dir.join(".journal-all.jsonl");
    let mut text = std::fs::read(&journal).unwrap();
    text.extend_from_slice(b"{\"0\":[{\"U\":1");
    std::fs::write(&journal, text).unwrap();
    // Another study's sweep in the same directory is refused.
    let other = study(
        "name = \"o\"\nbase = \"paper-case2\"\nseed = 1\n[[param]]\npath = \"plant.inertia_estimate\"\ngrid = [0.5]",
    )
    .unwrap();
    let e = run_sweep(
        &other,
        &dir,
        &Options {
            resume: true,
            ..Options::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, SweepError::Mismatch { .. }), "{e}");
    let b = run_sweep(
        &s,
        &dir,
        &Options {
            resume: true,
            ..Options::default()
        },
    )
    .unwrap();
    assert_eq!(b.resumed, done);
    assert_eq!(identity(&b.rows), identity(&a.rows));
    assert!(!journal.exists());
    assert_eq!(csv_without_wall(&dir), csv_without_wall(&whole));
}

#[test]
fn merge_refuses_missing_and_foreign_shards() {
    let s = study(
        "name = \"m\"\nbase = \"paper-case2\"\nsamples = 3\nseed = 2\n[[param]]\npath = \"plant.inertia_estimate\"\nuniform = [0.4, 1.2]",
    )
    .unwrap();
    let dir = scratch("merge");
    let e = merge(&scratch("empty-merge")).unwrap_err();
    assert!(matches!(e, SweepError::Io { .. }), "{e}");
    std::fs::create_dir_all(&dir).unwrap();
    let e = merge(&dir).unwrap_err();
    assert!(e.to_string().contains("no shard-i-of-N.parquet"), "{e}");
    for i in [0, 2] {
        let opts = Options {
            shard: Some(Shard { index: i, count: 3 }),
            ..Options::default()
        };
        run_sweep(&s, &dir, &opts).unwrap();
    }
    let e = merge(&dir).unwrap_err();
    assert!(e.to_string().contains("shard(s) 1 of 3 missing"), "{e}");
    // Shard 1 of another study (another seed).
    let other = study(
        "name = \"m\"\nbase = \"paper-case2\"\nsamples = 3\nseed = 9\n[[param]]\npath = \"plant.inertia_estimate\"\nuniform = [0.4, 1.2]",
    )
    .unwrap();
    let elsewhere = scratch("merge-other");
    let opts = Options {
        shard: Some(Shard { index: 1, count: 3 }),
        ..Options::default()
    };
    run_sweep(&other, &elsewhere, &opts).unwrap();
    std::fs::copy(
        elsewhere.join("shard-1-of-3.parquet"),
        dir.join("shard-1-of-3.parquet"),
    )
    .unwrap();
    let e = merge(&dir).unwrap_err();
    assert!(e.to_string().contains("from another study"), "{e}");
    run_sweep(&s, &dir, &opts).unwrap();
    // A shard of another sharding in the directory.
    std::fs::write(dir.join("shard-0-of-2.parquet"), b"x").unwrap();
    let e = merge(&dir).unwrap_err();
    assert!(e.to_string().contains("different counts"), "{e}");
    std::fs::remove_file(dir.join("shard-0-of-2.parquet")).unwrap();
    assert_eq!(merge(&dir).unwrap().rows.len(), 3);
}

#[test]
fn random_scenes_give_every_cell_the_same_scenes() {
    let s = study(
        r#"
name = "scenes"
base = "paper-case2"
samples = 2
seed = 4
[[param]]
path = "weights.beta_o"
grid = [0.01, 0.03]
[scenes]
seed = 1
"#,
    )
    .unwrap();
    let a = s.sample(0).unwrap();
    let b = s.sample(2).unwrap();
    assert_eq!(a.replicate, b.replicate);
    assert_eq!(a.scenario.obstacles, b.scenario.obstacles);
    assert_eq!(b.scenario.weights.beta_o, PerJoint::Scalar(0.03));
    assert_ne!(
        a.scenario.obstacles,
        s.sample(1).unwrap().scenario.obstacles
    );
    let e = study(
        "name = \"x\"\nbase = \"obstacle-pipe\"\nseed = 1\n[scenes]\n[[param]]\npath = \"obstacles[0].weight\"\ngrid = [1.0]",
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("[scenes] draws the obstacles"),
        "{e}"
    );
    let dir = scratch("scenes");
    let f = run_sweep(&s, &dir, &Options::default()).unwrap();
    let j = f.layout.index("scene_obstacles").unwrap();
    assert!(f.rows.iter().all(|r| !r.0[j].text().unwrap().is_empty()));
    assert!(f.layout.index("min_obstacle_clearance").is_some());
}

/// A study of `studies/` as it is (20 s runs), run into a scratch directory.
fn run_study_file(text: &str, name: &str) -> aiauv_study::sweep::Finished {
    let s = Study::from_text(text, name, |b| load_base(b, Path::new("."))).unwrap();
    let dir = scratch(name);
    let f = run_sweep(&s, &dir, &Options::default()).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    f
}

/// The L2-gain studies of the current (`studies/ocean-l2-gain.toml`, continuous time, and
/// `studies/ocean-l2-noise.toml`, the 200 Hz sampled-data loop with noisy joint sensors and a
/// 10 ms delay) start in the game's zero state (x(0) = 0, ξ(0) = 0), where the game bounds
/// √(∫‖z1‖²/∫‖w‖²) by γ = 1.2 while HJI holds: every run completes, and its ratio is below γ
/// (measured: 1.003–1.006 continuous, 0.44–1.00 sampled). The sampled study's comment is pinned
/// beside it: with the paper's ξ(0) instead, the cells with perfect sensors stop at a ξ pole in
/// the first period.
#[test]
fn the_l2_studies_of_the_current_stay_below_gamma_from_the_zero_state() {
    let gamma = 1.2;
    for (text, name, runs) in [
        (
            include_str!("../../../studies/ocean-l2-gain.toml"),
            "l2-gain",
            12,
        ),
        (
            include_str!("../../../studies/ocean-l2-noise.toml"),
            "l2-noise",
            48,
        ),
    ] {
        let f = run_study_file(text, name);
        let col = |n: &str| f.layout.index(n).unwrap();
        assert_eq!(f.rows.len(), runs, "{name}");
        for r in &f.rows {
            assert_eq!(
                r.0[col("status")].text(),
                Some("completed"),
                "{name}: {:?}",
                r.0
            );
            assert_eq!(r.0[col("xi_search_distance")].number(), Some(0.0), "{name}");
            let g = r.0[col("l2_gain")].number().unwrap();
            assert!(g > 0.4 && g < gamma, "{name}: ratio {g} of {:?}", r.0);
        }
    }
    let full = include_str!("../../../studies/ocean-l2-noise.toml");
    let zero = full
        .lines()
        .find(|l| l.starts_with("\"xi.search_from\""))
        .unwrap();
    let f = run_study_file(&full.replace(zero, ""), "l2-noise-paper-xi");
    let col = |n: &str| f.layout.index(n).unwrap();
    let (enc, vel) = (
        col("hardware.encoder_noise"),
        col("hardware.joint_velocity_noise"),
    );
    let mut perfect = 0;
    for r in &f.rows {
        if r.0[enc].number() == Some(0.0) && r.0[vel].number() == Some(0.0) {
            perfect += 1;
            assert_eq!(r.0[col("status")].text(), Some("stopped"), "{:?}", r.0);
            assert_eq!(r.0[col("stop")].text(), Some("xi-pole"));
            assert!(r.0[col("t_final")].number().unwrap() <= 0.005, "{:?}", r.0);
        }
    }
    assert_eq!(perfect, 8);
}
