//! The ξ(0) search: at t = 0 as in the paper ([`search_xi0`]), or constrained on the predicted
//! run ([`search_xi0_predicted`], [`predict`]).

mod constraint;
pub mod predict;
mod search;

pub use constraint::ConstraintKind;
pub use search::{SearchBudget, search_xi0, search_xi0_predicted, search_xi0_within};

use serde::Serialize;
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

pub(crate) struct Memo<'a> {
    pub(crate) p: Predicted<'a>,
    pub(crate) cache: HashMap<Vec<u64>, Prediction>,
    pub(crate) runs: usize,
}

fn key(xi: &[f64]) -> Vec<u64> {
    xi.iter().map(|v| v.to_bits()).collect()
}

impl Memo<'_> {
    /// The prediction of `xi`, if already made.
    pub(crate) fn cached(&self, xi: &[f64]) -> Option<Prediction> {
        self.cache.get(&key(xi)).cloned()
    }

    pub(crate) fn get(&mut self, xi: &[f64]) -> Prediction {
        if let Some(r) = self.cache.get(&key(xi)) {
            return r.clone();
        }
        self.prefetch(&[xi.to_vec()]);
        self.cache[&key(xi)].clone()
    }

    /// Predicts every point not yet known, in parallel.
    pub(crate) fn prefetch(&mut self, points: &[Vec<f64>]) {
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
    #[serde(rename = "hji1_at_t0")]
    pub hji1: f64,
    /// HJI2 at t = 0.
    #[serde(rename = "hji2_at_t0")]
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
