//! `aiauv.h2hinf`: the game controller of Sec. II alone (it knows no robot): the design and
//! its validation, P̄(ξ) of Lemma 1, the strategies u*, w* (12), ξ̇ (11) and the HJI
//! certificate (10) at a state.

use crate::convert::{dmat, to_dmat, vec1, with_slice};
use crate::errors;
use crate::scenario::scenario_arg;
use aiauv_control::BarrierWeights;
use h2hinf::{BlockDiag, ConstantWeights, Design, GameController, H2HinfError, WeightBlocks};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The design constants of the game: γ, b1, b2, κ, R1, R2 (each 2n × 2n), validated on
/// construction against Lemma 1 (γ > 2/√3, eq. (24)) and Theorem 1 (R1 > 0, R2 > 0,
/// R2 > R1, R_i(R1 + R2) + (R1 + R2)R_i > 0). Raises `DesignError` naming the failed condition.
#[pyclass(module = "aiauv.h2hinf", name = "Design", frozen, from_py_object)]
#[derive(Debug, Clone)]
pub struct PyDesign {
    inner: Design,
}

#[pymethods]
impl PyDesign {
    #[new]
    fn new(
        n: usize,
        gamma: f64,
        b1: f64,
        b2: f64,
        kappa: f64,
        r1: &Bound<'_, PyAny>,
        r2: &Bound<'_, PyAny>,
    ) -> PyResult<Self> {
        let (r1, r2) = (to_dmat(r1, "r1")?, to_dmat(r2, "r2")?);
        Design::new(n, gamma, b1, b2, kappa, r1, r2)
            .map(|inner| Self { inner })
            .map_err(errors::design)
    }

    /// The design of a scenario's `[controller]` section.
    #[staticmethod]
    fn from_scenario(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let p = aiauv_sim::prepare(&s).map_err(errors::scenario)?;
        Ok(Self {
            inner: p.game.design().clone(),
        })
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        self.inner.n()
    }
    /// γ.
    #[getter]
    fn gamma(&self) -> f64 {
        self.inner.gamma()
    }
    /// b1.
    #[getter]
    fn b1(&self) -> f64 {
        self.inner.b1()
    }
    /// b2.
    #[getter]
    fn b2(&self) -> f64 {
        self.inner.b2()
    }
    /// κ of (11).
    #[getter]
    fn kappa(&self) -> f64 {
        self.inner.kappa()
    }
    /// `k = 1 + γ² - √(1 + γ⁴)` (23).
    #[getter]
    fn k(&self) -> f64 {
        self.inner.k()
    }
    /// `a = 1 / (1 - 2k/γ²)`.
    #[getter]
    fn a(&self) -> f64 {
        self.inner.a()
    }
    /// R1.
    #[getter]
    fn r1<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        dmat(py, self.inner.r1())
    }
    /// R2.
    #[getter]
    fn r2<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, numpy::PyArray2<f64>>> {
        dmat(py, self.inner.r2())
    }

    fn __repr__(&self) -> String {
        let d = &self.inner;
        format!(
            "Design(n={}, gamma={}, b1={}, b2={}, kappa={})",
            d.n(),
            d.gamma(),
            d.b1(),
            d.b2(),
            d.kappa()
        )
    }
}

#[derive(Debug, Clone)]
enum Game {
    Constant(Box<GameController<ConstantWeights>>),
    Barrier(Box<GameController<BarrierWeights>>),
}

macro_rules! with_game {
    ($inner:expr, $g:ident => $body:expr) => {
        match $inner {
            Game::Constant($g) => $body,
            Game::Barrier($g) => $body,
        }
    };
}

/// The mixed H2/H∞ game controller of Theorem 1 for the double integrator (13), with the
/// algebraic P̄ solution of Lemma 1.
///
/// `GameController(design, q1, q2)` takes constant weights `Q1`, `Q2` (2n × 2n, each n × n
/// block diagonal); `GameController.from_scenario(s)` takes the scenario's state-dependent
/// barrier weights (46) (at t = 0). States are `x = [q̃; q̇]`, extensions ξ, both of length 2n.
#[pyclass(module = "aiauv.h2hinf", name = "GameController")]
pub struct PyGameController {
    inner: Game,
}

impl PyGameController {
    /// Wraps a controller over barrier weights.
    pub fn barrier(g: GameController<BarrierWeights>) -> Self {
        Self {
            inner: Game::Barrier(Box::new(g)),
        }
    }

    fn eval(&mut self, x: &Bound<'_, PyAny>, xi: &Bound<'_, PyAny>) -> PyResult<()> {
        let xi = crate::convert::to_vec(xi)?;
        with_slice(x, |x| with_game!(&mut self.inner, g => g.evaluate(x, &xi)))?
            .map_err(errors::design)
    }
}

fn weights_dict<'py>(py: Python<'py>, w: &WeightBlocks) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q1", dmat(py, &w.q1.to_dense())?)?;
    d.set_item("q2", dmat(py, &w.q2.to_dense())?)?;
    Ok(d)
}

#[pymethods]
impl PyGameController {
    #[new]
    fn new(design: PyDesign, q1: &Bound<'_, PyAny>, q2: &Bound<'_, PyAny>) -> PyResult<Self> {
        let q1 = BlockDiag::from_dense("Q1", &to_dmat(q1, "q1")?).map_err(errors::design)?;
        let q2 = BlockDiag::from_dense("Q2", &to_dmat(q2, "q2")?).map_err(errors::design)?;
        if q1.n() != q2.n() {
            return Err(errors::design(H2HinfError::DimensionMismatch {
                what: "Q2 (joints)",
                expected: q1.n(),
                found: q2.n(),
            }));
        }
        let w = ConstantWeights(WeightBlocks { q1, q2 });
        GameController::new(design.inner, w)
            .map(|g| Self {
                inner: Game::Constant(Box::new(g)),
            })
            .map_err(errors::design)
    }

    /// The game controller of a scenario: its design and barrier weights (at t = 0).
    #[staticmethod]
    fn from_scenario(scenario: &Bound<'_, PyAny>) -> PyResult<Self> {
        let s = scenario_arg(scenario)?;
        let p = aiauv_sim::prepare(&s).map_err(errors::scenario)?;
        Ok(Self::barrier(p.game))
    }

    /// `{u, w, xi_dot}`: the strategies u*, w* (12) and ξ̇ (11) at `(x, ξ)`. Raises
    /// `DesignError` for wrong lengths or weights Lemma 1 cannot use (ξ on a pole of a
    /// barrier weight).
    fn evaluate<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        self.eval(x, xi)?;
        let d = PyDict::new(py);
        with_game!(&self.inner, g => {
            d.set_item("u", vec1(py, g.u()))?;
            d.set_item("w", vec1(py, g.w()))?;
            d.set_item("xi_dot", vec1(py, g.xi_dot()))?;
        });
        Ok(d)
    }

    /// u* (12) at `(x, ξ)`: the controller's strategy.
    fn u_star<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.eval(x, xi)?;
        Ok(with_game!(&self.inner, g => vec1(py, g.u())))
    }

    /// w* (12) at `(x, ξ)`: the worst-case disturbance.
    fn w_star<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.eval(x, xi)?;
        Ok(with_game!(&self.inner, g => vec1(py, g.w())))
    }

    /// ξ̇ (11) at `(x, ξ)`.
    fn xi_dot<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.eval(x, xi)?;
        Ok(with_game!(&self.inner, g => vec1(py, g.xi_dot())))
    }

    /// The HJI certificate (10) at `(x, ξ)`: `hji1` (≥ 0 required), `hji2` (≤ 0 required),
    /// their printed forms, the values `v1`, `v2` (9), and `h1_sq`, `h2_sq`.
    fn certificate<'py>(
        &mut self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let xi = crate::convert::to_vec(xi)?;
        let c = with_slice(x, |x| with_game!(&mut self.inner, g => g.certify(x, &xi)))?
            .map_err(errors::design)?;
        crate::certificate::to_dict(py, &c)
    }

    /// `(V1, V2)` of (9) at `(x, ξ)`.
    fn values(&mut self, x: &Bound<'_, PyAny>, xi: &Bound<'_, PyAny>) -> PyResult<(f64, f64)> {
        let xi = crate::convert::to_vec(xi)?;
        with_slice(x, |x| with_game!(&mut self.inner, g => g.values(x, &xi)))?
            .map_err(errors::design)
    }

    /// The algebraic solution P̄(ξ) of Lemma 1 at the weights at ξ: `{p1, p2, sigma1, sigma2,
    /// residual_16a, residual_16b}` (P1 < 0, P2 > 0; the residuals of the matrix equations (16)
    /// vanish to rounding).
    fn pbar<'py>(
        &mut self,
        py: Python<'py>,
        xi: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let xi = crate::convert::to_vec(xi)?;
        let n2 = 2 * self.n();
        if xi.len() != n2 {
            return Err(errors::design(H2HinfError::DimensionMismatch {
                what: "xi",
                expected: n2,
                found: xi.len(),
            }));
        }
        let (p, w, design) = with_game!(&mut self.inner, g => {
            let p = g.pbar_at(&xi);
            (p, g.weights_at(&xi), g.design().clone())
        });
        let (ra, rb) = p.residuals_eq16(&design, &w);
        let d = PyDict::new(py);
        d.set_item("p1", dmat(py, &p.p1)?)?;
        d.set_item("p2", dmat(py, &p.p2)?)?;
        d.set_item("sigma1", dmat(py, &p.sigma1)?)?;
        d.set_item("sigma2", dmat(py, &p.sigma2)?)?;
        d.set_item("residual_16a", dmat(py, &ra)?)?;
        d.set_item("residual_16b", dmat(py, &rb)?)?;
        Ok(d)
    }

    /// The weights `{q1, q2}` (dense 2n × 2n) at the state `x`.
    fn weights_at<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let x = crate::convert::to_vec(x)?;
        let n2 = 2 * self.n();
        if x.len() != n2 {
            return Err(errors::design(H2HinfError::DimensionMismatch {
                what: "x",
                expected: n2,
                found: x.len(),
            }));
        }
        let w = with_game!(&self.inner, g => g.weights_at(&x));
        weights_dict(py, &w)
    }

    /// The design.
    #[getter]
    fn design(&self) -> PyDesign {
        PyDesign {
            inner: with_game!(&self.inner, g => g.design().clone()),
        }
    }

    /// Number of joints n.
    #[getter]
    fn n(&self) -> usize {
        with_game!(&self.inner, g => g.n())
    }

    fn __repr__(&self) -> String {
        let kind = match &self.inner {
            Game::Constant(_) => "constant weights",
            Game::Barrier(_) => "barrier weights",
        };
        format!("GameController(n={}, {kind})", self.n())
    }
}
