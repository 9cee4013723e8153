//! `aiauv.Scenario`: a scenario as the CLI reads it (TOML), with field access by dotted path.

use crate::convert::{py_to_toml, toml_to_py};
use crate::errors;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;

/// One step of a field path: a table key or an array index.
use aiauv_study::sweep::Segment as Step;

/// `plant.inertia_estimate`, `goal.q_initial[2]`, `vehicle.thrusters[0].max_force`: parsed by
/// the sweep's [`aiauv_study::sweep::FieldPath`], the one reader of field paths.
fn parse_path(path: &str) -> PyResult<Vec<Step>> {
    aiauv_study::sweep::FieldPath::parse(path)
        .map(|p| p.segments().to_vec())
        .map_err(|e| errors::scenario(format!("malformed field path: {e}")))
}

fn shown(steps: &[Step]) -> String {
    let mut s = String::new();
    for st in steps {
        match st {
            Step::Key(k) if s.is_empty() => s.push_str(k),
            Step::Key(k) => {
                s.push('.');
                s.push_str(k);
            }
            Step::Index(i) => s.push_str(&format!("[{i}]")),
        }
    }
    if s.is_empty() {
        "the scenario".into()
    } else {
        s
    }
}

fn keys(t: &toml::Table) -> String {
    t.keys().map(String::as_str).collect::<Vec<_>>().join(", ")
}

/// The value at `steps`, or why there is none.
fn lookup<'a>(root: &'a toml::Value, steps: &[Step]) -> Result<&'a toml::Value, String> {
    let mut v = root;
    for (k, st) in steps.iter().enumerate() {
        let here = shown(&steps[..k]);
        v = match (st, v) {
            (Step::Key(key), toml::Value::Table(t)) => t.get(key).ok_or_else(|| {
                format!(
                    "{here} has no value {key:?} (its fields with a value: {}; an optional \
                     field that is unset has none)",
                    keys(t)
                )
            })?,
            (Step::Index(i), toml::Value::Array(a)) => a.get(*i).ok_or_else(|| {
                format!("{here} has {} entries; index {i} is out of range", a.len())
            })?,
            (Step::Key(key), _) => {
                return Err(format!("{here} is not a table (asked for {key:?})"));
            }
            (Step::Index(i), _) => return Err(format!("{here} is not an array (asked for [{i}])")),
        };
    }
    Ok(v)
}

/// Stores `value` at `steps` (a missing table key is added; `None` removes it).
fn store(root: &mut toml::Value, steps: &[Step], value: Option<toml::Value>) -> Result<(), String> {
    let (last, parents) = steps.split_last().ok_or("an empty path names no field")?;
    let mut v = root;
    for (k, st) in parents.iter().enumerate() {
        let here = shown(&steps[..k]);
        v = match (st, v) {
            (Step::Key(key), toml::Value::Table(t)) => {
                let known = keys(t);
                t.get_mut(key).ok_or_else(|| {
                    format!("{here} has no table {key:?} (its fields with a value: {known})")
                })?
            }
            (Step::Index(i), toml::Value::Array(a)) => {
                let n = a.len();
                a.get_mut(*i)
                    .ok_or_else(|| format!("{here} has {n} entries; index {i} is out of range"))?
            }
            (Step::Key(key), _) => {
                return Err(format!("{here} is not a table (asked for {key:?})"));
            }
            (Step::Index(i), _) => return Err(format!("{here} is not an array (asked for [{i}])")),
        };
    }
    let here = shown(parents);
    match (last, v, value) {
        (Step::Key(key), toml::Value::Table(t), Some(x)) => {
            t.insert(key.clone(), x);
        }
        (Step::Key(key), toml::Value::Table(t), None) => {
            t.remove(key);
        }
        (Step::Index(i), toml::Value::Array(a), Some(x)) => {
            let n = a.len();
            *a.get_mut(*i)
                .ok_or_else(|| format!("{here} has {n} entries; index {i} is out of range"))? = x;
        }
        (Step::Index(_), toml::Value::Array(_), None) => {
            return Err(format!("an entry of the array {here} cannot be unset"));
        }
        (Step::Key(key), _, _) => return Err(format!("{here} is not a table (asked for {key:?})")),
        (Step::Index(i), _, _) => return Err(format!("{here} is not an array (asked for [{i}])")),
    }
    Ok(())
}

/// A simulation scenario: the vehicle, goal, barriers, weights, controller design, ξ(0) choice,
/// plant and simulation settings — the TOML file the CLI runs.
///
/// Fields are read and written by dotted path (`s.get("controller.gamma")`,
/// `s.set("plant.inertia_estimate", 0.7)`, `s.set("goal.q_initial[0]", 0.5)`). `set` checks
/// the field name and type at once; value ranges are checked by `validate()` and `run()`,
/// which report every problem with its field and valid range.
#[pyclass(module = "aiauv", name = "Scenario", eq, from_py_object)]
#[derive(Debug, Clone, PartialEq)]
pub struct PyScenario {
    pub inner: aiauv_sim::Scenario,
}

#[pymethods]
impl PyScenario {
    /// A built-in scenario by name (see `Scenario.builtins()`).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Self> {
        aiauv_sim::Scenario::builtin(name)
            .map(|inner| Self { inner })
            .ok_or_else(|| {
                errors::scenario(aiauv_sim::ScenarioError::Unknown {
                    name: name.to_string(),
                    builtins: aiauv_sim::BUILTIN.join(", "),
                })
            })
    }

    /// The names of the built-in scenarios.
    #[staticmethod]
    fn builtins() -> Vec<&'static str> {
        aiauv_sim::BUILTIN.to_vec()
    }

    /// A scenario from TOML text (the format of `aiauv show`).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        aiauv_sim::Scenario::from_toml(text)
            .map(|inner| Self { inner })
            .map_err(errors::scenario)
    }

    /// A scenario from a TOML file.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            let msg = format!("cannot read {}: {e}", path.display());
            if e.kind() == std::io::ErrorKind::NotFound {
                PyFileNotFoundError::new_err(msg)
            } else {
                PyOSError::new_err(msg)
            }
        })?;
        Self::from_toml(&text)
    }

    /// The complete TOML of the scenario (`Scenario.from_toml` reads it back unchanged).
    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    /// The scenario as nested dicts and lists (the structure of its TOML).
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        toml_to_py(py, &self.value()?)
    }

    /// The value at a dotted field path, e.g. `"controller.gamma"` or `"goal.q_initial[2]"`.
    /// An optional field that is unset has no value: then `default` is returned if given, and
    /// `ScenarioError` is raised otherwise.
    #[pyo3(signature = (path, *default))]
    fn get(&self, py: Python<'_>, path: &str, default: &Bound<'_, PyTuple>) -> PyResult<Py<PyAny>> {
        if default.len() > 1 {
            return Err(pyo3::exceptions::PyTypeError::new_err(
                "Scenario.get(path[, default]) takes at most one default",
            ));
        }
        let steps = parse_path(path)?;
        let root = self.value()?;
        match lookup(&root, &steps) {
            Ok(v) => toml_to_py(py, v),
            Err(_) if default.len() == 1 => Ok(default.get_item(0)?.unbind()),
            Err(why) => Err(errors::scenario(format!("no field {path}: {why}"))),
        }
    }

    /// Sets the field at a dotted path (`None` unsets an optional field). The field's name and
    /// type are checked now (`ScenarioError` naming the field); its range by `validate()`.
    fn set(&mut self, path: &str, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let steps = parse_path(path)?;
        let new = if value.is_none() {
            None
        } else {
            Some(py_to_toml(value, path)?)
        };
        let mut root = self.value()?;
        store(&mut root, &steps, new)
            .map_err(|why| errors::scenario(format!("cannot set {path}: {why}")))?;
        let inner: aiauv_sim::Scenario = root.try_into().map_err(|e: toml::de::Error| {
            errors::scenario(format!(
                "cannot set {path} = {}: {}",
                value.repr().map(|r| r.to_string()).unwrap_or_default(),
                e.message()
            ))
        })?;
        self.inner = inner;
        Ok(())
    }

    /// Sets several fields at once from a dict of path → value (`s.update({"controller.gamma":
    /// 1.5})`); nothing changes if one of them is refused.
    fn update(&mut self, fields: &Bound<'_, PyDict>) -> PyResult<()> {
        let mut copy = self.clone();
        for (k, v) in fields.iter() {
            let k: String = k.extract()?;
            copy.set(&k, &v)?;
        }
        *self = copy;
        Ok(())
    }

    /// Checks every field as `run()` would; raises `ScenarioError` listing every problem found
    /// (field, value, valid range).
    fn validate(&self) -> PyResult<()> {
        aiauv_sim::prepare(&self.inner)
            .map(|_| ())
            .map_err(errors::scenario)
    }

    /// The same scenario with every barrier weight switched off (what the barriers prevent).
    fn baseline(&self) -> Self {
        Self {
            inner: self.inner.baseline(),
        }
    }

    /// A copy.
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }

    /// Scenario name.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// One-line description.
    #[getter]
    fn description(&self) -> String {
        self.inner.description.clone()
    }

    fn __repr__(&self) -> String {
        format!("Scenario({:?})", self.inner.name)
    }
}

impl PyScenario {
    fn value(&self) -> PyResult<toml::Value> {
        toml::Value::try_from(&self.inner).map_err(errors::scenario)
    }
}

/// A scenario argument: a `Scenario`, or the name of a built-in.
pub fn scenario_arg(obj: &Bound<'_, PyAny>) -> PyResult<aiauv_sim::Scenario> {
    if let Ok(s) = obj.cast::<PyScenario>() {
        return Ok(s.borrow().inner.clone());
    }
    if let Ok(name) = obj.extract::<String>() {
        return PyScenario::builtin(&name).map(|s| s.inner);
    }
    Err(pyo3::exceptions::PyTypeError::new_err(
        "expected an aiauv.Scenario or the name of a built-in scenario",
    ))
}
