//! Conversions at the boundary: numpy arrays in and out, JSON and TOML values to Python objects
//! and back.

use numpy::ndarray::Array2;
use numpy::{PyArray1, PyArray2, PyReadonlyArray1};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

/// A 1-D float array (copied from a slice).
pub fn vec1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A row-major `rows × cols` float array that takes ownership of `values` (no copy).
pub fn mat<'py>(
    py: Python<'py>,
    rows: usize,
    cols: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let a = Array2::from_shape_vec((rows, cols), values)
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(e.to_string()))?;
    Ok(PyArray2::from_owned_array(py, a))
}

/// A dense nalgebra matrix as a 2-D array.
pub fn dmat<'py>(
    py: Python<'py>,
    m: &nalgebra::DMatrix<f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (r, c) = m.shape();
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    mat(py, r, c, v)
}

/// Calls `f` with the values of a 1-D float sequence: a contiguous float64 numpy array is read in
/// place, anything else (a list, an array of another type) is converted first.
pub fn with_slice<R>(obj: &Bound<'_, PyAny>, f: impl FnOnce(&[f64]) -> R) -> PyResult<R> {
    if let Ok(a) = obj.extract::<PyReadonlyArray1<'_, f64>>()
        && let Ok(s) = a.as_slice()
    {
        return Ok(f(s));
    }
    let v: Vec<f64> = obj.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "expected a 1-D sequence of numbers, got {}",
            obj.get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })?;
    Ok(f(&v))
}

/// A 1-D float sequence as a vector.
pub fn to_vec(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    with_slice(obj, <[f64]>::to_vec)
}

/// A square or rectangular matrix (nested sequences or a 2-D array) as nalgebra's `DMatrix`.
pub fn to_dmat(obj: &Bound<'_, PyAny>, what: &str) -> PyResult<nalgebra::DMatrix<f64>> {
    let rows: Vec<Vec<f64>> = obj
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be a 2-D array of numbers")))?;
    let r = rows.len();
    let c = rows.first().map_or(0, Vec::len);
    if let Some((i, row)) = rows.iter().enumerate().find(|(_, row)| row.len() != c) {
        return Err(pyo3::exceptions::PyValueError::new_err(format!(
            "{what} is ragged: row {i} has {} entries where row 0 has {c}",
            row.len()
        )));
    }
    Ok(nalgebra::DMatrix::from_fn(r, c, |i, j| rows[i][j]))
}

/// A JSON value as a Python object (objects as dicts, arrays as lists, null as None).
pub fn json_to_py(py: Python<'_>, v: &serde_json::Value) -> PyResult<Py<PyAny>> {
    use serde_json::Value as J;
    Ok(match v {
        J::Null => py.None(),
        J::Bool(b) => b.into_py_any(py)?,
        J::Number(n) => match (n.as_i64(), n.as_f64()) {
            (Some(i), _) => i.into_py_any(py)?,
            (None, Some(f)) => f.into_py_any(py)?,
            (None, None) => py.None(),
        },
        J::String(s) => s.into_py_any(py)?,
        J::Array(a) => {
            let items = a
                .iter()
                .map(|x| json_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        J::Object(o) => {
            let d = PyDict::new(py);
            for (k, x) in o {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// A TOML value as a Python object (tables as dicts, arrays as lists).
pub fn toml_to_py(py: Python<'_>, v: &toml::Value) -> PyResult<Py<PyAny>> {
    use toml::Value as T;
    Ok(match v {
        T::String(s) => s.into_py_any(py)?,
        T::Integer(i) => i.into_py_any(py)?,
        T::Float(f) => f.into_py_any(py)?,
        T::Boolean(b) => b.into_py_any(py)?,
        T::Datetime(d) => d.to_string().into_py_any(py)?,
        T::Array(a) => {
            let items = a
                .iter()
                .map(|x| toml_to_py(py, x))
                .collect::<PyResult<Vec<_>>>()?;
            PyList::new(py, items)?.into_any().unbind()
        }
        T::Table(t) => {
            let d = PyDict::new(py);
            for (k, x) in t {
                d.set_item(k, toml_to_py(py, x)?)?;
            }
            d.into_any().unbind()
        }
    })
}

/// A Python object as a TOML value: bool, int, float, str, sequences (lists, tuples, numpy
/// arrays) and dicts with string keys.
pub fn py_to_toml(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<toml::Value> {
    use toml::Value as T;
    if obj.is_instance_of::<PyBool>() {
        return Ok(T::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<PyInt>() {
        return Ok(T::Integer(obj.extract()?));
    }
    if obj.is_instance_of::<PyFloat>() {
        return Ok(T::Float(obj.extract()?));
    }
    if obj.is_instance_of::<PyString>() {
        return Ok(T::String(obj.extract()?));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut t = toml::map::Map::new();
        for (k, v) in d.iter() {
            let k: String = k
                .extract()
                .map_err(|_| PyTypeError::new_err(format!("{path}: table keys must be strings")))?;
            let sub = format!("{path}.{k}");
            t.insert(k, py_to_toml(&v, &sub)?);
        }
        return Ok(T::Table(t));
    }
    // numpy scalars and arrays, lists and tuples.
    if obj.hasattr("tolist")? {
        let l = obj.call_method0("tolist")?;
        if !l.is(obj) {
            return py_to_toml(&l, path);
        }
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, x)| py_to_toml(&x?, &format!("{path}[{i}]")))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(T::Array(items));
    }
    Err(PyTypeError::new_err(format!(
        "{path}: cannot store a value of type {} in a scenario (use a number, a string, a bool, \
         a list or a dict)",
        obj.get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_default()
    )))
}
