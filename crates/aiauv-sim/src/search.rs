//! The search for ξ(0) (Sec. IV-B; `fmincon` in the paper): the point nearest ξ_0 such that
//! HJI1 ≥ 0 and HJI2 ≤ 0 at t = 0, `ξ_q + q_d` within the physical joint limits, and the ξ
//! configuration collision-free. Solved with SLSQP; feasibility is checked here, independently
//! of the solver's status.
//!
//! The search may also constrain a predicted run ([`Predicted`], see [`crate::predict`]): the
//! smallest margin of every barrier over a horizon must reach a required value. Forward
//! differences of the predicted margins share one prediction per point (memoised, the points of
//! one gradient integrated in parallel).

use crate::SearchError;
use crate::weights::BarrierWeights;
use h2hinf::GameController;
use serde::Serialize;
use std::cell::RefCell;
use std::collections::HashMap;

/// Constraints on the run predicted from a candidate ξ(0).
pub struct Predicted<'a> {
    /// Name of each margin.
    pub names: Vec<String>,
    /// The smallest value each margin must keep over the prediction.
    pub required: Vec<f64>,
    /// The smallest value of each margin over the run predicted from ξ(0) and, if the
    /// predicted run failed, the fraction of the horizon it reached and why (called from several
    /// threads at once for finite differences).
    pub predict: PredictFn<'a>,
}

/// Predicts the run from a candidate ξ(0); shared between threads.
pub type PredictFn<'a> = Box<dyn Fn(&[f64]) -> Prediction + Sync + 'a>;

/// A predicted run, as the search sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Smallest value of each margin (up to the failure, if any).
    pub margins: Vec<f64>,
    /// `(fraction of the horizon reached, why)` when the predicted run failed.
    pub failure: Option<(f64, String)>,
}

/// One constrained margin of the predicted run at the ξ(0) found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PredictedMargin {
    /// What it is.
    pub name: String,
    /// Smallest value over the prediction (m, rad or N·m).
    pub margin: f64,
    /// Required smallest value.
    pub required: f64,
}

struct Memo<'a> {
    p: Predicted<'a>,
    cache: HashMap<Vec<u64>, Prediction>,
    runs: usize,
}

fn key(xi: &[f64]) -> Vec<u64> {
    xi.iter().map(|v| v.to_bits()).collect()
}

impl Memo<'_> {
    fn get(&mut self, xi: &[f64]) -> Prediction {
        if let Some(r) = self.cache.get(&key(xi)) {
            return r.clone();
        }
        self.prefetch(&[xi.to_vec()]);
        self.cache[&key(xi)].clone()
    }

    /// Predicts every point not yet known, in parallel.
    fn prefetch(&mut self, points: &[Vec<f64>]) {
        use rayon::prelude::*;
        if self.cache.len() > 100_000 {
            self.cache.clear();
        }
        let todo: Vec<&Vec<f64>> = points
            .iter()
            .filter(|z| !self.cache.contains_key(&key(z)))
            .collect();
        let predict = &self.p.predict;
        let done: Vec<_> = todo.par_iter().map(|z| (key(z), predict(z))).collect();
        self.runs += done.len();
        self.cache.extend(done);
    }
}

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
    /// The constrained margins of the predicted run (empty without a prediction).
    pub predicted: Vec<PredictedMargin>,
    /// Predicted runs integrated by the search.
    pub predictions: usize,
}

/// Tolerance on the HJI constraints when checking feasibility.
pub const HJI_TOL: f64 = 1e-9;

/// Tolerance on the margins of a predicted run (m, rad or N·m): a predicted run is only as exact
/// as its integrator, whose tolerances are 1e-7 or tighter in every built-in scenario.
pub const PREDICTED_TOL: f64 = 1e-6;

struct Problem<'a> {
    ctrl: RefCell<&'a mut GameController<BarrierWeights>>,
    x0: &'a [f64],
    lo: Vec<f64>,
    hi: Vec<f64>,
    predicted: Option<RefCell<Memo<'a>>>,
}

impl Problem<'_> {
    fn hji(&self, xi: &[f64]) -> Option<(f64, f64)> {
        let mut c = self.ctrl.borrow_mut();
        c.certify(self.x0, xi).ok().map(|h| (h.hji1, h.hji2))
    }

    /// `(name, value)` of every constraint in the form `value ≤ 0`: those at t = 0, then those on
    /// the predicted run.
    fn constraints(&self, xi: &[f64]) -> Vec<(String, f64)> {
        let mut out = self.constraints_at_start(xi);
        out.extend(self.constraints_predicted(xi));
        out
    }

    /// The paper's constraints, at t = 0 (cheap: no prediction).
    fn constraints_at_start(&self, xi: &[f64]) -> Vec<(String, f64)> {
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

    /// The constraints on the predicted run (none without a prediction).
    fn constraints_predicted(&self, xi: &[f64]) -> Vec<(String, f64)> {
        let mut out = Vec::new();
        if let Some(memo) = &self.predicted {
            let mut memo = memo.borrow_mut();
            let r = memo.get(xi);
            let p = &memo.p;
            for (k, name) in p.names.iter().enumerate() {
                let m = r.margins[k];
                let v = if m.is_finite() {
                    p.required[k] - m
                } else {
                    1.0
                };
                out.push((format!("{name} >= {}", p.required[k]), v));
            }
            // Graded by how early the predicted run failed, so the solver can push it later.
            let (v, why) = match &r.failure {
                None => (0.0, String::new()),
                Some((reached, why)) => (1.0 - reached + 1e-3, format!(" ({why})")),
            };
            out.push((format!("predicted run completes{why}"), v));
        }
        out
    }
}

fn feasible(cons: &[(String, f64)]) -> bool {
    cons.iter().all(|(name, v)| {
        if name.starts_with("predicted") {
            *v <= PREDICTED_TOL
        } else if name.starts_with("HJI") {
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
    search_xi0_predicted(ctrl, x0, from, physical_limit, max_evaluations, None)
}

/// As [`search_xi0`], with constraints on the predicted run as well.
///
/// # Errors
/// [`SearchError::Infeasible`] if the best point found violates a constraint (a predicted
/// margin short of its requirement included).
pub fn search_xi0_predicted(
    ctrl: &mut GameController<BarrierWeights>,
    x0: &[f64],
    from: &[f64],
    physical_limit: &[f64],
    max_evaluations: usize,
    predicted: Option<Predicted<'_>>,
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
        predicted: predicted.map(|p| {
            RefCell::new(Memo {
                p,
                cache: HashMap::new(),
                runs: 0,
            })
        }),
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
        let (predicted, predictions) = match &prob.predicted {
            None => (Vec::new(), 0),
            Some(memo) => {
                let mut memo = memo.borrow_mut();
                let m = memo.get(&xi).margins;
                let p = &memo.p;
                let list = (0..p.names.len())
                    .map(|k| PredictedMargin {
                        name: p.names[k].clone(),
                        margin: m[k],
                        required: p.required[k],
                    })
                    .collect();
                (list, memo.runs)
            }
        };
        Ok(XiSearch {
            predicted,
            predictions,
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
    // The margins and whether the predicted run completes.
    let npred = prob
        .predicted
        .as_ref()
        .map_or(0, |m| m.borrow().p.names.len() + 1);
    let ncons = 2 + prob.ctrl.borrow().weights().collision.pairs().len() + npred;
    // Constraint k of the non-bound list: 0 = HJI1, 1 = HJI2, 2.. = collision pairs, then the
    // predicted margins; the joint bounds (2n entries after HJI2) go to the solver as bounds.
    let first_predicted = ncons - npred;
    let value = |k: usize, xi: &[f64]| -> f64 {
        let v = if k < 2 {
            prob.constraints_at_start(xi)[k].1
        } else if k < first_predicted {
            prob.constraints_at_start(xi)[2 * n + k].1
        } else {
            prob.constraints_predicted(xi)[k - first_predicted].1
        };
        if v.is_finite() { v } else { 1e6 }
    };
    // Forward-difference step of the predicted margins, well above the integrator's tolerance;
    // the prefetched points and the differences must use the very same one (memo keys are bits).
    let fd_step = |x: f64| 1e-4 * (1.0 + x.abs());
    let prefetch = |xi: &[f64]| {
        if let Some(memo) = &prob.predicted {
            let points: Vec<Vec<f64>> = (0..m)
                .map(|i| {
                    let mut z = xi.to_vec();
                    z[i] = xi[i] + fd_step(xi[i]);
                    z
                })
                .collect();
            memo.borrow_mut().prefetch(&points);
        }
    };
    let make = |k: usize| {
        let value = &value;
        move |xi: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
            let f0 = value(k, xi);
            if let Some(g) = grad {
                let mut z = xi.to_vec();
                for i in 0..m {
                    if k < first_predicted {
                        // Central differences: the constraints at t = 0 are cheap and smooth.
                        let h = 1e-6 * (1.0 + xi[i].abs());
                        z[i] = xi[i] + h;
                        let fp = value(k, &z);
                        z[i] = xi[i] - h;
                        let fm = value(k, &z);
                        g[i] = (fp - fm) / (2.0 * h);
                    } else {
                        // Forward differences: one predicted run per component, shared by every
                        // margin (all of them integrated at once, in parallel, on the first
                        // request).
                        if i == 0 {
                            prefetch(xi);
                        }
                        let h = fd_step(xi[i]);
                        z[i] = xi[i] + h;
                        g[i] = (value(k, &z) - f0) / h;
                    }
                    z[i] = xi[i];
                }
            }
            f0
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
