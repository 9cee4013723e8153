//! A Slurm job-array batch script for a sharded study (`aiauv sweep`) or comparison
//! (`aiauv compare`): one shard per array task, then the merge as a job that depends on every
//! task (`afterok`).

use std::fmt::Write as _;
use std::path::PathBuf;

/// What the batch script runs and asks Slurm for.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SlurmJob {
    /// The `aiauv` binary as the cluster's nodes see it (a path, or a name on the nodes' `PATH`
    /// once `setup` has run); the script lets `AIAUV=… sbatch` override it.
    pub aiauv: PathBuf,
    /// What the array tasks run.
    pub work: SlurmWork,
    /// The output directory (on a file system every node shares), relative like `study`.
    pub out: PathBuf,
    /// Shards = array tasks.
    pub shards: u64,
    /// Job name.
    pub name: String,
    /// CPUs per task (the rayon threads of a shard).
    pub cpus_per_task: u32,
    /// `--partition` of every job (the array and the merge), if any.
    pub partition: Option<String>,
    /// `--time` per array task, if any.
    pub time: Option<String>,
    /// `--time` of the merge job, if any.
    pub merge_time: Option<String>,
    /// `--account` of every job, if any.
    pub account: Option<String>,
    /// `--qos` of every job, if any.
    pub qos: Option<String>,
    /// `--mem` per array task (and the merge), if any.
    pub mem: Option<String>,
    /// Shell lines run before `aiauv` in every job (`module load …`, `source env.sh`).
    pub setup: Vec<String>,
}

/// What the array tasks of a [`SlurmJob`] run, each as its shard (`--shard i/N --resume`, into
/// the job's output directory), and what merges them.
#[derive(Debug, Clone, PartialEq)]
pub enum SlurmWork {
    /// `aiauv sweep STUDY`, merged by `aiauv sweep merge`. A relative path is relative to the
    /// directory `sbatch` is run from.
    Sweep {
        /// The study file.
        study: PathBuf,
    },
    /// `aiauv compare OPTIONS`, merged by `aiauv compare merge`.
    Compare {
        /// The comparison's options (all but `--out`, `--shard`, `--resume`), one word each.
        options: Vec<String>,
    },
}

impl Default for SlurmWork {
    fn default() -> Self {
        Self::Sweep {
            study: PathBuf::new(),
        }
    }
}

impl SlurmWork {
    /// `sweep` or `compare`.
    fn command(&self) -> &'static str {
        match self {
            Self::Sweep { .. } => "sweep",
            Self::Compare { .. } => "compare",
        }
    }
}

/// `s` quoted for a POSIX shell.
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The `--key=value` options of every job of the sweep.
fn common(job: &SlurmJob) -> Vec<String> {
    [
        ("partition", &job.partition),
        ("account", &job.account),
        ("qos", &job.qos),
        ("mem", &job.mem),
    ]
    .into_iter()
    .filter_map(|(k, v)| v.as_ref().map(|v| format!("--{k}={v}")))
    .collect()
}

/// The batch script. Submitted with `sbatch` (from the directory the relative paths are relative
/// to), it runs shard `$SLURM_ARRAY_TASK_ID` of `shards` in every array task (resuming a task
/// that was requeued), and array task 0 submits the merge with
/// `--dependency=afterok:$SLURM_ARRAY_JOB_ID` (it runs once every task has succeeded and is
/// cancelled if one fails), with the same partition, account, QOS, memory and set-up. Logs go
/// to `OUT/slurm/`.
pub fn batch_script(job: &SlurmJob) -> String {
    let q = |p: &PathBuf| shell_quote(&p.display().to_string());
    let mut s = String::new();
    sbatch_header(&mut s, job);
    // The set-up runs before `set -u`: environment modules often read unset variables.
    let _ = writeln!(s, "set -eo pipefail");
    let _ = writeln!(s, "cd \"${{SLURM_SUBMIT_DIR:-.}}\"");
    for line in &job.setup {
        let _ = writeln!(s, "{line}");
    }
    let _ = writeln!(s, "set -u");
    // `AIAUV=… sbatch` overrides the binary.
    let _ = writeln!(
        s,
        "if [ -z \"${{AIAUV:-}}\" ]; then AIAUV={}; fi",
        q(&job.aiauv)
    );
    let _ = writeln!(s, "OUT={}", q(&job.out));
    let command = job.work.command();
    // The arguments of a shard before `--out`.
    let args = match &job.work {
        SlurmWork::Sweep { study } => {
            let _ = writeln!(s, "STUDY={}", q(study));
            let _ = writeln!(
                s,
                "[ -f \"$STUDY\" ] || {{ echo \"aiauv: no study $STUDY in $(pwd): submit from the directory it is relative to\" >&2; exit 2; }}"
            );
            "\"$STUDY\"".to_string()
        }
        SlurmWork::Compare { options } => options
            .iter()
            .map(|o| shell_quote(o))
            .collect::<Vec<_>>()
            .join(" "),
    };
    merge_submission(&mut s, job, command);
    let _ = writeln!(
        s,
        "export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\""
    );
    let _ = writeln!(
        s,
        "exec \"$AIAUV\" {command} {args} --out \"$OUT\" --shard \"$SLURM_ARRAY_TASK_ID/{}\" --resume",
        job.shards
    );
    s
}

/// The script's first line, its comment and its `#SBATCH` options.
fn sbatch_header(s: &mut String, job: &SlurmJob) {
    let _ = writeln!(s, "#!/bin/bash");
    let what = match &job.work {
        SlurmWork::Sweep { .. } => "Sweep",
        SlurmWork::Compare { .. } => "Comparison",
    };
    let _ = writeln!(
        s,
        "# {what} {:?}: {} shards as a Slurm job array, then their merge.\n# Submit with: sbatch <this file>, from the directory the relative paths below are relative to.",
        job.name, job.shards
    );
    let _ = writeln!(s, "#SBATCH --job-name=aiauv-{}", job.name);
    let _ = writeln!(s, "#SBATCH --array=0-{}", job.shards.saturating_sub(1));
    let _ = writeln!(s, "#SBATCH --ntasks=1");
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", job.cpus_per_task);
    let _ = writeln!(
        s,
        "#SBATCH --output={}",
        job.out.join("slurm").join("shard-%a.out").display()
    );
    for o in common(job) {
        let _ = writeln!(s, "#SBATCH {o}");
    }
    if let Some(t) = &job.time {
        let _ = writeln!(s, "#SBATCH --time={t}");
    }
}

/// Array task 0's submission of the merge, after every task has succeeded.
fn merge_submission(s: &mut String, job: &SlurmJob, command: &str) {
    // `--wrap` runs under /bin/sh: POSIX options only (no pipefail).
    let mut merge = String::from("set -e; ");
    for line in &job.setup {
        merge.push_str(line);
        merge.push_str("; ");
    }
    merge.push_str("set -u; ");
    let _ = write!(merge, "\"$AIAUV\" {command} merge \"$OUT\"");
    let mut opts = common(job);
    if let Some(t) = &job.merge_time {
        opts.push(format!("--time={t}"));
    }
    let _ = writeln!(s, "if [ \"$SLURM_ARRAY_TASK_ID\" = 0 ]; then");
    let _ = writeln!(
        s,
        "  AIAUV=\"$AIAUV\" OUT=\"$OUT\" sbatch --dependency=afterok:\"$SLURM_ARRAY_JOB_ID\" --kill-on-invalid-dep=yes \\\n    --job-name=aiauv-{}-merge --ntasks=1 --output=\"$OUT/slurm/merge.out\" --export=ALL{} \\\n    --wrap={}",
        job.name,
        opts.iter()
            .map(|o| format!(" {}", shell_quote(o)))
            .collect::<String>(),
        shell_quote(&merge)
    );
    let _ = writeln!(s, "fi");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_is_an_array_with_a_dependent_merge() {
        let s = batch_script(&SlurmJob {
            aiauv: "aiauv".into(),
            work: SlurmWork::Sweep {
                study: "studies/it's.toml".into(),
            },
            out: "out/x".into(),
            shards: 7,
            name: "x".into(),
            cpus_per_task: 2,
            partition: Some("debug".into()),
            ..SlurmJob::default()
        });
        assert!(s.contains("#SBATCH --array=0-6\n"));
        assert!(s.contains("--dependency=afterok:\"$SLURM_ARRAY_JOB_ID\""));
        assert!(s.contains("--shard \"$SLURM_ARRAY_TASK_ID/7\""));
        assert!(s.contains("STUDY='studies/it'\\''s.toml'"));
        assert!(s.contains("#SBATCH --partition=debug\n"));
        assert!(s.contains("#SBATCH --output=out/x/slurm/shard-%a.out\n"));
        assert!(s.contains("if [ -z \"${AIAUV:-}\" ]; then AIAUV='aiauv'; fi\n"));
        assert!(!s.contains("--time"));
        // The merge asks for the same partition.
        let merge = s
            .lines()
            .skip_while(|l| !l.contains("sbatch --dependency"))
            .collect::<String>();
        assert!(merge.contains("'--partition=debug'"), "{merge}");
    }

    #[test]
    fn a_comparison_runs_its_options_in_every_task_and_merges_as_one() {
        let s = batch_script(&SlurmJob {
            aiauv: "aiauv".into(),
            work: SlurmWork::Compare {
                options: vec![
                    "--scenes".into(),
                    "200".into(),
                    "--methods".into(),
                    "a b".into(),
                ],
            },
            out: "out/c".into(),
            shards: 4,
            name: "default-seed-3".into(),
            ..SlurmJob::default()
        });
        assert!(s.contains(
            "exec \"$AIAUV\" compare '--scenes' '200' '--methods' 'a b' --out \"$OUT\" --shard \"$SLURM_ARRAY_TASK_ID/4\" --resume\n"
        ), "{s}");
        assert!(s.contains("\"$AIAUV\" compare merge \"$OUT\""), "{s}");
        assert!(
            s.contains("# Comparison \"default-seed-3\": 4 shards"),
            "{s}"
        );
        assert!(!s.contains("STUDY"), "{s}");
    }

    #[test]
    fn account_qos_memory_time_and_setup_reach_every_job() {
        let s = batch_script(&SlurmJob {
            aiauv: "aiauv".into(),
            work: SlurmWork::Sweep {
                study: "s.toml".into(),
            },
            out: "out".into(),
            shards: 2,
            name: "y".into(),
            cpus_per_task: 4,
            account: Some("proj42".into()),
            qos: Some("short".into()),
            mem: Some("4G".into()),
            time: Some("02:00:00".into()),
            merge_time: Some("00:10:00".into()),
            setup: vec!["module load rust/1.85".into()],
            ..SlurmJob::default()
        });
        for o in [
            "--account=proj42",
            "--qos=short",
            "--mem=4G",
            "--time=02:00:00",
        ] {
            assert!(s.contains(&format!("#SBATCH {o}\n")), "{o}: {s}");
        }
        let merge = s
            .lines()
            .skip_while(|l| !l.contains("sbatch --dependency"))
            .collect::<String>();
        for o in [
            "'--account=proj42'",
            "'--qos=short'",
            "'--mem=4G'",
            "'--time=00:10:00'",
        ] {
            assert!(merge.contains(o), "{o}: {merge}");
        }
        assert!(merge.contains("module load rust/1.85;"), "{merge}");
        // The set-up runs before the binary is looked for.
        let setup = s.find("\nmodule load rust/1.85\n").unwrap();
        assert!(setup < s.find("AIAUV='aiauv'").unwrap());
        assert!(!s.contains("/tmp") && !s.contains("/home"));
    }
}
