//! What a comparison will take before it starts: its runs, memory and outputs, and the bounds
//! above which it is refused unless asked for.

use super::{AvoidMethod, CompareError, CompareSpec};

/// Bytes one run takes until the outputs are written: its record, its line of `runs.csv` and its
/// part of `table.json` (measured ≈ 0.3, 0.3 and 0.8 kB; rounded up).
pub const BYTES_PER_RUN: f64 = 2048.0;

/// Megabytes of the 3D report of one method's worst run (`worst/METHOD/report.html` beside
/// `benchmark.html`: measured 1.1–1.4 MB for 20 s runs; rounded up).
pub const WORST_REPORT_MB: f64 = 1.5;

/// The most scenes a comparison runs unless told otherwise (`--max-scenes`): 10 000 scenes are
/// 50 000 runs, ≈ 8 core-hours at 0.6 s a run.
pub const DEFAULT_MAX_SCENES: u64 = 10_000;

/// The most memory (MB) a comparison may take unless told otherwise (`--max-memory-mb`).
pub const DEFAULT_MAX_MEMORY_MB: f64 = 4096.0;

/// What a comparison will take, estimated before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareEstimate {
    /// Runs.
    pub runs: u64,
    /// Memory (MB): the records of every run, and one run's samples per worker thread.
    pub memory_mb: f64,
    /// Size of the outputs (MB).
    pub output_mb: f64,
}

impl CompareSpec {
    /// The estimate with `threads` workers.
    ///
    /// # Errors
    /// [`CompareError::Scenario`] when the template is invalid.
    pub fn estimate(&self, threads: usize) -> Result<CompareEstimate, CompareError> {
        let per_run = aiauv_sim::prepare(&self.template)?.estimate.memory_mb;
        let runs = self.runs();
        Ok(CompareEstimate {
            runs,
            memory_mb: runs as f64 * BYTES_PER_RUN / 1e6 + threads as f64 * per_run,
            output_mb: runs as f64 * 0.5 * BYTES_PER_RUN / 1e6
                + self.methods_run() as f64 * WORST_REPORT_MB,
        })
    }

    /// Refuses a comparison of more than `max_scenes` scenes, or whose estimate exceeds
    /// `max_memory_mb`, naming the option that raises the bound.
    ///
    /// # Errors
    /// [`CompareError::TooLarge`]; [`CompareError::Scenario`] for an invalid template.
    pub fn check_size(
        &self,
        threads: usize,
        max_scenes: u64,
        max_memory_mb: f64,
    ) -> Result<CompareEstimate, CompareError> {
        let e = self.estimate(threads)?;
        // The filter's settings are checked once here, not refused by every run.
        aiauv_sim::prepare(&AvoidMethod::FilterThrusters.apply(&self.template, &self.filter))?;
        if self.scenes > max_scenes {
            return Err(CompareError::TooLarge(format!(
                "--scenes {}: {} runs (about {:.0} MB in memory), more than the {max_scenes} scenes allowed; raise the bound with --max-scenes {} if that is meant",
                self.scenes, e.runs, e.memory_mb, self.scenes
            )));
        }
        if e.memory_mb > max_memory_mb {
            return Err(CompareError::TooLarge(format!(
                "--scenes {}: {} runs would take about {:.0} MB in memory, more than --max-memory-mb {max_memory_mb}; raise it with --max-memory-mb {:.0} if the machine has it",
                self.scenes,
                e.runs,
                e.memory_mb,
                e.memory_mb.ceil()
            )));
        }
        Ok(e)
    }
}
