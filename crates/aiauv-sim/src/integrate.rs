//! The integration loop shared by every simulation and by the prediction of the ξ(0) search:
//! steps, checks every accepted step (non-finite, divergence, barrier crossings), and hands every
//! output sample to the caller. Stop reasons are typed ([`SimError`]).

use crate::SimError;
use crate::closed_loop::Observed;
use crate::monitor::{Monitor, describe};
use crate::ode::{StepError, Stepper};

/// The output sample times `k dt_out`, `k = 0..=count`, the last clipped to `t_end`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Clock {
    dt_out: f64,
    t_end: f64,
    count: usize,
    /// The next sample to take.
    pub next: usize,
}

impl Clock {
    pub(crate) fn new(dt_out: f64, t_end: f64) -> Self {
        Self {
            dt_out,
            t_end,
            count: (t_end / dt_out + 1e-9).floor() as usize,
            next: 0,
        }
    }

    fn time(&self, k: usize) -> f64 {
        if k == self.count {
            self.t_end.min(k as f64 * self.dt_out)
        } else {
            k as f64 * self.dt_out
        }
    }

    /// The time of the next sample, if it is not later than `t`.
    fn due(&self, t: f64) -> Option<f64> {
        (self.next <= self.count && self.time(self.next) <= t + 1e-12).then(|| self.time(self.next))
    }
}

/// Budgets and limits of an integration.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Limits {
    pub max_steps: usize,
    pub divergence_limit: f64,
    /// The controller rate of a sampled-data loop (its instability is reported as such).
    pub rate: Option<f64>,
    /// Report the simulated time to [`crate::progress`] (the run itself, not a prediction).
    pub report: Option<f64>,
    /// Wall-clock time past which the integration stops (a prediction of a search with a time
    /// budget): [`SimError::OverBudget`].
    pub deadline: Option<std::time::Instant>,
}

/// Integrates `sys` from the stepper's state to `t_to`, sampling at the clock's times.
///
/// # Errors
/// The [`SimError`] that stopped it; the samples up to then have been handed to `sample`.
pub(crate) fn advance<S: Observed>(
    sys: &mut S,
    stepper: &mut Stepper,
    t_to: f64,
    monitor: &mut Monitor,
    clock: &mut Clock,
    limits: Limits,
    sample: &mut dyn FnMut(&mut S, f64, &[f64]),
) -> Result<(), SimError> {
    let mut buf = std::mem::take(&mut monitor.buf);
    buf.resize(stepper.y().len(), 0.0);
    if clock.next == 0 && stepper.t() == 0.0 {
        sample(sys, 0.0, stepper.y());
        clock.next = 1;
    }
    while stepper.t() < t_to {
        if crate::interrupt::requested() {
            monitor.buf = buf;
            return Err(SimError::Interrupted { time: stepper.t() });
        }
        if let Some(t_end) = limits.report {
            crate::progress::report(&crate::progress::Progress::Simulation {
                t: stepper.t(),
                t_end,
            });
        }
        if limits
            .deadline
            .is_some_and(|d| std::time::Instant::now() > d)
        {
            monitor.buf = buf;
            return Err(SimError::OverBudget { time: stepper.t() });
        }
        if stepper.stats().accepted >= limits.max_steps {
            return Err(SimError::MaxSteps {
                time: stepper.t(),
                steps: limits.max_steps,
            });
        }
        let r = step(sys, stepper, t_to, monitor).and_then(|()| check_state(sys, stepper, limits));
        if let Err(e) = r {
            monitor.buf = buf;
            return Err(e);
        }
        let (t_stop, crossing) = crossing(sys, stepper, monitor, &mut buf);
        while let Some(ts) = clock.due(t_stop) {
            stepper.interpolate(ts, &mut buf);
            sample(sys, ts, &buf);
            clock.next += 1;
        }
        if let Some(e) = crossing {
            monitor.buf = buf;
            return Err(e);
        }
    }
    monitor.buf = buf;
    Ok(())
}

/// One accepted step, its failure typed.
fn step<S: Observed>(
    sys: &mut S,
    stepper: &mut Stepper,
    t_to: f64,
    monitor: &mut Monitor,
) -> Result<(), SimError> {
    match stepper.step(sys, t_to) {
        Ok(()) => Ok(()),
        Err(StepError::StepSizeTooSmall { t, h, cause }) => {
            let y = stepper.y().to_vec();
            let cause = cause
                .map(|c| c.to_string())
                .or_else(|| monitor.nearest_pole(sys, t, &y));
            Err(SimError::StepSizeTooSmall { time: t, h, cause })
        }
        Err(StepError::System { t, error }) => Err(SimError::Loop { time: t, error }),
    }
}

/// Non-finite or diverged components of the state after a step.
fn check_state<S: Observed>(sys: &S, stepper: &Stepper, limits: Limits) -> Result<(), SimError> {
    let (t, y) = (stepper.t(), stepper.y());
    let guarded = &y[..sys.guarded()];
    let bad = guarded
        .iter()
        .position(|v| !v.is_finite() || v.abs() > limits.divergence_limit);
    let Some(i) = bad else { return Ok(()) };
    let (component, value) = (sys.component_name(i), y[i]);
    Err(match limits.rate {
        Some(rate) => SimError::UnstableRate {
            time: t,
            rate,
            component,
            value,
        },
        None if !value.is_finite() => SimError::NonFinite { time: t, component },
        None => SimError::Diverged {
            time: t,
            component,
            value,
            limit: limits.divergence_limit,
        },
    })
}

/// The first crossing of a barrier within the last step, located by bisection on the dense
/// output: `(time up to which samples are valid, the crossing)`.
fn crossing<S: Observed>(
    sys: &mut S,
    stepper: &Stepper,
    monitor: &mut Monitor,
    buf: &mut [f64],
) -> (f64, Option<SimError>) {
    let Some(v) = monitor.violated(sys, stepper.t(), stepper.y()) else {
        return (stepper.t(), None);
    };
    let (mut a, mut b) = (stepper.t_prev(), stepper.t());
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        stepper.interpolate(m, buf);
        if monitor.violated(sys, m, buf).is_some() {
            b = m;
        } else {
            a = m;
        }
    }
    // The clearance at the located crossing (just past it: not positive), for the summary.
    stepper.interpolate(b, buf);
    if v.robot && monitor.violated(sys, b, buf).is_some() {
        let layout = sys.controller().margin_layout();
        monitor.contact = monitor.clearance(layout, v.k).map(|c| (b, c));
    }
    let ctrl = sys.controller();
    let (layout, w) = (ctrl.margin_layout(), ctrl.weights());
    let e = SimError::BarrierCrossed {
        time: b,
        what: describe(layout, w, v),
        margin: layout.ids()[v.k],
        robot: v.robot,
    };
    (a, Some(e))
}
