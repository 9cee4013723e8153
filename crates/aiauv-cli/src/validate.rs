//! `aiauv validate`: every problem of a scenario file at once, with line and column.

use crate::scenario_file::{emit, load, read_scenario_file};
use aiauv_sim::Scenario;
use anyhow::Result;
use std::path::Path;
use std::process::ExitCode;

/// `aiauv validate`: every problem of a scenario file, with line and column; exit 2 if any.
pub(crate) fn validate(name: &str) -> Result<ExitCode> {
    let (text, shown) = match Scenario::builtin(name) {
        Some(s) => (s.to_toml(), name.to_string()),
        None => {
            let path = Path::new(name);
            if !path.exists() {
                return Err(load(name).map(|_| ()).unwrap_err());
            }
            (read_scenario_file(path)?, path.display().to_string())
        }
    };
    match aiauv_sim::diagnose(&text) {
        Ok(s) => {
            emit(&format!("{shown}: valid ({})\n", s.name))?;
            Ok(ExitCode::SUCCESS)
        }
        Err(problems) => {
            for p in &problems {
                eprintln!("{shown}:{p}");
            }
            eprintln!("{shown}: {} problem(s); nothing was run", problems.len());
            Ok(ExitCode::from(2))
        }
    }
}
