//! The HJI certificate (10) as a dict.

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{hji1, hji2, hji1_printed, hji2_printed, v1, v2, h1_sq, h2_sq}`.
pub fn to_dict<'py>(py: Python<'py>, c: &h2hinf::Certificate) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("hji1", c.hji1)?;
    d.set_item("hji2", c.hji2)?;
    d.set_item("hji1_printed", c.hji1_printed)?;
    d.set_item("hji2_printed", c.hji2_printed)?;
    d.set_item("v1", c.v1)?;
    d.set_item("v2", c.v2)?;
    d.set_item("h1_sq", c.h1_sq)?;
    d.set_item("h2_sq", c.h2_sq)?;
    Ok(d)
}
