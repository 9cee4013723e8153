//! The ξ step of [`Controller::update`]: ξ of (11) advanced over one call period `dt` with the
//! measurement held (zero-order hold on `x`), by a fixed-step Runge–Kutta method or an adaptive
//! Heun–Euler pair whose step is carried from call to call.

use crate::{BarrierWeights, ControlError};
use h2hinf::GameController;

#[cfg(doc)]
use super::Controller;

/// How [`Controller::update`] advances ξ of (11) over one period `dt`, with the measurement held
/// (zero-order hold on `x`): `substeps` steps of `dt / substeps` of a Runge–Kutta method on
/// `ξ̇ = f(x_k, ξ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum XiIntegrator {
    /// Explicit Euler, `ξ ← ξ + h f(x_k, ξ)`: first order, one evaluation of the game a step.
    Euler {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Heun (explicit trapezoid): second order, two evaluations a step.
    Heun {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Classical Runge–Kutta: fourth order, four evaluations a step.
    Rk4 {
        /// Steps per period (≥ 1).
        substeps: usize,
    },
    /// Heun with an embedded Euler error estimate and adaptive substeps within the period:
    /// accepted while `max_i |h/2 (k2 - k1)_i| / (tol (1 + |ξ_i|)) ≤ 1`, the next trial
    /// `h · clamp(0.9 / √err, 0.2, 5)` (within the period and from call to call). Near a pole of the
    /// weights ξ̇ is stiff (hundreds of rad/s at t = 0 in the paper's cases) and a fixed step
    /// carries ξ across the pole; this one shortens its steps there and takes one step a period
    /// elsewhere. `max_substeps` bounds the work of one call.
    Adaptive {
        /// Relative tolerance per step.
        tol: f64,
        /// Most substeps in one period.
        max_substeps: usize,
    },
}

impl XiIntegrator {
    pub(super) fn substeps(self) -> usize {
        match self {
            Self::Euler { substeps } | Self::Heun { substeps } | Self::Rk4 { substeps } => substeps,
            Self::Adaptive { max_substeps, .. } => max_substeps,
        }
    }
}

impl Default for XiIntegrator {
    /// Adaptive Heun–Euler, tolerance 1e-6, at most 100 000 substeps a period (the first calls
    /// of the paper's cases, with ξ(0) next to the joint-limit poles, need thousands).
    fn default() -> Self {
        Self::Adaptive {
            tol: 1e-6,
            max_substeps: 100_000,
        }
    }
}

/// The ξ step's state between calls (the adaptive step) and its workspace.
#[derive(Debug, Clone)]
pub(super) struct XiStep {
    method: XiIntegrator,
    /// Stages `k_1..k_4` of the step.
    stages: [Vec<f64>; 4],
    /// ξ as far as the step got: the new ξ, or the partial step after
    /// [`ControlError::XiStepBudget`].
    pub(super) xi_new: Vec<f64>,
    xi_stage: Vec<f64>,
    /// The adaptive step carried from call to call.
    pub(super) h: f64,
    /// Substeps tried by the last call (accepted and rejected).
    pub(super) tried: usize,
}

impl XiStep {
    /// A step for ξ of `dim` entries, the first trial one call period `dt`.
    pub(super) fn new(method: XiIntegrator, dim: usize, dt: f64) -> Self {
        Self {
            method,
            stages: std::array::from_fn(|_| vec![0.0; dim]),
            xi_new: vec![0.0; dim],
            xi_stage: vec![0.0; dim],
            h: dt,
            tried: 0,
        }
    }

    /// `ξ̇ = f(x, ξ_stage)` into `stages[k]`.
    fn stage(
        &mut self,
        game: &mut GameController<BarrierWeights>,
        x: &[f64],
        k: usize,
    ) -> Result<(), ControlError> {
        game.evaluate(x, &self.xi_stage)?;
        self.stages[k].copy_from_slice(game.xi_dot());
        Ok(())
    }

    /// `xi_stage = xi_new + a stages[k]`.
    fn stage_point(&mut self, k: usize, a: f64) {
        for i in 0..self.xi_new.len() {
            self.xi_stage[i] = self.xi_new[i] + a * self.stages[k][i];
        }
    }

    /// ξ over one period `dt` with `x` held; `xi_dot`, `ξ̇` at the start, is that of the last
    /// evaluation. On success `xi` is the new ξ; on an error it is unchanged.
    pub(super) fn advance(
        &mut self,
        game: &mut GameController<BarrierWeights>,
        x: &[f64],
        xi: &mut [f64],
        xi_dot: &[f64],
        (t, dt): (f64, f64),
    ) -> Result<(), ControlError> {
        if let XiIntegrator::Adaptive { tol, max_substeps } = self.method {
            return self.advance_adaptive(game, x, xi, xi_dot, (t, dt), (tol, max_substeps));
        }
        let m = self.method.substeps();
        self.tried = m;
        let h = dt / m as f64;
        self.xi_new.copy_from_slice(xi);
        for s in 0..m {
            if s == 0 {
                self.stages[0].copy_from_slice(xi_dot);
            } else {
                self.xi_stage.copy_from_slice(&self.xi_new);
                self.stage(game, x, 0)?;
            }
            let d = self.xi_new.len();
            match self.method {
                XiIntegrator::Euler { .. } => {
                    for i in 0..d {
                        self.xi_new[i] += h * self.stages[0][i];
                    }
                }
                XiIntegrator::Heun { .. } => {
                    self.stage_point(0, h);
                    self.stage(game, x, 1)?;
                    for i in 0..d {
                        self.xi_new[i] += 0.5 * h * (self.stages[0][i] + self.stages[1][i]);
                    }
                }
                XiIntegrator::Adaptive { .. } => {}
                XiIntegrator::Rk4 { .. } => {
                    self.stage_point(0, 0.5 * h);
                    self.stage(game, x, 1)?;
                    self.stage_point(1, 0.5 * h);
                    self.stage(game, x, 2)?;
                    self.stage_point(2, h);
                    self.stage(game, x, 3)?;
                    let k = &self.stages;
                    for i in 0..d {
                        self.xi_new[i] +=
                            h / 6.0 * (k[0][i] + 2.0 * k[1][i] + 2.0 * k[2][i] + k[3][i]);
                    }
                }
            }
        }
        self.finish(xi, t)
    }

    /// Adaptive Heun–Euler over one period (see [`XiIntegrator::Adaptive`]).
    fn advance_adaptive(
        &mut self,
        game: &mut GameController<BarrierWeights>,
        x: &[f64],
        xi: &mut [f64],
        xi_dot: &[f64],
        (t, dt): (f64, f64),
        (tol, max): (f64, usize),
    ) -> Result<(), ControlError> {
        let d = self.xi_new.len();
        self.xi_new.copy_from_slice(xi);
        self.stages[0].copy_from_slice(xi_dot);
        let (mut done, mut tried) = (0.0, 0usize);
        self.tried = 0;
        // The trial step: carried from the last call, grown after every accepted substep (the
        // step controller of the embedded pair), clipped to what is left of the period.
        let mut h = self.h.min(dt);
        while done < dt * (1.0 - 1e-12) {
            if tried == max {
                return Err(ControlError::XiStepBudget {
                    time: t,
                    substeps: max,
                    reached: done,
                });
            }
            tried += 1;
            self.tried = tried;
            let rest = dt - done;
            let clipped = h >= rest;
            let hs = if clipped { rest } else { h };
            self.stage_point(0, hs);
            self.stage(game, x, 1)?;
            let mut err: f64 = 0.0;
            for i in 0..d {
                let e = 0.5 * hs * (self.stages[1][i] - self.stages[0][i]);
                err = err.max(e.abs() / (tol * (1.0 + self.xi_new[i].abs())));
            }
            let grow = if err > 0.0 {
                (0.9 / err.sqrt()).clamp(0.2, 5.0)
            } else {
                5.0
            };
            if !(err <= 1.0) {
                h = hs * grow.min(0.9);
                continue;
            }
            for i in 0..d {
                self.xi_new[i] += 0.5 * hs * (self.stages[0][i] + self.stages[1][i]);
            }
            done += hs;
            // A substep clipped to the period's end says nothing of the step ξ̇ allows: the
            // trial it replaced is kept (a sliver left by rounding would otherwise become the
            // next trial, and the step would never grow back within a period).
            h = if clipped { h.max(hs * grow) } else { hs * grow };
            self.h = h.min(dt).max(dt * 1e-9);
            if done < dt * (1.0 - 1e-12) {
                self.xi_stage.copy_from_slice(&self.xi_new);
                self.stage(game, x, 0)?;
            }
        }
        self.finish(xi, t)
    }

    /// The new ξ into `xi`, if it is finite.
    fn finish(&self, xi: &mut [f64], t: f64) -> Result<(), ControlError> {
        if let Some(index) = self.xi_new.iter().position(|v| !v.is_finite()) {
            return Err(ControlError::XiNonFinite { index, time: t });
        }
        xi.copy_from_slice(&self.xi_new);
        Ok(())
    }
}
