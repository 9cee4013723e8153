//! The stepper: Dormand–Prince 5(4) with dense output, and RK4 with Hermite interpolation.

use super::{Method, OdeSystem, Stats, StepError};

use super::tableau::*;

/// Steps a system forward one accepted step at a time, keeping the previous step for dense
/// output. Create once per run; stepping allocates nothing.
#[derive(Debug, Clone)]
pub struct Stepper {
    method: Method,
    t: f64,
    t_prev: f64,
    h: f64,
    h_min: f64,
    y: Vec<f64>,
    y_prev: Vec<f64>,
    k: [Vec<f64>; 7],
    tmp: Vec<f64>,
    y_new: Vec<f64>,
    rcont: [Vec<f64>; 5],
    f_prev: Vec<f64>,
    fsal_valid: bool,
    /// RK4: a step that ends at its `t_max` skips the evaluation there ([`Stepper::set_lazy_stop`]).
    lazy_stop: bool,
    /// The last RK4 step skipped it: its dense output is the free third-order interpolant.
    free_dense: bool,
    stats: Stats,
}

impl Stepper {
    /// A stepper at `(t0, y0)`. `h0` is the first trial step of the adaptive method.
    pub fn new(method: Method, t0: f64, y0: &[f64], h0: f64) -> Self {
        let d = y0.len();
        let z = || vec![0.0; d];
        let h = match method {
            Method::Dopri5 { .. } => h0,
            Method::Rk4 { h } => h,
        };
        Self {
            method,
            t: t0,
            t_prev: t0,
            h,
            h_min: 1e-12,
            y: y0.to_vec(),
            y_prev: y0.to_vec(),
            k: [z(), z(), z(), z(), z(), z(), z()],
            tmp: z(),
            y_new: z(),
            rcont: [z(), z(), z(), z(), z()],
            f_prev: z(),
            fsal_valid: false,
            lazy_stop: false,
            free_dense: false,
            stats: Stats::default(),
        }
    }

    /// RK4 only: a step that ends at the `t_max` it was given does not evaluate the right-hand
    /// side there (for a system whose right-hand side jumps at `t_max`, a held command about to
    /// change: that evaluation would be thrown away). The step's dense output is then RK4's
    /// free third-order continuous extension (Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// II.6): `y(t₀ + θh) = y₀ + h Σ bᵢ(θ) kᵢ`, `b₁ = θ − 3θ²/2 + 2θ³/3`,
    /// `b₂ = b₃ = θ² − 2θ³/3`, `b₄ = −θ²/2 + 2θ³/3`.
    pub fn set_lazy_stop(&mut self, on: bool) {
        self.lazy_stop = on;
    }

    /// Restarts at `(t0, y0)` (same dimension) with first trial step `h0`, keeping the counters:
    /// for a right-hand side that jumps at `t0` (a command held between controller calls).
    /// Allocates nothing.
    pub fn reset(&mut self, t0: f64, y0: &[f64], h0: f64) {
        self.t = t0;
        self.t_prev = t0;
        if let Method::Dopri5 { .. } = self.method {
            self.h = h0;
        }
        self.y.copy_from_slice(y0);
        self.y_prev.copy_from_slice(y0);
        self.fsal_valid = false;
    }

    /// The step size the adaptive method would try next.
    pub fn next_step(&self) -> f64 {
        self.h
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Time at the start of the last accepted step.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }
    /// Current state.
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// Counters.
    pub fn stats(&self) -> Stats {
        self.stats
    }

    fn stage<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t: f64,
        h: f64,
        coeffs: &[(usize, f64)],
        out: usize,
    ) -> Result<(), S::Error> {
        for i in 0..self.y.len() {
            let mut s = 0.0;
            for &(j, a) in coeffs {
                s += a * self.k[j][i];
            }
            self.tmp[i] = self.y[i] + h * s;
        }
        self.stats.rhs_evals += 1;
        let (k, tmp) = (&mut self.k, &self.tmp);
        sys.rhs(t, tmp, &mut k[out])
    }

    /// Takes one accepted step, never beyond `t_max`.
    ///
    /// # Errors
    /// [`StepError::StepSizeTooSmall`] when the adaptive step collapses,
    /// [`StepError::System`] when the right-hand side fails on RK4.
    pub fn step<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_max: f64,
    ) -> Result<(), StepError<S::Error>> {
        match self.method {
            Method::Dopri5 { rtol, atol } => self.step_dopri(sys, t_max, rtol, atol),
            Method::Rk4 { h } => self.step_rk4(sys, t_max, h),
        }
    }

    fn ensure_k1<S: OdeSystem>(&mut self, sys: &mut S) -> Result<(), S::Error> {
        if !self.fsal_valid {
            self.stats.rhs_evals += 1;
            sys.rhs(self.t, &self.y, &mut self.k[0])?;
            self.fsal_valid = true;
        }
        Ok(())
    }

    fn step_rk4<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_max: f64,
        h_fixed: f64,
    ) -> Result<(), StepError<S::Error>> {
        let t = self.t;
        // A lazy stop lands on t_max when rounding leaves less than 1e-9 of a step after it
        // (no sliver step with its own evaluations).
        let last = if self.lazy_stop {
            h_fixed >= (t_max - t) * (1.0 - 1e-9)
        } else {
            h_fixed >= t_max - t
        };
        let h = if last { t_max - t } else { h_fixed };
        let wrap = |error| StepError::System { t, error };
        self.ensure_k1(sys).map_err(wrap)?;
        self.stage(sys, t + 0.5 * h, h, &[(0, 0.5)], 1)
            .map_err(wrap)?;
        self.stage(sys, t + 0.5 * h, h, &[(1, 0.5)], 2)
            .map_err(wrap)?;
        self.stage(sys, t + h, h, &[(2, 1.0)], 3).map_err(wrap)?;
        for i in 0..self.y.len() {
            self.y_new[i] = self.y[i]
                + h / 6.0 * (self.k[0][i] + 2.0 * self.k[1][i] + 2.0 * self.k[2][i] + self.k[3][i]);
        }
        if self.lazy_stop && last {
            // k[0..4] stay for the free interpolant; the next step evaluates its own k1.
            self.f_prev.copy_from_slice(&self.k[0]);
            std::mem::swap(&mut self.y_prev, &mut self.y);
            std::mem::swap(&mut self.y, &mut self.y_new);
            self.t_prev = t;
            self.t = t_max;
            self.stats.accepted += 1;
            self.fsal_valid = false;
            self.free_dense = true;
            return Ok(());
        }
        self.free_dense = false;
        self.stats.rhs_evals += 1;
        sys.rhs(t + h, &self.y_new, &mut self.k[6])
            .map_err(|error| StepError::System { t: t + h, error })?;
        self.f_prev.copy_from_slice(&self.k[0]);
        self.accept(h);
        Ok(())
    }

    fn accept(&mut self, h: f64) {
        std::mem::swap(&mut self.y_prev, &mut self.y);
        std::mem::swap(&mut self.y, &mut self.y_new);
        self.k.swap(0, 6); // FSAL: f(t + h, y_new) is the next k1
        self.t_prev = self.t;
        self.t += h;
        self.stats.accepted += 1;
    }

    fn step_dopri<S: OdeSystem>(
        &mut self,
        sys: &mut S,
        t_max: f64,
        rtol: f64,
        atol: f64,
    ) -> Result<(), StepError<S::Error>> {
        let mut cause = None;
        if let Err(e) = self.ensure_k1(sys) {
            return Err(StepError::StepSizeTooSmall {
                t: self.t,
                h: self.h,
                cause: Some(e),
            });
        }
        loop {
            let t = self.t;
            let mut h = self.h.min(t_max - t);
            let last = h >= t_max - t;
            if h < self.h_min * (1.0 + t.abs()) && !last {
                return Err(StepError::StepSizeTooSmall { t, h, cause });
            }
            if last {
                h = t_max - t;
            }
            if let Err(e) = self.dopri_stages(sys, t, h) {
                cause = Some(e);
                self.stats.rejected += 1;
                self.h = 0.25 * h;
                continue;
            }
            let err = self.dopri_error(h, rtol, atol);
            if err.is_finite() && err <= 1.0 {
                self.dopri_dense_output(h);
                let fac = if err == 0.0 {
                    5.0
                } else {
                    (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
                };
                self.h = if last { self.h.max(h) } else { h * fac };
                self.accept(h);
                return Ok(());
            }
            self.stats.rejected += 1;
            let fac = if err.is_finite() {
                (0.9 * err.powf(-0.2)).clamp(0.1, 0.9)
            } else {
                0.1
            };
            self.h = h * fac;
        }
    }

    /// Stages 2–7 of a Dormand–Prince step of size `h` from `(t, y)` (`k[0]` given): the
    /// fifth-order solution in `y_new` and its derivative (FSAL) in `k[6]`.
    fn dopri_stages<S: OdeSystem>(&mut self, sys: &mut S, t: f64, h: f64) -> Result<(), S::Error> {
        self.stage(sys, t + C2 * h, h, &[(0, A21)], 1)?;
        self.stage(sys, t + C3 * h, h, &[(0, A31), (1, A32)], 2)?;
        self.stage(sys, t + C4 * h, h, &[(0, A41), (1, A42), (2, A43)], 3)?;
        self.stage(
            sys,
            t + C5 * h,
            h,
            &[(0, A51), (1, A52), (2, A53), (3, A54)],
            4,
        )?;
        self.stage(
            sys,
            t + h,
            h,
            &[(0, A61), (1, A62), (2, A63), (3, A64), (4, A65)],
            5,
        )?;
        for i in 0..self.y.len() {
            self.y_new[i] = self.y[i]
                + h * (A71 * self.k[0][i]
                    + A73 * self.k[2][i]
                    + A74 * self.k[3][i]
                    + A75 * self.k[4][i]
                    + A76 * self.k[5][i]);
        }
        self.stats.rhs_evals += 1;
        sys.rhs(t + h, &self.y_new, &mut self.k[6])
    }

    /// The RMS of the embedded error estimate of the step of size `h`, scaled by
    /// `atol + rtol max(|y|, |y_new|)` per component.
    fn dopri_error(&self, h: f64, rtol: f64, atol: f64) -> f64 {
        let d = self.y.len();
        let mut err2 = 0.0;
        for i in 0..d {
            let e = h
                * (E1 * self.k[0][i]
                    + E3 * self.k[2][i]
                    + E4 * self.k[3][i]
                    + E5 * self.k[4][i]
                    + E6 * self.k[5][i]
                    + E7 * self.k[6][i]);
            let sc = atol + rtol * self.y[i].abs().max(self.y_new[i].abs());
            err2 += (e / sc) * (e / sc);
        }
        (err2 / d as f64).sqrt()
    }

    /// The continuous extension on `[t, t + h]` of the step just computed, into `rcont`.
    fn dopri_dense_output(&mut self, h: f64) {
        for i in 0..self.y.len() {
            let dy = self.y_new[i] - self.y[i];
            let bspl = h * self.k[0][i] - dy;
            self.rcont[0][i] = self.y[i];
            self.rcont[1][i] = dy;
            self.rcont[2][i] = bspl;
            self.rcont[3][i] = dy - h * self.k[6][i] - bspl;
            self.rcont[4][i] = h
                * (D1 * self.k[0][i]
                    + D3 * self.k[2][i]
                    + D4 * self.k[3][i]
                    + D5 * self.k[4][i]
                    + D6 * self.k[5][i]
                    + D7 * self.k[6][i]);
        }
    }

    /// The state at `t` in `[t_prev, t]` of the last accepted step (4th-order continuous
    /// extension for Dormand–Prince, cubic Hermite for RK4).
    pub fn interpolate(&self, t: f64, out: &mut [f64]) {
        let h = self.t - self.t_prev;
        if h == 0.0 {
            out.copy_from_slice(&self.y);
            return;
        }
        let th = ((t - self.t_prev) / h).clamp(0.0, 1.0);
        let th1 = 1.0 - th;
        match self.method {
            Method::Dopri5 { .. } => {
                for i in 0..out.len() {
                    out[i] = self.rcont[0][i]
                        + th * (self.rcont[1][i]
                            + th1
                                * (self.rcont[2][i]
                                    + th * (self.rcont[3][i] + th1 * self.rcont[4][i])));
                }
            }
            Method::Rk4 { .. } if self.free_dense => {
                let (t2, t3) = (th * th, th * th * th);
                let b1 = th - 1.5 * t2 + 2.0 / 3.0 * t3;
                let b2 = t2 - 2.0 / 3.0 * t3;
                let b4 = -0.5 * t2 + 2.0 / 3.0 * t3;
                for i in 0..out.len() {
                    out[i] = self.y_prev[i]
                        + h * (b1 * self.f_prev[i]
                            + b2 * (self.k[1][i] + self.k[2][i])
                            + b4 * self.k[3][i]);
                }
            }
            Method::Rk4 { .. } => {
                // k[0] now holds f(t, y) (after the FSAL swap), f_prev holds f(t_prev, y_prev).
                let (h00, h10, h01, h11) = (
                    (1.0 + 2.0 * th) * th1 * th1,
                    th * th1 * th1,
                    th * th * (3.0 - 2.0 * th),
                    th * th * (th - 1.0),
                );
                for i in 0..out.len() {
                    out[i] = h00 * self.y_prev[i]
                        + h10 * h * self.f_prev[i]
                        + h01 * self.y[i]
                        + h11 * h * self.k[0][i];
                }
            }
        }
    }
}
