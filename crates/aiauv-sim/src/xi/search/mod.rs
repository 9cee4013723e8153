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
    stopped: RefCell<Option<crate::outcome::SearchStop>>,
    best: RefCell<Option<Best>>,
    evaluations: Cell<usize>,
    evaluations_at_stop: Cell<usize>,
}

mod problem;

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
        let mut pose = w.model.chain.new_pose();
        w.model.chain.pose_into(&q, &mut pose);
        let mut m = vec![0.0; w.model.collision.pairs().len()];
        w.model.collision.margins(&pose, &mut m);
        for (k, pr) in w.model.collision.pairs().iter().enumerate() {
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
    let stopped = *prob.stopped.borrow();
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
