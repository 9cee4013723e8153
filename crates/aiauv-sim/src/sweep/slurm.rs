//! A Slurm job-array batch script for a study: one shard per array task, then the merge as a
//! job that depends on every task (`afterok`).

use std::fmt::Write as _;
use std::path::PathBuf;

/// What the batch script runs and asks Slurm for.
#[derive(Debug, Clone, PartialEq)]
pub struct SlurmJob {
    /// The `aiauv` binary as the cluster's nodes see it.
    pub aiauv: PathBuf,
    /// The study file (absolute).
    pub study: PathBuf,
    /// The output directory (absolute, on a file system every node shares).
    pub out: PathBuf,
    /// Shards = array tasks.
    pub shards: u64,
    /// Job name.
    pub name: String,
    /// CPUs per task (the rayon threads of a shard).
    pub cpus_per_task: u32,
    /// `--partition`, if any.
    pub partition: Option<String>,
    /// `--time` per task, if any.
    pub time: Option<String>,
}

/// `s` quoted for a POSIX shell.
pub fn shell_quote(s: &str) -> String {
    format!("'{}'", s.replace('\'', r"'\''"))
}

/// The batch script. Submitted with `sbatch`, it runs shard `$SLURM_ARRAY_TASK_ID` of `shards`
/// in every array task (resuming a task that was requeued), and array task 0 submits the merge
/// with `--dependency=afterok:$SLURM_ARRAY_JOB_ID` (it runs once every task has succeeded and
/// is cancelled if one fails). Logs go to `OUT/slurm/`.
pub fn batch_script(job: &SlurmJob) -> String {
    let q = |p: &PathBuf| shell_quote(&p.display().to_string());
    let logs = job.out.join("slurm");
    let mut s = String::new();
    let _ = writeln!(s, "#!/bin/bash");
    let _ = writeln!(
        s,
        "# Sweep {:?}: {} shards as a Slurm job array, then their merge. Submit with: sbatch <this file>",
        job.name, job.shards
    );
    let _ = writeln!(s, "#SBATCH --job-name=aiauv-{}", job.name);
    let _ = writeln!(s, "#SBATCH --array=0-{}", job.shards.saturating_sub(1));
    let _ = writeln!(s, "#SBATCH --ntasks=1");
    let _ = writeln!(s, "#SBATCH --cpus-per-task={}", job.cpus_per_task);
    let _ = writeln!(s, "#SBATCH --output={}/shard-%a.out", logs.display());
    if let Some(p) = &job.partition {
        let _ = writeln!(s, "#SBATCH --partition={p}");
    }
    if let Some(t) = &job.time {
        let _ = writeln!(s, "#SBATCH --time={t}");
    }
    let _ = writeln!(s, "set -euo pipefail");
    let _ = writeln!(s, "AIAUV={}", q(&job.aiauv));
    let _ = writeln!(s, "STUDY={}", q(&job.study));
    let _ = writeln!(s, "OUT={}", q(&job.out));
    let merge = format!(
        "{} sweep merge {}",
        shell_quote(&job.aiauv.display().to_string()),
        shell_quote(&job.out.display().to_string())
    );
    let _ = writeln!(s, "if [ \"$SLURM_ARRAY_TASK_ID\" = 0 ]; then");
    let _ = writeln!(
        s,
        "  sbatch --dependency=afterok:\"$SLURM_ARRAY_JOB_ID\" --kill-on-invalid-dep=yes \\\n    --job-name=aiauv-{}-merge --ntasks=1 --output=\"$OUT/slurm/merge.out\" \\\n    --wrap={}",
        job.name,
        shell_quote(&merge)
    );
    let _ = writeln!(s, "fi");
    let _ = writeln!(
        s,
        "export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-1}}\""
    );
    let _ = writeln!(
        s,
        "exec \"$AIAUV\" sweep \"$STUDY\" --out \"$OUT\" --shard \"$SLURM_ARRAY_TASK_ID/{}\" --resume",
        job.shards
    );
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_script_is_an_array_with_a_dependent_merge() {
        let s = batch_script(&SlurmJob {
            aiauv: "/opt/bin/aiauv".into(),
            study: "/data/it's.toml".into(),
            out: "/data/out".into(),
            shards: 7,
            name: "x".into(),
            cpus_per_task: 2,
            partition: Some("debug".into()),
            time: None,
        });
        assert!(s.contains("#SBATCH --array=0-6\n"));
        assert!(s.contains("--dependency=afterok:\"$SLURM_ARRAY_JOB_ID\""));
        assert!(s.contains("--shard \"$SLURM_ARRAY_TASK_ID/7\""));
        assert!(s.contains("STUDY='/data/it'\\''s.toml'"));
        assert!(s.contains("#SBATCH --partition=debug\n"));
        assert!(!s.contains("--time"));
    }
}
