//! `aiauv sweep` as a user runs it: a bad study refused with exit code 2 before anything runs,
//! a small sweep's outputs, and the Slurm batch script.

use std::path::PathBuf;

mod support;

use support::aiauv;

fn scratch(name: &str) -> PathBuf {
    support::scratch("sweep", name)
}

const STUDY: &str = r#"
name = "cli"
base = "paper-case2"
samples = 4
seed = 3
[set]
"simulation.t_end" = 2.0
[[param]]
path = "plant.inertia_estimate"
uniform = [0.4, 1.2]
"#;

#[test]
fn a_bad_study_exits_2_naming_the_path_and_writes_nothing() {
    let d = scratch("bad");
    let study = d.join("study.toml");
    std::fs::write(&study, STUDY.replace("inertia_estimate", "inertia_estimat")).unwrap();
    let out = d.join("out");
    let o = aiauv(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        e.contains("plant.inertia_estimat") && e.contains("nothing was run"),
        "{e}"
    );
    assert!(!out.exists());
    let o = aiauv(&["sweep", study.to_str().unwrap(), "--shard", "2/2"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn a_sweep_writes_its_tables_aggregate_and_figures_and_a_slurm_script() {
    let d = scratch("ok");
    let study = d.join("study.toml");
    std::fs::write(&study, STUDY).unwrap();
    let out = d.join("out");
    let o = aiauv(&[
        "sweep",
        study.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // Not a terminal: no progress bar on standard error.
    assert!(
        o.stderr.is_empty(),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in [
        "runs.csv",
        "runs.parquet",
        "aggregate.json",
        "aggregate.md",
        "figures/settle-time.png",
        "figures/min-clearance.png",
        "figures/settle_time_1e-2-vs-plant_inertia_estimate.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(csv.lines().count(), 5);
    assert!(csv.starts_with("run,cell,replicate,plant.inertia_estimate,status,"));
    let script = d.join("job.sbatch");
    let o = aiauv(&[
        "sweep",
        "slurm",
        study.to_str().unwrap(),
        "--shards",
        "3",
        "--out",
        out.to_str().unwrap(),
        "--script",
        script.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = std::fs::read_to_string(&script).unwrap();
    assert!(s.contains("#SBATCH --array=0-2\n"), "{s}");
    assert!(s.contains("afterok"), "{s}");
    assert!(out.join("slurm").is_dir());
}
