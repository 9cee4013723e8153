//! Where a command's scenario comes from (a built-in name or a TOML file) and where its text goes
//! (standard output).

use aiauv_sim::{BUILTIN, Scenario, ScenarioError};
use anyhow::{Context, Result};
use std::io::Write as _;
use std::path::Path;

/// Loads a built-in scenario or a TOML file.
pub(crate) fn load(name: &str) -> Result<Scenario> {
    if let Some(s) = Scenario::builtin(name) {
        return Ok(s);
    }
    let path = Path::new(name);
    if path.exists() {
        let text = read_scenario_file(path)?;
        return Scenario::from_toml(&text)
            .map_err(|e| match e {
                ScenarioError::Parse(m) => ScenarioError::Parse(format!("{}: {m}", path.display())),
                other => other,
            })
            .map_err(Into::into);
    }
    Err(ScenarioError::Unknown {
        name: name.into(),
        builtins: BUILTIN.join(", "),
    }
    .into())
}

/// The text of a scenario file; a directory or an unreadable file is an input error (exit 4).
pub(crate) fn read_scenario_file(path: &Path) -> Result<String> {
    if path.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            format!(
                "{} is a directory, not a scenario file: give a .toml file (`aiauv show paper-case1 > my.toml` \
                 writes one) or a built-in name ({})",
                path.display(),
                BUILTIN.join(", ")
            ),
        )
        .into());
    }
    std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))
}

/// `text` into the file `out` (atomically), else to standard output: the `--out` of a command
/// that prints by default.
pub(crate) fn emit_or_write(text: &str, out: Option<&Path>) -> Result<()> {
    match out {
        Some(path) => crate::output::write_atomic(path, text.as_bytes()),
        None => emit(text),
    }
}

/// Writes `text` to standard output (a closed pipe is reported as an I/O error, which `main`
/// ends quietly).
pub(crate) fn emit(text: &str) -> Result<()> {
    let mut so = std::io::stdout().lock();
    so.write_all(text.as_bytes())?;
    so.flush()?;
    Ok(())
}
