//! Building the search's problem and evaluating its constraints and their gradients.

use super::*;
use crate::outcome::SearchStop;

impl<'a> Problem<'a> {
    pub(super) fn new(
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
    pub(super) fn expired(&self) -> bool {
        if self.stopped.borrow().is_some() {
            return true;
        }
        let why = if crate::interrupt::requested() {
            SearchStop::Interrupted
        } else if self.started.elapsed().as_secs_f64() > self.budget.seconds {
            SearchStop::TimeBudget {
                seconds: self.budget.seconds,
            }
        } else {
            return false;
        };
        *self.stopped.borrow_mut() = Some(why);
        self.evaluations_at_stop.set(self.evaluations.get());
        true
    }

    /// Records the point the solver evaluates (while the search runs), and reports progress.
    pub(super) fn observe(&self, xi: &[f64]) {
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
    pub(super) fn n_predicted(&self) -> usize {
        self.predicted
            .as_ref()
            .map_or(0, |m| m.borrow().p.names.len() + 1)
    }

    /// Constraint `k` of the solver's list: 0 = HJI1, 1 = HJI2, 2.. = collision pairs, then the
    /// predicted margins; the joint bounds (2n entries after HJI2) go to the solver as bounds.
    pub(super) fn first_predicted(&self) -> usize {
        2 + self.ctrl.borrow().weights().model.collision.pairs().len()
    }

    /// The value of solver constraint `k` at `xi` (a large finite value where it is undefined).
    pub(super) fn value(&self, k: usize, xi: &[f64]) -> f64 {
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
    pub(super) fn prefetch(&self, xi: &[f64]) {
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
    pub(super) fn gradient(&self, k: usize, xi: &[f64], f0: f64, g: &mut [f64]) {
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
    pub(super) fn predicted_margins(&self, xi: &[f64]) -> (Vec<PredictedMargin>, usize) {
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
    pub(super) fn finish(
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
                stopped: *self.stopped.borrow(),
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
