//! The search for ξ(0) (Sec. IV-B; `fmincon` in the paper): the point nearest ξ_0 such that
//! HJI1 ≥ 0 and HJI2 ≤ 0 at t = 0, `ξ_q + q_d` within the physical joint limits, and the ξ
//! configuration collision-free. Solved with SLSQP; feasibility is checked here, independently
//! of the solver's status.

use crate::SearchError;
use crate::weights::BarrierWeights;
use h2hinf::GameController;
use serde::Serialize;
use std::cell::RefCell;

/// Outcome of a successful search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct XiSearch {
    /// ξ(0).
    pub xi0: Vec<f64>,
    /// `‖ξ(0) - ξ_0‖`.
    pub distance: f64,
    /// Whether ξ_0 itself was admissible (then ξ(0) = ξ_0).
    pub start_feasible: bool,
    /// Constraints active at ξ(0) (within 1e-6).
    pub binding: Vec<String>,
    /// HJI1 at t = 0.
    pub hji1: f64,
    /// HJI2 at t = 0.
    pub hji2: f64,
    /// Objective evaluations of the solver (0 if ξ_0 was admissible).
    pub evaluations: usize,
    /// The solver's own verdict, for the record.
    pub solver_status: String,
}

/// Tolerance on the HJI constraints when checking feasibility.
pub const HJI_TOL: f64 = 1e-9;

struct Problem<'a> {
    ctrl: RefCell<&'a mut GameController<BarrierWeights>>,
    x0: &'a [f64],
    lo: Vec<f64>,
    hi: Vec<f64>,
}

impl Problem<'_> {
    fn hji(&self, xi: &[f64]) -> Option<(f64, f64)> {
        let mut c = self.ctrl.borrow_mut();
        c.certify(self.x0, xi).ok().map(|h| (h.hji1, h.hji2))
    }

    /// `(name, value)` of every constraint in the form `value ≤ 0`.
    fn constraints(&self, xi: &[f64]) -> Vec<(String, f64)> {
        let (h1, h2) = self.hji(xi).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        let mut out = vec![
            ("HJI1 >= 0 at t = 0".to_string(), -h1),
            ("HJI2 <= 0 at t = 0".to_string(), h2),
        ];
        let c = self.ctrl.borrow();
        let w = c.weights();
        let n = w.q_d.len();
        for i in 0..n {
            out.push((format!("joint {} lower limit", i + 1), self.lo[i] - xi[i]));
            out.push((format!("joint {} upper limit", i + 1), xi[i] - self.hi[i]));
        }
        let q: Vec<f64> = (0..n).map(|i| xi[i] + w.q_d[i]).collect();
        let mut pose = w.chain.new_pose();
        w.chain.pose_into(&q, &mut pose);
        let mut m = vec![0.0; w.collision.pairs().len()];
        w.collision.margins(&pose, &mut m);
        for (k, pr) in w.collision.pairs().iter().enumerate() {
            out.push((
                format!("no collision of links {} and {}", pr.i + 1, pr.j + 1),
                -m[k],
            ));
        }
        out
    }
}

fn feasible(cons: &[(String, f64)]) -> bool {
    cons.iter().all(|(name, v)| {
        if name.starts_with("HJI") {
            *v <= HJI_TOL
        } else if name.starts_with("no collision") {
            *v < 0.0
        } else {
            *v <= 0.0
        }
    })
}

fn dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// Finds ξ(0) nearest to `from` for the initial error state `x0`.
///
/// # Errors
/// [`SearchError::Infeasible`] if the best point found violates a constraint.
pub fn search_xi0(
    ctrl: &mut GameController<BarrierWeights>,
    x0: &[f64],
    from: &[f64],
    physical_limit: &[f64],
    max_evaluations: usize,
) -> Result<XiSearch, SearchError> {
    let n = ctrl.n();
    let q_d = ctrl.weights().q_d.clone();
    let lo: Vec<f64> = (0..n).map(|i| -physical_limit[i] - q_d[i]).collect();
    let hi: Vec<f64> = (0..n).map(|i| physical_limit[i] - q_d[i]).collect();
    let prob = Problem {
        ctrl: RefCell::new(ctrl),
        x0,
        lo,
        hi,
    };
    let finish = |xi: Vec<f64>, start_feasible: bool, evaluations: usize, status: String| {
        let cons = prob.constraints(&xi);
        if !feasible(&cons) {
            let violated = cons
                .iter()
                .filter(|(name, v)| !feasible(&[(name.clone(), *v)]))
                .map(|(name, v)| format!("{name} (by {v:.3e})"))
                .collect();
            return Err(SearchError::Infeasible {
                distance: dist(&xi, from),
                violated,
                evaluations,
            });
        }
        let binding = cons
            .iter()
            .filter(|(_, v)| v.abs() <= 1e-6)
            .map(|(n, _)| n.clone())
            .collect();
        let (hji1, hji2) = prob.hji(&xi).expect("feasible point evaluates");
        Ok(XiSearch {
            distance: dist(&xi, from),
            xi0: xi,
            start_feasible,
            binding,
            hji1,
            hji2,
            evaluations,
            solver_status: status,
        })
    };
    if feasible(&prob.constraints(from)) {
        return finish(
            from.to_vec(),
            true,
            0,
            "xi_0 admissible: no solve needed".into(),
        );
    }
    // SLSQP on ‖ξ - ξ_0‖², constraints c(ξ) ≤ 0 with central-difference gradients.
    let m = 2 * n;
    let mut bounds = vec![(-1e9, 1e9); m];
    for i in 0..n {
        bounds[i] = (prob.lo[i], prob.hi[i]);
    }
    let start: Vec<f64> = (0..m)
        .map(|i| from[i].clamp(bounds[i].0, bounds[i].1))
        .collect();
    let evals = std::cell::Cell::new(0usize);
    let objective = |xi: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
        evals.set(evals.get() + 1);
        if let Some(g) = grad {
            for i in 0..m {
                g[i] = 2.0 * (xi[i] - from[i]);
            }
        }
        xi.iter()
            .zip(from)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
    };
    let ncons = 2 + prob.ctrl.borrow().weights().collision.pairs().len();
    // Constraint k of the non-bound list: 0 = HJI1, 1 = HJI2, 2.. = collision pairs.
    let value = |k: usize, xi: &[f64]| -> f64 {
        let cons = prob.constraints(xi);
        let v = if k < 2 {
            cons[k].1
        } else {
            cons[2 + 2 * n + (k - 2)].1
        };
        if v.is_finite() { v } else { 1e6 }
    };
    let make = |k: usize| {
        let value = &value;
        move |xi: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
            if let Some(g) = grad {
                let mut z = xi.to_vec();
                for i in 0..m {
                    let h = 1e-6 * (1.0 + xi[i].abs());
                    z[i] = xi[i] + h;
                    let fp = value(k, &z);
                    z[i] = xi[i] - h;
                    let fm = value(k, &z);
                    z[i] = xi[i];
                    g[i] = (fp - fm) / (2.0 * h);
                }
            }
            value(k, xi)
        }
    };
    let closures: Vec<_> = (0..ncons).map(make).collect();
    let cons: Vec<&dyn slsqp::Func<()>> =
        closures.iter().map(|c| c as &dyn slsqp::Func<()>).collect();
    let tols = slsqp::StopTols {
        ftol_abs: 1e-14,
        xtol_abs: vec![1e-12; m],
        ..Default::default()
    };
    let (status, x) = match slsqp::minimize(
        objective,
        &start,
        &bounds,
        &cons,
        (),
        max_evaluations,
        Some(tols),
    ) {
        Ok((s, x, _)) => (format!("{s:?}"), x),
        Err((s, x, _)) => (format!("{s:?}"), x),
    };
    let x: Vec<f64> = (0..m)
        .map(|i| x[i].clamp(bounds[i].0, bounds[i].1))
        .collect();
    finish(x, false, evals.get(), status)
}
