//! What is wrong with a scenario: each problem of a field, and why a scenario cannot be run.

use std::fmt;

/// One problem with one field of a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct FieldProblem {
    /// Dotted path of the field, e.g. `controller.gamma`.
    pub field: String,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for FieldProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.field, self.message)
    }
}

/// A scenario that cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The TOML could not be read into a scenario (syntax, unknown key, wrong type).
    #[error("the scenario file is not valid: {0}")]
    Parse(String),
    /// The scenario was read but some fields are invalid; every problem found is listed.
    #[error("the scenario is invalid:\n{}", list(.0))]
    Invalid(Vec<FieldProblem>),
    /// No built-in scenario and no file of that name.
    #[error("no built-in scenario or file named {name:?}; built-in scenarios: {builtins}")]
    Unknown {
        /// Name asked for.
        name: String,
        /// The built-in names.
        builtins: String,
    },
}

fn list(p: &[FieldProblem]) -> String {
    p.iter()
        .map(|p| format!("  - {p}"))
        .collect::<Vec<_>>()
        .join("\n")
}
