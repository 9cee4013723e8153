//! The exception hierarchy: one Python exception per error type of the Rust crates, all under
//! `aiauv.AiauvError`, each carrying the Rust error's message (field, value, valid range).

use pyo3::exceptions::PyException;
use pyo3::prelude::*;

pyo3::create_exception!(
    aiauv,
    AiauvError,
    PyException,
    "Base class of every error raised by aiauv."
);
pyo3::create_exception!(
    aiauv,
    ScenarioError,
    AiauvError,
    "A scenario that cannot be read or run: TOML syntax, an unknown key, a wrong type, an \
     unknown field path, or invalid values (every problem is listed, with field and valid range)."
);
pyo3::create_exception!(
    aiauv,
    SearchError,
    AiauvError,
    "The search for xi(0) found no admissible point."
);
pyo3::create_exception!(
    aiauv,
    DesignError,
    AiauvError,
    "The game controller refused its design or weights (gamma, b1, b2, kappa, R1, R2, \
     Assumption 2, a weight that is not positive semidefinite)."
);
pyo3::create_exception!(
    aiauv,
    ControlError,
    AiauvError,
    "The controller component refused a measurement or a setting (wrong length, non-finite \
     value, a pole of the weights, a xi step over budget)."
);
pyo3::create_exception!(
    aiauv,
    ModelError,
    AiauvError,
    "The vehicle model refused its input (wrong length, a non-positive parameter, a mass \
     matrix that is not positive definite)."
);
pyo3::create_exception!(
    aiauv,
    SimulationError,
    AiauvError,
    "A run stopped before its final time (raised by Result.raise_for_status())."
);

pyo3::create_exception!(
    aiauv,
    SweepError,
    AiauvError,
    "A study that cannot be read or run: TOML syntax, an unknown path, a distribution that \
     reaches an invalid scenario (every problem listed), an unfinished sweep without resume, \
     a file that cannot be written."
);

/// Registers the exception types on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("AiauvError", py.get_type::<AiauvError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("SearchError", py.get_type::<SearchError>())?;
    m.add("DesignError", py.get_type::<DesignError>())?;
    m.add("ControlError", py.get_type::<ControlError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SimulationError", py.get_type::<SimulationError>())?;
    m.add("SweepError", py.get_type::<SweepError>())?;
    Ok(())
}

/// `ScenarioError` with the message of a Rust error.
pub fn scenario(e: impl std::fmt::Display) -> PyErr {
    ScenarioError::new_err(e.to_string())
}

/// `DesignError` for an error of the game controller.
pub fn design(e: h2hinf::H2HinfError) -> PyErr {
    DesignError::new_err(e.to_string())
}

/// `ModelError` for an error of the vehicle model.
pub fn model(e: aiauv_model::ModelError) -> PyErr {
    ModelError::new_err(e.to_string())
}

/// The exception of a controller error: its own type for a wrapped game or model error
/// (their messages are the same), `ControlError` otherwise.
pub fn control(e: aiauv_control::ControlError) -> PyErr {
    use aiauv_control::ControlError as E;
    match e {
        E::Game(g) => design(g),
        E::Model(m) => model(m),
        other => ControlError::new_err(other.to_string()),
    }
}

/// The exception of a failed run: an invalid scenario or a failed ξ(0) search.
pub fn run(e: aiauv_sim::RunError) -> PyErr {
    match e {
        aiauv_sim::RunError::Scenario(s) => scenario(s),
        aiauv_sim::RunError::Search(s) => SearchError::new_err(s.to_string()),
        other => AiauvError::new_err(other.to_string()),
    }
}
