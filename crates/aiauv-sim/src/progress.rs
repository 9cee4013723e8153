//! Progress of long work (the ξ(0) search, long integrations), reported to one process-wide
//! observer that a front end installs (a terminal progress bar, say). Nothing is reported when
//! none is installed; reporting is rate-limited by the observer, not here.

use std::sync::{Arc, RwLock};

/// What is being reported.
#[derive(Debug, Clone, PartialEq)]
pub enum Progress {
    /// The ξ(0) search evaluated another point.
    Search {
        /// Objective evaluations so far.
        evaluations: usize,
        /// The evaluation budget.
        max_evaluations: usize,
        /// The smallest largest-violation of the constraints among the points seen so far
        /// (≤ 0: an admissible point was found).
        best_violation: f64,
        /// The constraint that was furthest from holding at that point.
        worst_constraint: String,
        /// Seconds since the search started.
        elapsed_s: f64,
    },
    /// A simulation reached time `t`.
    Simulation {
        /// Simulated time (s).
        t: f64,
        /// Final time (s).
        t_end: f64,
    },
}

type Observer = Arc<dyn Fn(&Progress) + Send + Sync>;

static OBSERVER: RwLock<Option<Observer>> = RwLock::new(None);

/// Installs the observer (replacing any earlier one); `None` removes it.
pub fn observe(f: Option<Observer>) {
    if let Ok(mut o) = OBSERVER.write() {
        *o = f;
    }
}

/// Whether an observer is installed.
pub fn observed() -> bool {
    OBSERVER.read().is_ok_and(|o| o.is_some())
}

/// Reports `p` to the observer, if any.
pub(crate) fn report(p: &Progress) {
    let f = OBSERVER.read().ok().and_then(|o| o.clone());
    if let Some(f) = f {
        f(p);
    }
}
