//! `aiauv.Plant`: the simulated plant of a scenario (its state layout and derivative) and the
//! vehicle's multibody model (mass matrix, forward dynamics, feedback linearisation (41)).

use crate::convert::{mat, to_vec, vec1, with_slice};
use crate::errors;
use crate::scenario::scenario_arg;
use aiauv_model::{Dynamics, Effects, FeedbackLinearisation, ModelError, Vehicle};
use aiauv_sim::closed_loop::SimPlant;
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The plant of a scenario.
///
/// - As a simulator: `initial_state()`, `derivative(state, command)` (the right-hand side the
///   Rust simulator integrates, the command held), with the state layout `state_names`.
/// - As a model of the vehicle (Sec. III-A, eq. (37)): `mass_matrix(q)`, `forward_dynamics`,
///   `bias_forces`, and `feedback_torques(v, ...)`, the joint torques (41) that give the joint
///   accelerations `v`.
///
/// `Plant(scenario, rigid=True)` switches off added mass, drag, gravity and buoyancy: rigid
/// bodies in vacuum, what a rigid-body library such as Pinocchio computes with zero gravity.
#[pyclass(module = "aiauv", name = "Plant")]
pub struct PyPlant {
    sim: SimPlant,
    dynamics: Dynamics,
    vehicle: Vehicle,
    name: String,
    model: &'static str,
    y0: Vec<f64>,
    dy: Vec<f64>,
}

fn wrong(field: &str, expected: usize, found: usize) -> PyErr {
    errors::model(ModelError::WrongLength {
        field: field.to_string(),
        expected,
        found,
    })
}

fn check(field: &str, v: &[f64], expected: usize) -> PyResult<()> {
    if v.len() != expected {
        return Err(wrong(field, expected, v.len()));
    }
    if let Some(i) = v.iter().position(|x| !x.is_finite()) {
        return Err(errors::ModelError::new_err(format!(
            "{field}[{i}] = {} is not a finite number",
            v[i]
        )));
    }
    Ok(())
}

/// A unit quaternion `[w, x, y, z]` from an optional argument (default: level).
fn quaternion(o: Option<&Bound<'_, PyAny>>) -> PyResult<[f64; 4]> {
    let Some(o) = o else {
        return Ok([1.0, 0.0, 0.0, 0.0]);
    };
    let v = to_vec(o)?;
    check("orientation", &v, 4)?;
    let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(norm > 1e-6) {
        return Err(errors::ModelError::new_err(format!(
            "orientation has norm {norm:e}; a unit quaternion [w, x, y, z] is needed"
        )));
    }
    Ok(std::array::from_fn(|k| v[k] / norm))
}

impl PyPlant {
    /// Evaluates the model at `(orientation, q, ζ)` after checking the lengths.
    fn evaluate(
        &mut self,
        q: &Bound<'_, PyAny>,
        zeta: &Bound<'_, PyAny>,
        orientation: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<()> {
        let (n, dof) = (self.dynamics.n(), self.dynamics.dof());
        let quat = quaternion(orientation)?;
        let q = to_vec(q)?;
        let zeta = to_vec(zeta)?;
        check("q", &q, n)?;
        check("zeta", &zeta, dof)?;
        self.dynamics.evaluate(&quat, &q, &zeta);
        Ok(())
    }
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (scenario, rigid = false))]
    fn new(scenario: &Bound<'_, PyAny>, rigid: bool) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let prep = aiauv_sim::prepare(&s).map_err(errors::scenario)?;
        let mut vehicle = prep.vehicle.clone();
        if rigid {
            vehicle.effects = Effects::RIGID;
        }
        let sim = SimPlant::new(&prep.plant, &vehicle, &prep.q_d0()).map_err(errors::model)?;
        let dynamics = Dynamics::new(vehicle.clone()).map_err(errors::model)?;
        let model = match prep.plant {
            aiauv_sim::PlantChoice::DoubleIntegrator => "double-integrator",
            _ => "aiauv",
        };
        let y0 = sim.initial(&prep.q0, &prep.qdot0);
        Ok(Self {
            dy: vec![0.0; sim.dim()],
            sim,
            dynamics,
            vehicle,
            name: prep.name.clone(),
            model,
            y0,
        })
    }

    /// The state at t = 0: `q(0)`, `q̇(0)` of the scenario (or those given), base at the
    /// origin, level, at rest.
    #[pyo3(signature = (q = None, qdot = None))]
    fn initial_state<'py>(
        &self,
        py: Python<'py>,
        q: Option<&Bound<'py, PyAny>>,
        qdot: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        if q.is_none() && qdot.is_none() {
            return Ok(vec1(py, &self.y0));
        }
        let n = self.sim.n();
        let q = q.map(to_vec).transpose()?.unwrap_or(vec![0.0; n]);
        let qdot = qdot.map(to_vec).transpose()?.unwrap_or(vec![0.0; n]);
        check("q", &q, n)?;
        check("qdot", &qdot, n)?;
        Ok(vec1(py, &self.sim.initial(&q, &qdot)))
    }

    /// `ẏ` of the plant in state `state` under the command `command` (joint torques in N·m on
    /// the AIAUV, saturated at `plant.torque_limit`; joint accelerations on the double
    /// integrator). `thrust` (N, one per thruster; AIAUV) sets the thruster forces, saturated at
    /// each `max_force`, for this call and the following ones (a controller's `thrust` when its
    /// filter steers the thrusters); without it the last ones set, or `plant.thrust`, apply.
    /// Raises `ModelError` for a wrong length, a state or command that is not finite, a state so
    /// large that `ẏ` overflows, or a mass matrix that is not positive definite.
    #[pyo3(signature = (state, command, thrust = None))]
    fn derivative<'py>(
        &mut self,
        py: Python<'py>,
        state: &Bound<'py, PyAny>,
        command: &Bound<'py, PyAny>,
        thrust: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (dim, n) = (self.sim.dim(), self.sim.n());
        let u = to_vec(command)?;
        if u.len() != n {
            return Err(wrong("command", n, u.len()));
        }
        if let Some(f) = thrust {
            let f = to_vec(f)?;
            let m = self.sim.applied_thrust().map_or(0, <[f64]>::len);
            if f.len() != m {
                return Err(wrong("thrust", m, f.len()));
            }
            self.sim.set_thrust(&f);
        }
        let Self { sim, dy, .. } = self;
        with_slice(state, |y| {
            if y.len() != dim {
                return Err(wrong("state", dim, y.len()));
            }
            sim.derivative_checked(y, &u, dy).map_err(errors::model)
        })??;
        Ok(vec1(py, &self.dy))
    }

    /// The joint torques applied at the last `derivative` (the command, saturated), AIAUV only.
    #[getter]
    fn applied_torques<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.sim.applied_torques().map(|t| vec1(py, t))
    }

    /// The thruster forces the plant applies (N, saturated at `max_force`), AIAUV only.
    #[getter]
    fn applied_thrust<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.sim.applied_thrust().map(|t| vec1(py, t))
    }

    /// The mass matrix `M(q)` (rigid and added mass), `(6 + n) × (6 + n)`, base twist first.
    fn mass_matrix<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (n, dof) = (self.dynamics.n(), self.dynamics.dof());
        let q = to_vec(q)?;
        check("q", &q, n)?;
        let m = self.dynamics.mass_matrix(&q).to_vec();
        mat(py, dof, dof, m)
    }

    /// Forward dynamics (37): `ζ̇ = M⁻¹ (τ - C(q,ζ)ζ - D(q,ζ)ζ - g(q, Q))` for the generalised
    /// velocity `zeta = (v, ω, q̇)` (base twist in base coordinates) and generalised force `tau`
    /// (6 + n), at base attitude `orientation` (unit quaternion `[w, x, y, z]`, default level).
    #[pyo3(signature = (q, zeta, tau, orientation = None))]
    fn forward_dynamics<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        zeta: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dof = self.dynamics.dof();
        let tau = to_vec(tau)?;
        check("tau", &tau, dof)?;
        self.evaluate(q, zeta, orientation)?;
        let mut out = vec![0.0; dof];
        self.dynamics
            .forward(&tau, &mut out)
            .map_err(errors::model)?;
        Ok(vec1(py, &out))
    }

    /// The terms of (37) at a state: `c_zeta` = `C(q,ζ)ζ`, `d_zeta` = `D(q,ζ)ζ`, `g` (gravity and
    /// buoyancy) and `mass_matrix`.
    #[pyo3(signature = (q, zeta, orientation = None))]
    fn terms<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        zeta: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.evaluate(q, zeta, orientation)?;
        let dof = self.dynamics.dof();
        let d = PyDict::new(py);
        d.set_item(
            "mass_matrix",
            mat(py, dof, dof, self.dynamics.m().to_vec())?,
        )?;
        d.set_item("c_zeta", vec1(py, self.dynamics.c_zeta()))?;
        d.set_item("d_zeta", vec1(py, self.dynamics.d_zeta()))?;
        d.set_item("g", vec1(py, self.dynamics.g()))?;
        Ok(d)
    }

    /// The joint torques (41) that give the joint accelerations `v` (n) at the state
    /// `(orientation, q, zeta)`, with the thruster forces `thrust` (one per thruster; default
    /// none), computed with the estimates `M̂ = inertia_estimate · M`, `D̂ = drag_estimate · D`
    /// (1, 1: the exact model, whose forward dynamics then return `v` as joint accelerations).
    #[pyo3(signature = (v, q, zeta, orientation = None, thrust = None, inertia_estimate = 1.0, drag_estimate = 1.0))]
    fn feedback_torques<'py>(
        &mut self,
        py: Python<'py>,
        v: &Bound<'py, PyAny>,
        q: &Bound<'py, PyAny>,
        zeta: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
        thrust: Option<&Bound<'py, PyAny>>,
        inertia_estimate: f64,
        drag_estimate: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (n, dof) = (self.dynamics.n(), self.dynamics.dof());
        let quat = quaternion(orientation)?;
        let (v, q, zeta) = (to_vec(v)?, to_vec(q)?, to_vec(zeta)?);
        check("v", &v, n)?;
        check("q", &q, n)?;
        check("zeta", &zeta, dof)?;
        let thrust = thrust.map(to_vec).transpose()?.unwrap_or_default();
        let m = self.vehicle.thrusters.len();
        if !thrust.is_empty() {
            check("thrust", &thrust, m)?;
        }
        let mut model =
            Dynamics::with_scales(self.vehicle.clone(), inertia_estimate, drag_estimate)
                .map_err(errors::model)?;
        model.evaluate(&quat, &q, &zeta);
        model.factorize().map_err(errors::model)?;
        let mut fl = FeedbackLinearisation::new(&model);
        let mut tau_q = vec![0.0; n];
        fl.torques(&mut model, &v, &thrust, &mut tau_q);
        Ok(vec1(py, &tau_q))
    }

    /// The vehicle's rigid part as URDF (links as cylinders with their inertias, revolute
    /// joints; the base is to be attached to a free-flyer joint).
    fn urdf(&self) -> String {
        aiauv_model::urdf::to_urdf(&self.vehicle, &self.name)
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.dynamics.n()
    }
    /// Degrees of freedom 6 + n.
    #[getter]
    fn dof(&self) -> usize {
        self.dynamics.dof()
    }
    /// Length of the state vector.
    #[getter]
    fn state_dim(&self) -> usize {
        self.sim.dim()
    }
    /// Names of the state components, in order.
    #[getter]
    fn state_names(&self) -> Vec<String> {
        (0..self.sim.dim())
            .map(|i| self.sim.component_name(i))
            .collect()
    }
    /// `"aiauv"` or `"double-integrator"` (the scenario's `plant.model`).
    #[getter]
    fn model(&self) -> &'static str {
        self.model
    }
    /// Number of thrusters.
    #[getter]
    fn thrusters(&self) -> usize {
        self.vehicle.thrusters.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Plant({:?}, model={}, n={}, state_dim={})",
            self.name,
            self.model,
            self.dynamics.n(),
            self.sim.dim()
        )
    }
}
