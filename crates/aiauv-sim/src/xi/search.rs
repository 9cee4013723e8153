//! The search for ξ(0) (Sec. IV-B; `fmincon` in the paper): the point nearest ξ_0 such that
//! HJI1 ≥ 0 and HJI2 ≤ 0 at t = 0, `ξ_q + q_d` within the physical joint limits, and the ξ
//! configuration collision-free. Solved with SLSQP; feasibility is checked here, independently
//! of the solver's status.
//!
//! The search may also constrain a predicted run ([`Predicted`], see [`crate::xi::predict`]): the
//! smallest margin of every barrier over a horizon must reach a required value. Forward
//! differences of the predicted margins share one prediction per point (memoised, the points of
//! one gradient integrated in parallel).

use super::constraint::{Constraint, ConstraintKind};
use super::{Memo, Predicted, PredictedMargin, Prediction, XiSearch};
use crate::SearchError;
use aiauv_control::BarrierWeights;
use h2hinf::GameController;
use std::cell::{Cell, RefCell};
use std::collections::HashMap;
use std::time::Instant;

/// What a search may spend: objective evaluations and wall-clock seconds. Past either, or when
/// a stop is requested ([`crate::interrupt`]), it stops and reports its best attempt.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SearchBudget {
    /// Objective evaluations of the solver.
    pub evaluations: usize,
    /// Wall-clock seconds (`f64::INFINITY`: no limit).
    pub seconds: f64,
}

/// The best point seen: admissible before not, then the smallest worst violation, then the
/// nearest.
struct Best {
    admissible: bool,
    worst: f64,
    distance: f64,
    xi: Vec<f64>,
}

struct Problem<'a> {
    ctrl: RefCell<&'a mut GameController<BarrierWeights>>,
    x0: &'a [f64],
    from: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    predicted: Option<RefCell<Memo<'a>>>,
    started: Instant,
    budget: SearchBudget,
    /// Why the search stopped before the solver finished, once it has.
    stopped: RefCell<Option<String>>,
    best: RefCell<Option<Best>>,
    evaluations: Cell<usize>,
    evaluations_at_stop: Cell<usize>,
}

impl Problem<'_> {
    fn hji(&self, xi: &[f64]) -> Option<(f64, f64)> {
        let mut c = self.ctrl.borrow_mut();
        c.certify(self.x0, xi).ok().map(|h| (h.hji1, h.hji2))
    }

    /// `(name, value)` of every constraint in the form `value ≤ 0`: those at t = 0, then those on
    /// the predicted run.
    fn constraints(&self, xi: &[f64]) -> Vec<Constraint> {
        let mut out = self.constraints_at_start(xi);
        out.extend(self.constraints_predicted(xi));
        out
    }

    /// The paper's constraints, at t = 0 (cheap: no prediction).
    fn constraints_at_start(&self, xi: &[f64]) -> Vec<Constraint> {
        let (h1, h2) = self.hji(xi).unwrap_or((f64::NEG_INFINITY, f64::INFINITY));
        use ConstraintKind::{Collision, Hji, JointBound};
        let mut out = vec![
            Constraint::new(Hji, "HJI1 >= 0 at t = 0", -h1),
            Constraint::new(Hji, "HJI2 <= 0 at t = 0", h2),
        ];
        let c = self.ctrl.borrow();
        let w = c.weights();
        let n = w.q_d.len();
        for i in 0..n {
            let (lo, hi) = (self.lo[i] - xi[i], xi[i] - self.hi[i]);
            out.push(Constraint::new(
                JointBound,
                format!("joint {} lower limit", i + 1),
                lo,
            ));
            out.push(Constraint::new(
                JointBound,
                format!("joint {} upper limit", i + 1),
                hi,
            ));
        }
        let q: Vec<f64> = (0..n).map(|i| xi[i] + w.q_d[i]).collect();
        let mut pose = w.chain.new_pose();
        w.chain.pose_into(&q, &mut pose);
        let mut m = vec![0.0; w.collision.pairs().len()];
        w.collision.margins(&pose, &mut m);
        for (k, pr) in w.collision.pairs().iter().enumerate() {
            let name = format!("no collision of links {} and {}", pr.i + 1, pr.j + 1);
            out.push(Constraint::new(Collision, name, -m[k]));
        }
        out
    }

    /// The constraints on the predicted run (none without a prediction).
    fn constraints_predicted(&self, xi: &[f64]) -> Vec<Constraint> {
        let mut out = Vec::new();
        if let Some(memo) = &self.predicted {
            let stopped = self.expired();
            let mut memo = memo.borrow_mut();
            // Once stopped, no new prediction: an unknown point counts as violating everything.
            let r = match memo.cached(xi) {
                Some(r) => r,
                None if stopped => Prediction {
                    margins: vec![f64::NAN; memo.p.names.len()],
                    failure: Some((0.0, "not predicted: the search had stopped".into())),
                },
                None => memo.get(xi),
            };
            let p = &memo.p;
            for (k, name) in p.names.iter().enumerate() {
                let m = r.margins[k];
                let v = if m.is_finite() {
                    p.required[k] - m
                } else {
                    1.0
                };
                let name = format!("{name} >= {}", p.required[k]);
                out.push(Constraint::new(ConstraintKind::Predicted, name, v));
            }
            // Graded by how early the predicted run failed, so the solver can push it later.
            let (v, why) = match &r.failure {
                None => (0.0, String::new()),
                Some((reached, why)) => (1.0 - reached + 1e-3, format!(" ({why})")),
            };
            let name = format!("predicted run completes{why}");
            out.push(Constraint::new(ConstraintKind::Predicted, name, v));
        }
        out
    }
}

fn feasible(cons: &[Constraint]) -> bool {
    cons.iter().all(Constraint::holds)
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
    let budget = SearchBudget {
        evaluations: max_evaluations,
        seconds: f64::INFINITY,
    };
    search_xi0_within(ctrl, x0, from, physical_limit, budget, predicted)
}

/// As [`search_xi0_predicted`], within a budget of evaluations and seconds. A search stopped by
/// its time budget or by [`crate::interrupt::request`] returns the nearest admissible point it
/// had seen (its status says so), or fails with its best attempt.
///
/// # Errors
/// [`SearchError::Infeasible`] if no point seen satisfies every constraint.
pub fn search_xi0_within(
    ctrl: &mut GameController<BarrierWeights>,
    x0: &[f64],
    from: &[f64],
    physical_limit: &[f64],
    budget: SearchBudget,
    predicted: Option<Predicted<'_>>,
) -> Result<XiSearch, SearchError> {
    let prob = Problem::new(ctrl, x0, from, physical_limit, budget, predicted);
    if feasible(&prob.constraints(from)) {
        let status = "xi_0 admissible: no solve needed".to_string();
        return prob.finish(from.to_vec(), true, 0, status);
    }
    let (status, x, evaluations) = solve(&prob, from, budget.evaluations);
    let stopped = prob.stopped.borrow().clone();
    match (stopped, prob.best.borrow_mut().take()) {
        (Some(why), Some(best)) => {
            let status = format!("stopped: {why}; the best point seen");
            prob.finish(best.xi, false, prob.evaluations_at_stop.get(), status)
        }
        _ => prob.finish(x, false, evaluations, status),
    }
}

/// Forward-difference step of the predicted margins, well above the integrator's tolerance; the
/// prefetched points and the differences must use the very same one (memo keys are bits).
fn fd_step(x: f64) -> f64 {
    1e-4 * (1.0 + x.abs())
}

impl<'a> Problem<'a> {
    fn new(
        ctrl: &'a mut GameController<BarrierWeights>,
        x0: &'a [f64],
        from: &[f64],
        physical_limit: &[f64],
        budget: SearchBudget,
        predicted: Option<Predicted<'a>>,
    ) -> Self {
        let n = ctrl.n();
        let q_d = ctrl.weights().q_d.clone();
        let lo: Vec<f64> = (0..n).map(|i| -physical_limit[i] - q_d[i]).collect();
        let hi: Vec<f64> = (0..n).map(|i| physical_limit[i] - q_d[i]).collect();
        Problem {
            ctrl: RefCell::new(ctrl),
            x0,
            from: from.to_vec(),
            started: Instant::now(),
            budget,
            stopped: RefCell::new(None),
            best: RefCell::new(None),
            evaluations: Cell::new(0),
            evaluations_at_stop: Cell::new(0),
            lo,
            hi,
            predicted: predicted.map(|p| {
                RefCell::new(Memo {
                    p,
                    cache: HashMap::new(),
                    runs: 0,
                })
            }),
        }
    }

    /// Whether the search must stop (time budget, or a stop requested); latched.
    fn expired(&self) -> bool {
        if self.stopped.borrow().is_some() {
            return true;
        }
        let why = if crate::interrupt::requested() {
            "interrupted".to_string()
        } else if self.started.elapsed().as_secs_f64() > self.budget.seconds {
            format!(
                "its time budget, xi.search_max_seconds = {} s, ran out",
                self.budget.seconds
            )
        } else {
            return false;
        };
        *self.stopped.borrow_mut() = Some(why);
        self.evaluations_at_stop.set(self.evaluations.get());
        true
    }

    /// Records the point the solver evaluates (while the search runs), and reports progress.
    fn observe(&self, xi: &[f64]) {
        self.evaluations.set(self.evaluations.get() + 1);
        if self.expired() {
            return;
        }
        let cons = self.constraints(xi);
        let worst = cons
            .iter()
            .max_by(|a, b| a.value.total_cmp(&b.value))
            .map_or((f64::NEG_INFINITY, String::new()), |c| {
                (c.value, c.name.clone())
            });
        let cand = Best {
            admissible: feasible(&cons),
            worst: if worst.0.is_nan() {
                f64::INFINITY
            } else {
                worst.0
            },
            distance: dist(xi, &self.from),
            xi: xi.to_vec(),
        };
        let mut best = self.best.borrow_mut();
        let better = best
            .as_ref()
            .is_none_or(|b| match (cand.admissible, b.admissible) {
                (true, false) => true,
                (false, true) => false,
                (true, true) => cand.distance < b.distance,
                (false, false) => cand.worst < b.worst,
            });
        if better {
            *best = Some(cand);
        }
        let b = best.as_ref().expect("set above");
        crate::progress::report(&crate::progress::Progress::Search {
            evaluations: self.evaluations.get(),
            max_evaluations: self.budget.evaluations,
            best_violation: if b.admissible { 0.0 } else { b.worst },
            worst_constraint: if b.admissible { String::new() } else { worst.1 },
            elapsed_s: self.started.elapsed().as_secs_f64(),
        });
    }

    /// Number of predicted constraints: the margins and whether the predicted run completes.
    fn n_predicted(&self) -> usize {
        self.predicted
            .as_ref()
            .map_or(0, |m| m.borrow().p.names.len() + 1)
    }

    /// Constraint `k` of the solver's list: 0 = HJI1, 1 = HJI2, 2.. = collision pairs, then the
    /// predicted margins; the joint bounds (2n entries after HJI2) go to the solver as bounds.
    fn first_predicted(&self) -> usize {
        2 + self.ctrl.borrow().weights().collision.pairs().len()
    }

    /// The value of solver constraint `k` at `xi` (a large finite value where it is undefined).
    fn value(&self, k: usize, xi: &[f64]) -> f64 {
        if self.expired() {
            // Stopped: the solver's remaining evaluations cost nothing (the best point seen is
            // what the search returns).
            return 1e6;
        }
        let (n, first) = (self.lo.len(), self.first_predicted());
        let v = if k < 2 {
            self.constraints_at_start(xi)[k].value
        } else if k < first {
            self.constraints_at_start(xi)[2 * n + k].value
        } else {
            self.constraints_predicted(xi)[k - first].value
        };
        if v.is_finite() { v } else { 1e6 }
    }

    /// Predicts the forward-difference points of `xi` at once (in parallel).
    fn prefetch(&self, xi: &[f64]) {
        if self.expired() {
            return;
        }
        if let Some(memo) = &self.predicted {
            let points: Vec<Vec<f64>> = (0..xi.len())
                .map(|i| {
                    let mut z = xi.to_vec();
                    z[i] = xi[i] + fd_step(xi[i]);
                    z
                })
                .collect();
            memo.borrow_mut().prefetch(&points);
        }
    }

    /// The gradient of solver constraint `k` at `xi` (value `f0`) into `g`.
    fn gradient(&self, k: usize, xi: &[f64], f0: f64, g: &mut [f64]) {
        if self.expired() {
            g.fill(0.0);
            return;
        }
        let mut z = xi.to_vec();
        for i in 0..xi.len() {
            if k < self.first_predicted() {
                // Central differences: the constraints at t = 0 are cheap and smooth.
                let h = 1e-6 * (1.0 + xi[i].abs());
                z[i] = xi[i] + h;
                let fp = self.value(k, &z);
                z[i] = xi[i] - h;
                let fm = self.value(k, &z);
                g[i] = (fp - fm) / (2.0 * h);
            } else {
                // Forward differences: one predicted run per component, shared by every margin
                // (all of them integrated at once, in parallel, on the first request).
                if i == 0 {
                    self.prefetch(xi);
                }
                let h = fd_step(xi[i]);
                z[i] = xi[i] + h;
                g[i] = (self.value(k, &z) - f0) / h;
            }
            z[i] = xi[i];
        }
    }

    /// The margins of the predicted run at `xi`, and the runs integrated so far.
    fn predicted_margins(&self, xi: &[f64]) -> (Vec<PredictedMargin>, usize) {
        let Some(memo) = &self.predicted else {
            return (Vec::new(), 0);
        };
        let mut memo = memo.borrow_mut();
        let m = memo.get(xi).margins;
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

    /// The outcome at `xi`: the search's result if every constraint holds there, else the
    /// violated constraints.
    fn finish(
        &self,
        xi: Vec<f64>,
        start_feasible: bool,
        evaluations: usize,
        status: String,
    ) -> Result<XiSearch, SearchError> {
        let from = &self.from[..];
        let cons = self.constraints(&xi);
        if !feasible(&cons) {
            let mut short: Vec<&Constraint> = cons.iter().filter(|c| !c.holds()).collect();
            short.sort_by(|a, b| b.value.total_cmp(&a.value));
            let violated = short
                .iter()
                .map(|c| format!("{} (by {:.3e})", c.name, c.value))
                .collect();
            return Err(SearchError::Infeasible {
                distance: dist(&xi, from),
                violated,
                evaluations,
                xi,
                stopped: self.stopped.borrow().clone(),
            });
        }
        let binding = cons
            .iter()
            .filter(|c| c.value.abs() <= 1e-6)
            .map(|c| c.name.clone())
            .collect();
        let (hji1, hji2) = self.hji(&xi).unwrap_or((f64::NAN, f64::NAN));
        let (predicted, predictions) = self.predicted_margins(&xi);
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
    }
}

/// SLSQP on ‖ξ - ξ_0‖² under the constraints c(ξ) ≤ 0 and the joint bounds: `(the solver's
/// status, the point, objective evaluations)`.
fn solve(prob: &Problem<'_>, from: &[f64], max_evaluations: usize) -> (String, Vec<f64>, usize) {
    let (n, m) = (prob.lo.len(), from.len());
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
        prob.observe(xi);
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
    let make = |k: usize| {
        move |xi: &[f64], grad: Option<&mut [f64]>, _: &mut ()| {
            let f0 = prob.value(k, xi);
            if let Some(g) = grad {
                prob.gradient(k, xi, f0, g);
            }
            f0
        }
    };
    let ncons = prob.first_predicted() + prob.n_predicted();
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
    (status, x, evals.get())
}
