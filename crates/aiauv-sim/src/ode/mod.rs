//! Integrators: Dormand–Prince 5(4) with error control and a 4th-order continuous extension,
//! and classical fixed-step RK4 with cubic Hermite interpolation ([`Stepper`]). Both allocate
//! nothing per step.

/// A first-order system `ẏ = f(t, y)` whose right-hand side can fail (a controller refusing
/// its weights, say).
pub trait OdeSystem {
    /// Why the right-hand side could not be evaluated.
    type Error;
    /// Dimension of `y`.
    fn dim(&self) -> usize;
    /// Writes `f(t, y)` into `dy`.
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), Self::Error>;
}

/// Which integrator, with its settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Adaptive Dormand–Prince 5(4): mixed error test `|e_i| ≤ atol + rtol max(|y_i|, |y_i'|)`.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// Classical RK4 with a fixed step (real-time use).
    Rk4 {
        /// Step size (s).
        h: f64,
    },
}

/// Why a step could not be taken.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError<E> {
    /// The adaptive step size fell below its floor; `cause` is the last right-hand-side failure
    /// that forced the reduction, if any.
    StepSizeTooSmall {
        /// Time reached.
        t: f64,
        /// Step size tried.
        h: f64,
        /// Last right-hand-side error, if a failure caused the reductions.
        cause: Option<E>,
    },
    /// The right-hand side failed on a fixed-step method.
    System {
        /// Time of the step.
        t: f64,
        /// The error.
        error: E,
    },
}

/// Counters of the integration.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (error test failed or right-hand side refused a stage).
    pub rejected: usize,
    /// Right-hand-side evaluations.
    pub rhs_evals: usize,
}

mod stepper;
mod tableau;
#[cfg(test)]
mod tests;

pub use stepper::Stepper;
