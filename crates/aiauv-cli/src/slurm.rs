//! What `sweep slurm` and `compare slurm` ask Slurm for, and the batch script they write.

use crate::output::write_atomic;
use aiauv_study::sweep::{SlurmJob, SlurmWork, batch_script};
use anyhow::{Context, Result};
use clap::Args;
use std::path::{Path, PathBuf};

/// The Slurm options of a job array (every job of it: the shards and the merge).
#[derive(Args, Debug, Clone)]
pub struct SlurmArgs {
    /// Number of shards (array tasks).
    #[arg(long)]
    pub shards: u64,
    /// Where to write the script (default DIR/sweep.sbatch or DIR/compare.sbatch).
    #[arg(long)]
    pub script: Option<PathBuf>,
    /// CPUs per array task.
    #[arg(long, default_value_t = 1)]
    pub cpus_per_task: u32,
    /// Slurm partition.
    #[arg(long)]
    pub partition: Option<String>,
    /// Time limit per task (Slurm format, e.g. 01:00:00).
    #[arg(long)]
    pub time: Option<String>,
    /// Time limit of the merge job (default: the cluster's).
    #[arg(long)]
    pub merge_time: Option<String>,
    /// Slurm account to charge (every job).
    #[arg(long)]
    pub account: Option<String>,
    /// Slurm quality of service (every job).
    #[arg(long)]
    pub qos: Option<String>,
    /// Memory per job (Slurm format, e.g. 4G).
    #[arg(long)]
    pub mem: Option<String>,
    /// A shell line run before aiauv in every job, e.g. 'module load rust' (repeatable).
    #[arg(long)]
    pub setup: Vec<String>,
    /// The aiauv binary as the nodes see it (default: this one, relative to the current
    /// directory when it lies below it; `AIAUV=… sbatch` overrides it at submission).
    #[arg(long)]
    pub aiauv: Option<PathBuf>,
}

impl SlurmArgs {
    /// Writes the batch script of `work` into `out` (the directory every node shares) under
    /// the job name `name`, and says how to submit it; `runs` is the size of the whole job.
    ///
    /// # Errors
    /// 0 shards; the script cannot be written.
    pub fn write(self, work: SlurmWork, out: &Path, name: &str, runs: u64) -> Result<()> {
        let shards = self.shards;
        anyhow::ensure!(
            shards > 0,
            "--shards 0: a job array needs at least one shard (give --shards 1 or more)"
        );
        let logs = out.join("slurm");
        std::fs::create_dir_all(&logs)
            .with_context(|| format!("cannot create {}", logs.display()))?;
        let aiauv = match self.aiauv {
            Some(p) => p,
            None => {
                // This binary: relative to the current directory when it lies below it (the
                // script is submitted from here), absolute otherwise.
                let exe = std::env::current_exe().context("cannot find the aiauv binary")?;
                let here = std::env::current_dir().context("cannot read the current directory")?;
                match exe.strip_prefix(&here) {
                    Ok(rel) => Path::new(".").join(rel),
                    Err(_) => exe,
                }
            }
        };
        let default = match work {
            SlurmWork::Sweep { .. } => "sweep.sbatch",
            SlurmWork::Compare { .. } => "compare.sbatch",
        };
        let job = SlurmJob {
            aiauv,
            work,
            out: out.into(),
            shards,
            name: name.into(),
            cpus_per_task: self.cpus_per_task,
            partition: self.partition,
            time: self.time,
            merge_time: self.merge_time,
            account: self.account,
            qos: self.qos,
            mem: self.mem,
            setup: self.setup,
        };
        let path = self.script.unwrap_or_else(|| out.join(default));
        write_atomic(&path, batch_script(&job).as_bytes())?;
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt as _;
            std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755))?;
        }
        crate::scenario_file::emit(&format!(
            "wrote {} ({shards} array tasks of {runs} runs in all, then the merge)\nsubmit with: sbatch {} (from this directory: the paths in it are relative to it)\n",
            path.display(),
            path.display()
        ))
    }
}
