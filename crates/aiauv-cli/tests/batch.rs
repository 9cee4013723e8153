//! Batches as a user runs them: Ctrl-C at random moments of `compare` and `sweep` (exit 130, a
//! journal, no table, no interrupted run among the rows kept), `--resume` to the table of an
//! uninterrupted run; the size bound of `compare`, and the words of its table.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

mod support;

use support::{aiauv, stderr};

fn scratch(name: &str) -> PathBuf {
    support::scratch("batch", name)
}

fn spawn(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_aiauv"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

fn sigint(child: &Child) {
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill -INT failed");
}

/// The moments to interrupt at: 0.2 s plus up to half of `span` (the time of an uninterrupted
/// batch), a fixed pseudo-random draw (xorshift), so that a failure can be replayed.
fn moments(seed: u64, count: usize, span: f64) -> Vec<Duration> {
    let mut x = seed;
    (0..count)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            Duration::from_secs_f64(0.2 + u * 0.5 * span)
        })
        .collect()
}

/// A CSV file's lines without its `wall_time_s` column (the one that depends on the machine).
fn without_wall(path: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut rd = csv_reader(&text);
    let header = rd.remove(0);
    let wall = header.iter().position(|h| h == "wall_time_s").unwrap();
    std::iter::once(header)
        .chain(rd)
        .map(|mut r| {
            r.remove(wall);
            r.join(",")
        })
        .collect()
}

/// Records of a CSV text, quoted fields kept whole (the reasons hold commas).
fn csv_reader(text: &str) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    for line in text.lines() {
        let (mut fields, mut cur, mut quoted) = (Vec::new(), String::new(), false);
        let mut chars = line.chars().peekable();
        while let Some(c) = chars.next() {
            match (c, quoted) {
                ('"', true) if chars.peek() == Some(&'"') => {
                    cur.push('"');
                    chars.next();
                }
                ('"', _) => quoted = !quoted,
                (',', false) => fields.push(std::mem::take(&mut cur)),
                (c, _) => cur.push(c),
            }
        }
        fields.push(cur);
        out.push(fields);
    }
    out
}

/// Interrupts `args` (writing into `out`) at each moment, checks what an interruption leaves,
/// resumes with `resume`, and compares the table with `reference`. Returns how many of the
/// attempts were interrupted (the others had finished first). While fewer than two were, the
/// moments are tried again at a third of their waits (up to three rounds): a batch that ran
/// slower while the span was measured (a loaded machine) finishes before late signals.
fn interrupt_and_resume(
    args: &[&str],
    resume: &[&str],
    out: &Path,
    journal: &str,
    table: &str,
    reference: &[String],
    at: &[Duration],
) -> usize {
    let mut interrupted = 0;
    let rounds = (0..3u32).flat_map(|r| at.iter().map(move |w| *w / 3u32.pow(r)));
    for (k, wait) in rounds.enumerate() {
        // A round starts only while fewer than two attempts were interrupted.
        if k % at.len() == 0 && k > 0 && interrupted >= 2 {
            break;
        }
        let _ = std::fs::remove_dir_all(out);
        let child = spawn(args);
        std::thread::sleep(wait);
        sigint(&child);
        let signalled = Instant::now();
        let o = child.wait_with_output().unwrap();
        // A first Ctrl-C stops the batch promptly (the runs under way stop where they are).
        let took = signalled.elapsed().as_secs_f64();
        assert!(took < 20.0, "attempt {k}: {took} s after Ctrl-C");
        match o.status.code() {
            Some(0) => {}
            Some(130) => {
                interrupted += 1;
                let e = stderr(&o);
                assert!(e.contains("interrupted after"), "attempt {k}: {e}");
                assert!(e.contains("--resume"), "attempt {k}: {e}");
                // Nothing is reported as a result …
                assert!(
                    !out.join(table).exists(),
                    "attempt {k}: a table was written"
                );
                assert!(o.stdout.is_empty(), "attempt {k}: {:?}", o.stdout);
                // … and the journal holds finished runs only.
                let j = std::fs::read_to_string(out.join(journal)).unwrap();
                assert!(!j.contains("interrupted"), "attempt {k}: {j}");
                // Without --resume the directory is not started over.
                let refused = aiauv(args);
                assert_eq!(refused.status.code(), Some(2), "{}", stderr(&refused));
                assert!(
                    stderr(&refused).contains("--resume"),
                    "{}",
                    stderr(&refused)
                );
                let r = aiauv(resume);
                assert!(r.status.success(), "attempt {k}: {}", stderr(&r));
                assert!(!out.join(journal).exists(), "attempt {k}: journal left");
            }
            other => panic!("attempt {k}: exit {other:?}: {}", stderr(&o)),
        }
        assert_eq!(without_wall(&out.join(table)), reference, "attempt {k}");
    }
    interrupted
}

#[test]
fn an_interrupted_comparison_exits_130_and_resumes_to_the_uninterrupted_table() {
    let d = scratch("compare");
    let whole = d.join("whole");
    let w = whole.to_str().unwrap();
    let base = ["compare", "--scenes", "4", "--seed", "5", "--out"];
    let start = Instant::now();
    let o = aiauv(&[&base[..], &[w]].concat());
    let span = start.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = without_wall(&whole.join("runs.csv"));
    // Ten methods a scene (every one but the predicted search).
    assert_eq!(reference.len(), 1 + 4 * 10);
    let out = d.join("cut");
    let c = out.to_str().unwrap();
    let args = [&base[..], &[c]].concat();
    let resume = [&args[..], &["--resume"]].concat();
    let n = interrupt_and_resume(
        &args,
        &resume,
        &out,
        ".compare-journal.csv",
        "runs.csv",
        &reference,
        &moments(0x5eed, 3, span),
    );
    assert!(n >= 2, "only {n} of 3 attempts were interrupted");
    // The same tables and figure whether or not it was interrupted.
    for f in ["table.md", "clearances.png"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

const STUDY: &str = r#"
name = "batch"
base = "paper-case2"
samples = 24
seed = 3
[set]
"simulation.t_end" = 4.0
[[param]]
path = "plant.inertia_estimate"
uniform = [0.4, 1.2]
"#;

#[test]
fn an_interrupted_sweep_exits_130_and_resumes_to_the_uninterrupted_table() {
    let d = scratch("sweep");
    let study = d.join("study.toml");
    std::fs::write(&study, STUDY).unwrap();
    let s = study.to_str().unwrap();
    let whole = d.join("whole");
    let start = Instant::now();
    let o = aiauv(&["sweep", s, "--out", whole.to_str().unwrap(), "--no-figures"]);
    let span = start.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = without_wall(&whole.join("runs.csv"));
    assert_eq!(reference.len(), 25);
    let out = d.join("cut");
    let c = out.to_str().unwrap();
    let args = ["sweep", s, "--out", c, "--no-figures"];
    let resume = [&args[..], &["--resume"]].concat();
    let n = interrupt_and_resume(
        &args,
        &resume,
        &out,
        ".journal-all.jsonl",
        "runs.csv",
        &reference,
        &moments(0xc0ffee, 3, span),
    );
    assert!(n >= 2, "only {n} of 3 attempts were interrupted");
}

#[test]
fn a_huge_comparison_is_refused_before_it_starts_naming_the_bound() {
    let d = scratch("huge");
    let out = d.join("out");
    let o: Output = aiauv(&[
        "compare",
        "--scenes",
        "100000000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--scenes 100000000") && e.contains("1000000000 runs"),
        "{e}"
    );
    assert!(e.contains("--max-scenes"), "{e}");
    assert!(!out.exists());
    // Within the scene bound, the memory estimate is the bound.
    let o = aiauv(&[
        "compare",
        "--scenes",
        "20000",
        "--max-memory-mb",
        "50",
        "--max-scenes",
        "20000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--max-memory-mb 50") && e.contains("MB in memory"),
        "{e}"
    );
    assert!(!out.exists());
    // A filter setting no run could use is refused once, naming the field.
    let o = aiauv(&["compare", "--clearance=-1", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("clearance"), "{}", stderr(&o));
    assert!(!out.exists());
}

#[test]
fn a_first_ctrl_c_stops_a_large_comparison_at_once() {
    let d = scratch("large");
    let out = d.join("out");
    let child = spawn(&[
        "compare",
        "--scenes",
        "5000",
        "--out",
        out.to_str().unwrap(),
    ]);
    std::thread::sleep(Duration::from_millis(1500));
    sigint(&child);
    let t = Instant::now();
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    assert!(t.elapsed().as_secs_f64() < 20.0);
    assert!(stderr(&o).contains("of 50000 runs"), "{}", stderr(&o));
    assert!(out.join(".compare-journal.csv").is_file());
}

#[test]
fn the_comparison_table_says_what_it_measured() {
    let d = scratch("words");
    let out = d.join("out");
    let o = aiauv(&[
        "compare",
        "--scenes",
        "2",
        "--seed",
        "3",
        "--clearance",
        "0.005",
        "--alpha",
        "10",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let md = std::fs::read_to_string(out.join("table.md")).unwrap();
    for want in [
        "w̄ = 0 rad/s²",
        "α₁ = 10 1/s, α₂ = 10 1/s",
        "clearance d_safe = 0.005 m",
        "the predicted search was not run (`--predicted 0`)",
        "at least d_safe − 1 mm = 0.0040 m",
        "Wilson 95 % intervals",
        "% [",
        "base drift median / max (m)",
    ] {
        assert!(md.contains(want), "{want:?} missing:\n{md}");
    }
    for never in [
        "Scalar(",
        "first 0 scenes",
        "not converged; \n",
        "| predicted |",
    ] {
        assert!(!md.contains(never), "{never:?} in:\n{md}");
    }
    // A section is written only where there is something to list.
    for sec in md.split("\n## ").skip(1) {
        let body = sec.split_once('\n').map_or("", |x| x.1).trim();
        assert!(!body.is_empty(), "empty section {sec:?}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("table.json")).unwrap()).unwrap();
    assert_eq!(json["d_safe"], 0.005);
    assert_eq!(json["filter"]["alpha"][0], 10.0);
    let m = &json["methods"][0];
    let s = &m["safe"];
    assert!(s["low"].as_f64().unwrap() <= s["value"].as_f64().unwrap());
    assert!(s["value"].as_f64().unwrap() <= s["high"].as_f64().unwrap());
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    for col in [
        "kept_margin",
        "saturated",
        "base_drift",
        "base_attitude_drift",
        "reason",
    ] {
        assert!(
            header.split(',').any(|h| h == col),
            "{col} missing: {header}"
        );
    }
    assert!(out.join("clearances.png").is_file());
}

#[test]
fn a_run_interrupted_before_its_first_step_claims_nothing_held() {
    // obstacle-pipe's ξ(0) search takes seconds: Ctrl-C lands in it or at the very start.
    let d = scratch("search");
    let out = d.join("out");
    let child = spawn(&["run", "obstacle-pipe", "--out", out.to_str().unwrap()]);
    std::thread::sleep(Duration::from_millis(800));
    sigint(&child);
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(130), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    if text.contains("steps           0 accepted") {
        assert!(text.contains("HJI held        not assessed"), "{text}");
        assert!(text.contains("no step was taken"), "{text}");
    }
    assert!(
        !text.contains("derived: true") || !text.contains(" 0 accepted"),
        "{text}"
    );
}

/// Three shards of a comparison, each run on its own into one directory, merge to the
/// unsharded comparison: the same runs (every column but the wall time), the same figure. The
/// merge refuses a missing shard and a shard of another comparison; a finished shard is left
/// alone by `--resume` and refused without it; an interrupted shard resumes.
#[test]
fn three_shards_of_a_comparison_merge_to_the_unsharded_table() {
    let d = scratch("shards");
    let opts = [
        "compare",
        "--scenes",
        "5",
        "--seed",
        "5",
        "--methods",
        "baseline,robust-thrusters",
    ];
    let whole = d.join("whole");
    let o = aiauv(&[&opts[..], &["--out", whole.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = without_wall(&whole.join("runs.csv"));
    assert_eq!(reference.len(), 1 + 5 * 2);
    let dir = d.join("sharded");
    let s = dir.to_str().unwrap();
    let shard =
        |i: &str, extra: &[&str]| aiauv(&[&opts[..], &["--out", s, "--shard", i], extra].concat());
    // Shard 0 is interrupted (sooner each attempt until one is), then resumed.
    let mut cut = false;
    for ms in [200, 100, 50, 25, 10, 5] {
        let _ = std::fs::remove_dir_all(&dir);
        let child = spawn(&[&opts[..], &["--out", s, "--shard", "0/3"]].concat());
        std::thread::sleep(Duration::from_millis(ms));
        sigint(&child);
        let o = child.wait_with_output().unwrap();
        match o.status.code() {
            Some(130) => {
                cut = true;
                break;
            }
            // Signalled before its handler was installed: nothing was run.
            None => continue,
            _ => assert!(o.status.success(), "{}", stderr(&o)),
        }
    }
    assert!(cut, "no attempt was interrupted");
    assert!(dir.join(".shard-0-of-3.journal.csv").is_file());
    assert!(!dir.join("shard-0-of-3.csv").exists());
    let again = shard("0/3", &[]);
    assert!(!again.status.success());
    assert!(stderr(&again).contains("--resume"), "{}", stderr(&again));
    let o = shard("0/3", &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!dir.join(".shard-0-of-3.journal.csv").exists());
    let o = shard("1/3", &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let merge = || aiauv(&["compare", "merge", s]);
    let o = merge();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("missing: 2"), "{}", stderr(&o));
    // A shard of another comparison (another seed) is refused by name.
    let other = d.join("other");
    let mut reseeded = opts;
    assert_eq!(reseeded[3], "--seed");
    reseeded[4] = "6";
    let o = aiauv(
        &[
            &reseeded[..],
            &["--out", other.to_str().unwrap(), "--shard", "2/3"],
        ]
        .concat(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    std::fs::copy(other.join("shard-2-of-3.csv"), dir.join("shard-2-of-3.csv")).unwrap();
    let o = merge();
    assert!(!o.status.success());
    assert!(stderr(&o).contains("another comparison"), "{}", stderr(&o));
    // The right shard 2 replaces it; a finished shard is refused without --resume or --force.
    let o = shard("2/3", &["--resume"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("another comparison"), "{}", stderr(&o));
    let o = shard("2/3", &[]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    let o = shard("2/3", &["--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let o = shard("1/3", &["--resume"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("done already"));
    let o = merge();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(without_wall(&dir.join("runs.csv")), reference);
    assert_eq!(
        std::fs::read(dir.join("clearances.png")).unwrap(),
        std::fs::read(whole.join("clearances.png")).unwrap()
    );
    // The safety table is the same (the timing table holds wall times).
    let safety = |p: &Path| {
        let t = std::fs::read_to_string(p.join("table.md")).unwrap();
        t[..t.find("| method | median / worst").unwrap()].to_string()
    };
    assert_eq!(safety(&dir), safety(&whole));
}
