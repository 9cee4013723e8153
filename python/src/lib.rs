//! # aiauv — Python bindings
//!
//! The native module `aiauv._aiauv` behind the Python package `aiauv`: scenarios, runs, the
//! controller component, the plant, the game controller and sweeps of the Rust crates, with numpy
//! arrays in and out and the crates' error messages as Python exceptions. The Python package
//! (`python/aiauv/`) re-exports it with type stubs.

mod certificate;
mod controller;
mod convert;
mod errors;
mod game;
mod plant;
mod run;
mod scenario;
mod sweep;

use pyo3::prelude::*;

#[pymodule]
fn _aiauv(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<scenario::PyScenario>()?;
    m.add_class::<run::PyRunResult>()?;
    m.add_class::<controller::PyController>()?;
    m.add_class::<plant::PyPlant>()?;
    m.add_class::<game::PyDesign>()?;
    m.add_class::<game::PyGameController>()?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add("GAMMA_BOUND", h2hinf::GAMMA_BOUND)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
