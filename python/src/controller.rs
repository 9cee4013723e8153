//! `aiauv.Controller`: the deployable controller component of a scenario, for a user's own loop.

use crate::convert::{to_vec, vec1, with_slice};
use crate::errors;
use crate::game::PyGameController;
use crate::scenario::scenario_arg;
use aiauv_control::{ControlError, Controller, Measurement, ObstacleState};
use aiauv_sim::World;
use aiauv_sim::closed_loop::SimPlant;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Why a controller could not be built.
enum BuildError {
    Run(aiauv_sim::RunError),
    Control(ControlError),
    Model(aiauv_model::ModelError),
}

impl From<BuildError> for PyErr {
    fn from(e: BuildError) -> Self {
        match e {
            BuildError::Run(e) => errors::run(e),
            BuildError::Control(e) => errors::control(e),
            BuildError::Model(e) => errors::model(e),
        }
    }
}

type Built = (Controller, SimPlant, World, Vec<f64>, Vec<f64>, Vec<f64>);

fn build(s: &aiauv_sim::Scenario, xi0: Option<Vec<f64>>) -> Result<Built, BuildError> {
    let mut prep =
        aiauv_sim::prepare(s).map_err(|e| BuildError::Run(aiauv_sim::RunError::Scenario(e)))?;
    let xi0 = match xi0 {
        Some(x) => x,
        None => {
            aiauv_sim::initial_xi(&mut prep)
                .map_err(|e| BuildError::Run(aiauv_sim::RunError::Search(e)))?
                .0
        }
    };
    let ctrl = aiauv_sim::controller_for(&prep, &xi0).map_err(BuildError::Control)?;
    let plant =
        SimPlant::new(&prep.plant, &prep.vehicle, &prep.q_d0()).map_err(BuildError::Model)?;
    let y0 = plant.initial(&prep.q0, &prep.qdot0);
    Ok((ctrl, plant, prep.world.clone(), xi0, y0, prep.q0.clone()))
}

/// The mixed H2/H∞ controller of a scenario as a component: built once, then called every
/// `dt` seconds with what the vehicle measures; it returns the joint torques of the feedback
/// linearisation (41) (joint accelerations when the scenario's plant is the double integrator)
/// and advances its extension state ξ over `dt`.
///
/// `Controller(scenario)` searches ξ(0) as `run()` would (the GIL is released meanwhile);
/// `Controller(scenario, xi0=...)` takes it as given. The call period is
/// `1 / simulation.controller_rate` (or `simulation.dt_out` when the rate is unset).
///
/// Measurements: `update(t, state)` takes the state vector of `aiauv.Plant` for the same
/// scenario (`[p(3), quaternion(4), q(n), base twist(6), q̇(n)]` on the AIAUV, `[q - q_d(0),
/// q̇]` on the double integrator); `update_measured(t, q, qdot, ...)` takes the quantities one
/// by one. The obstacles are the scenario's, where its world puts them at `t`.
#[pyclass(module = "aiauv", name = "Controller")]
#[derive(Clone)]
pub struct PyController {
    ctrl: Controller,
    plant: SimPlant,
    world: World,
    obstacles: Vec<ObstacleState>,
    xi0: Vec<f64>,
    y0: Vec<f64>,
    q0: Vec<f64>,
}

fn arr<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    vec1(py, v)
}

fn fixed<const N: usize>(
    obj: Option<&Bound<'_, PyAny>>,
    default: [f64; N],
    what: &'static str,
) -> PyResult<[f64; N]> {
    let Some(o) = obj else { return Ok(default) };
    let v = to_vec(o)?;
    v.as_slice().try_into().map_err(|_| {
        errors::control(ControlError::WrongLength {
            what,
            expected: N,
            found: v.len(),
        })
    })
}

#[pymethods]
impl PyController {
    #[new]
    #[pyo3(signature = (scenario, xi0 = None))]
    fn new(
        py: Python<'_>,
        scenario: &Bound<'_, PyAny>,
        xi0: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let xi0 = xi0.map(to_vec).transpose()?;
        let (ctrl, plant, world, xi0, y0, q0) = py.detach(move || build(&s, xi0))?;
        Ok(Self {
            obstacles: world.state_buffer(),
            ctrl,
            plant,
            world,
            xi0,
            y0,
            q0,
        })
    }

    /// One control period at time `t` with the plant state `state` (the layout of
    /// `aiauv.Plant.state_names`): returns the command (N·m, or rad/s² on the double
    /// integrator) and advances ξ by `dt`. Raises `ControlError` (wrong length, non-finite
    /// value, a pole of the weights), `DesignError` or `ModelError`; ξ is unchanged then.
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        state: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let dim = self.plant.dim();
        let Self {
            ctrl,
            plant,
            world,
            obstacles,
            ..
        } = self;
        with_slice(state, |y| {
            if y.len() != dim {
                return Err(ControlError::WrongLength {
                    what: "state",
                    expected: dim,
                    found: y.len(),
                });
            }
            world.states(t, obstacles);
            let m = plant.measure(y, obstacles);
            ctrl.update(t, &m).map(|_| ())
        })?
        .map_err(errors::control)?;
        Ok(arr(py, self.ctrl.command()))
    }

    /// One control period from the measured quantities: joint angles `q` and rates `qdot`
    /// (n each), base position (m), attitude (unit quaternion `[w, x, y, z]`) and twist `(v, ω)`
    /// in base coordinates (defaults: at the origin, level, at rest).
    #[pyo3(signature = (t, q, qdot, base_position = None, base_orientation = None, base_twist = None))]
    fn update_measured<'py>(
        &mut self,
        py: Python<'py>,
        t: f64,
        q: &Bound<'py, PyAny>,
        qdot: &Bound<'py, PyAny>,
        base_position: Option<&Bound<'py, PyAny>>,
        base_orientation: Option<&Bound<'py, PyAny>>,
        base_twist: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let (q, qdot) = (to_vec(q)?, to_vec(qdot)?);
        let p = fixed(base_position, [0.0; 3], "base_position")?;
        let o = fixed(base_orientation, [1.0, 0.0, 0.0, 0.0], "base_orientation")?;
        let tw = fixed(base_twist, [0.0; 6], "base_twist")?;
        self.world.states(t, &mut self.obstacles);
        let m = Measurement {
            q: &q,
            qdot: &qdot,
            base_position: p,
            base_orientation: o,
            base_twist: tw,
            obstacles: &self.obstacles,
        };
        self.ctrl.update(t, &m).map_err(errors::control)?;
        Ok(arr(py, self.ctrl.command()))
    }

    /// An independent copy (its own ξ and telemetry).
    fn copy(&self) -> Self {
        self.clone()
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    /// Benchmark helper: seconds per `update` call when `count` calls at `t0 + k dt` with the
    /// fixed state `state` run inside Rust (no Python in the loop), for comparison with the
    /// same calls made from Python. Raises as `update` does.
    fn _time_updates(&mut self, t0: f64, state: &Bound<'_, PyAny>, count: usize) -> PyResult<f64> {
        let y = to_vec(state)?;
        if y.len() != self.plant.dim() {
            return Err(errors::control(ControlError::WrongLength {
                what: "state",
                expected: self.plant.dim(),
                found: y.len(),
            }));
        }
        let dt = self.ctrl.dt();
        let start = std::time::Instant::now();
        for k in 0..count {
            let t = t0 + k as f64 * dt;
            self.world.states(t, &mut self.obstacles);
            let m = self.plant.measure(&y, &self.obstacles);
            self.ctrl.update(t, &m).map_err(errors::control)?;
        }
        Ok(start.elapsed().as_secs_f64() / count.max(1) as f64)
    }

    /// The plant state at t = 0 of the scenario (`q(0)`, `q̇(0)`, base at the origin, level).
    fn initial_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.y0)
    }

    /// The HJI certificate (10) at the state and ξ of the last call: `hji1` (≥ 0 required),
    /// `hji2` (≤ 0 required), their printed forms, the values `v1`, `v2`, and `h1_sq`, `h2_sq`.
    fn certificate<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.ctrl.certificate().map_err(errors::control)?;
        crate::certificate::to_dict(py, &c)
    }

    /// The barrier margins at the configuration of the last call: `pair_clearance` (m, one per
    /// collision pair), `pair_pole` (`d_ij - ρ_ij²`), `obstacle_clearance` (m, obstacle-major
    /// over the links).
    fn margins<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let m = self.ctrl.margins();
        let d = PyDict::new(py);
        d.set_item("pair_clearance", arr(py, &m.pair_clearance))?;
        d.set_item("pair_pole", arr(py, &m.pair_pole))?;
        d.set_item("obstacle_clearance", arr(py, &m.obstacle_clearance))?;
        Ok(d)
    }

    /// Replaces ξ (a reset). Raises `ControlError` unless it has 2n entries.
    fn set_xi(&mut self, xi: &Bound<'_, PyAny>) -> PyResult<()> {
        with_slice(xi, |x| self.ctrl.set_xi(x))?.map_err(errors::control)
    }

    /// A copy of the game controller (design, the barrier weights as of the last call).
    fn game(&self) -> PyGameController {
        PyGameController::barrier(self.ctrl.game().clone())
    }

    /// The command of the last call.
    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.command())
    }
    /// The thruster forces of the last call (N): the nominal ones, or those the safety filter
    /// chose when the thrusters are its inputs (empty on a double integrator).
    #[getter]
    fn thrust<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.thrust())
    }
    /// `u*` (12) of the last call.
    #[getter]
    fn u_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.u_star())
    }
    /// `w*` (12), the worst-case disturbance, of the last call.
    #[getter]
    fn w_star<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.w_star())
    }
    /// The input applied: `u*` after the safety filter (`u*` without one).
    #[getter]
    fn u_applied<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.u_applied())
    }
    /// The virtual input `v = u (+ w*) + q̈_d` of the last call.
    #[getter]
    fn virtual_input<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.virtual_input())
    }
    /// ξ now (after the last call: advanced by `dt`).
    #[getter]
    fn xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.xi())
    }
    /// ξ(0) this controller started from.
    #[getter]
    fn xi0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.xi0)
    }
    /// The ξ at which the last call was evaluated.
    #[getter]
    fn xi_evaluated<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.xi_evaluated())
    }
    /// `ξ̇` (11) of the last call.
    #[getter]
    fn xi_dot<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.xi_dot())
    }
    /// The error state `x = [q - q_d; q̇ - q̇_d]` of the last call.
    #[getter]
    fn error_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.error_state())
    }
    /// The reference `q_d` of the last call.
    #[getter]
    fn q_desired<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, self.ctrl.q_desired())
    }
    /// `q(0)` of the scenario.
    #[getter]
    fn q_initial<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        arr(py, &self.q0)
    }
    /// Time of the last call (s).
    #[getter]
    fn time(&self) -> f64 {
        self.ctrl.time()
    }
    /// The call period `dt` (s).
    #[getter]
    fn dt(&self) -> f64 {
        self.ctrl.dt()
    }
    /// Number of joints.
    #[getter]
    fn n(&self) -> usize {
        self.ctrl.n()
    }
    /// Length of the state vector `update` takes.
    #[getter]
    fn state_dim(&self) -> usize {
        self.plant.dim()
    }
    /// Whether the command is a joint torque through (41) (else a joint acceleration).
    #[getter]
    fn drives_torques(&self) -> bool {
        self.ctrl.drives_torques()
    }

    fn __repr__(&self) -> String {
        format!(
            "Controller(n={}, dt={}, {})",
            self.ctrl.n(),
            self.ctrl.dt(),
            if self.ctrl.drives_torques() {
                "torques"
            } else {
                "accelerations"
            }
        )
    }
}
