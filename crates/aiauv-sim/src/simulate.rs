//! The two ways to simulate a prepared scenario with the controller component:
//! [`simulate`] (continuous: ξ and the plant in one error-controlled ODE, the paper's figures)
//! and [`simulate_sampled`] (the controller called at its rate, its command held in between).

use crate::closed_loop::{ContinuousLoop, HeldLoop, Observed, SimPlant};
use crate::integrate::{Clock, Limits, advance};
use crate::monitor::Monitor;
use crate::ode::{Method, Stats, StepError, Stepper};
use crate::record::{Recorder, Trajectory};
use crate::{HeldMethod, LoopError, Prepared, SimError};
use aiauv_control::Controller;
use aiauv_model::ModelError;

/// Controller calls of a sampled-data run whose command was not the full one: each a typed
/// outcome of [`aiauv_control::Controller::update`] (its work bounded, a command still given).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct DegradedCalls {
    /// The ξ step ran out of its substeps (`simulation.xi_substeps`) and kept the partial step.
    pub xi_truncated: usize,
    /// The game could not give a command: the braking nominal was filtered and applied.
    pub game_fallback: usize,
    /// The filter ran out of its QP budget (`filter.max_qp_iterations`) and held the last
    /// call's inputs.
    pub filter_held: usize,
}

/// What a simulation produced.
#[derive(Debug, Clone)]
pub struct Simulated {
    /// Samples.
    pub trajectory: Trajectory,
    /// Integrator counters.
    pub stats: Stats,
    /// Why the run stopped early.
    pub failure: Option<SimError>,
    /// `[∫‖u‖² dt, ∫‖w_injected‖² dt]` up to the last step.
    pub quadratures: [f64; 2],
    /// Controller calls (sampled-data runs; 0 for the continuous loop).
    pub controller_calls: usize,
    /// The commands the plant clipped (beyond their limits), at the output samples.
    pub clipping: crate::closed_loop::Clipping,
    /// A contact that stopped the run: its time and the surface clearance there (m, ≤ 0).
    pub contact: Option<(f64, f64)>,
    /// Wall-clock time (s) of each controller call of a sampled-data run, in order (empty for
    /// the continuous loop): the control step's cost along a real run, its worst case included.
    pub call_seconds: Vec<f64>,
    /// The work of each call of [`Self::call_seconds`]: ξ substeps tried, solves of the filter's
    /// program, QP iterations of all its solves (warm attempts given up included), rows built
    /// (zeros without a filter).
    pub call_work: Vec<[usize; 4]>,
    /// Calls that gave a command other than the full one (sampled-data runs; `None` for the
    /// continuous loop).
    pub degraded: Option<DegradedCalls>,
    /// What the perception did (`[perception]` runs).
    pub perception: Option<crate::closed_loop::PerceptionStats>,
}

/// The controller (ξ(0) = `xi0`, called every `period`) and the plant of a prepared run.
pub(crate) fn parts(
    prep: &Prepared,
    xi0: &[f64],
    period: f64,
) -> Result<(Controller, SimPlant), crate::LoopError> {
    let ctrl = prep.controller(xi0, period)?;
    let plant: Result<SimPlant, ModelError> =
        SimPlant::new(&prep.plant, &prep.vehicle, &prep.q_d0());
    Ok((ctrl, plant?))
}

fn failed_to_start(prep: &Prepared, e: impl Into<crate::LoopError>) -> Simulated {
    Simulated {
        trajectory: Trajectory {
            layout: prep.columns.clone(),
            values: Vec::new(),
        },
        stats: Stats::default(),
        failure: Some(SimError::Loop {
            time: 0.0,
            error: e.into(),
        }),
        quadratures: [0.0; 2],
        controller_calls: 0,
        clipping: Default::default(),
        contact: None,
        call_seconds: Vec::new(),
        call_work: Vec::new(),
        degraded: None,
        perception: None,
    }
}

/// The continuous closed loop from `q(0)`, `q̇(0)`, ξ(0) = `xi0`, over `[0, t_end]`, sampled every
/// `dt_out`; stops with a typed [`SimError`] on a barrier crossing, a non-finite state, divergence
/// or a refusal of the loop, keeping the samples up to then. Never panics on a failing run.
pub fn simulate(prep: &Prepared, xi0: &[f64]) -> Simulated {
    let (ctrl, plant) = match parts(prep, xi0, prep.sim.dt_out) {
        Ok(p) => p,
        Err(e) => return failed_to_start(prep, e),
    };
    let inject = prep.disturbance == crate::DisturbanceMode::WorstCase;
    let mut sys = ContinuousLoop::new(ctrl, plant, prep.world.clone(), inject);
    let y0 = sys.initial_state(&prep.q0, &prep.qdot0, xi0);
    let schedule = Schedule::continuous(prep.sim.t_end);
    run_loop(
        prep,
        &mut sys,
        &y0,
        prep.sim.method,
        schedule,
        |_, _, _, _| Ok(()),
    )
}

/// The sampled-data loop: the controller called every `1 / controller_rate` s (its ξ advanced by
/// its own discretisation), the plant integrated in between with the command held. A rate too
/// slow for stability stops with [`SimError::UnstableRate`].
///
/// With `[hardware]` the controller reads the sensors and its commands pass the computation
/// delay and the actuator dynamics ([`crate::closed_loop::Hardware`]). With
/// `held_integrator = "rk4"` each period takes a fixed number of RK4 steps ([`held_steps`]),
/// without an evaluation at its end.
pub fn simulate_sampled(prep: &Prepared, xi0: &[f64], rate: f64) -> Simulated {
    let period = 1.0 / rate;
    let (ctrl, plant) = match parts(prep, xi0, period) {
        Ok(p) => p,
        Err(e) => return failed_to_start(prep, e),
    };
    let inject = prep.disturbance == crate::DisturbanceMode::WorstCase;
    let mut sys = HeldLoop::new(ctrl, plant, prep.world.clone(), inject);
    if let Some(hw) = &prep.hardware {
        sys = sys.with_hardware(hw, period, prep.sim.t_end);
    }
    if let Some(pc) = &prep.perception {
        sys = match sys.with_perception(pc, period) {
            Ok(s) => s,
            Err(e) => return failed_to_start(prep, e),
        };
    }
    let y0 = sys.initial_state(&prep.q0, &prep.qdot0);
    let method = match prep.sim.held {
        HeldMethod::Adaptive => prep.sim.method,
        HeldMethod::Rk4 { steps, tolerance } => {
            let m = match steps {
                Some(m) => m,
                None => match held_steps(&sys, &y0, period, tolerance) {
                    Ok(m) => m,
                    Err(e) => return failed_to_start(prep, e),
                },
            };
            Method::Rk4 {
                h: period / m as f64,
            }
        }
    };
    let delay = prep.hardware.as_ref().map_or(0.0, |h| h.actuators.delay);
    let schedule = Schedule::sampled(period, delay);
    let mut seconds = Vec::with_capacity((prep.sim.t_end * rate) as usize + 2);
    let mut work = Vec::with_capacity(seconds.capacity());
    let mut degraded = DegradedCalls::default();
    let mut out = run_loop(prep, &mut sys, &y0, method, schedule, |sys, t, y, call| {
        if !call {
            sys.deliver(t);
            return Ok(());
        }
        let start = std::time::Instant::now();
        let r = sys.call(t, y);
        seconds.push(start.elapsed().as_secs_f64());
        let c = &sys.ctrl;
        match c.status() {
            aiauv_control::UpdateStatus::XiTruncated { .. } => degraded.xi_truncated += 1,
            aiauv_control::UpdateStatus::Fallback { .. } => degraded.game_fallback += 1,
            aiauv_control::UpdateStatus::Nominal => {}
        }
        if c.filter().is_some_and(|f| f.report().held) {
            degraded.filter_held += 1;
        }
        work.push(match c.filter() {
            Some(f) => [c.xi_substeps(), f.solves(), f.qp_work(), f.rows_built()],
            None => [c.xi_substeps(), 0, 0, 0],
        });
        r.map_err(|error| SimError::Loop { time: t, error })
    });
    out.controller_calls = seconds.len();
    out.call_seconds = seconds;
    out.call_work = work;
    out.degraded = Some(degraded);
    out.perception = sys.perception().map(|p| p.stats());
    out
}

/// RK4 steps per period of `held_integrator = "rk4"` without `held_steps`: the fewest `m` whose
/// error over one period, estimated over the first (the first command held, from `y0`) by step
/// doubling, meets `|e_i| ≤ tol (1 + |y_i|)`. One step's error is `e₁ ≈ (16/15) |y₁ − y₂|`
/// (`y₁` one step of `T`, `y₂` two of `T/2`; RK4's local error is O(h⁵)), and `m` steps make
/// it `≈ m C (T/m)⁵ = e₁ / m⁴`: `m = ⌈(e₁ / tol)^¼⌉`, at most [`crate::MAX_HELD_STEPS`].
///
/// # Errors
/// What the loop refuses in the first call or period.
pub fn held_steps(sys: &HeldLoop, y0: &[f64], period: f64, tol: f64) -> Result<usize, LoopError> {
    let mut s = sys.clone();
    s.call(0.0, y0)?;
    let mut over = |k: usize| -> Result<Vec<f64>, LoopError> {
        let mut st = Stepper::new(
            Method::Rk4 {
                h: period / k as f64,
            },
            0.0,
            y0,
            0.0,
        );
        st.set_lazy_stop(true);
        while st.t() < period {
            st.step(&mut s, period).map_err(|e| match e {
                StepError::System { error, .. } => error,
                StepError::StepSizeTooSmall { cause, .. } => {
                    cause.unwrap_or(LoopError::Model(ModelError::NonFinite {
                        field: "the held step".into(),
                        value: f64::NAN,
                        why: "a fixed step does not shrink".into(),
                    }))
                }
            })?;
        }
        Ok(st.y().to_vec())
    };
    let (one, two) = (over(1)?, over(2)?);
    let e1 = one
        .iter()
        .zip(&two)
        .map(|(a, b)| 16.0 / 15.0 * (a - b).abs() / (tol * (1.0 + b.abs())))
        .fold(0.0, f64::max);
    let m = if e1.is_finite() {
        e1.powf(0.25).ceil().max(1.0) as usize
    } else {
        crate::MAX_HELD_STEPS
    };
    Ok(m.clamp(1, crate::MAX_HELD_STEPS))
}

/// Where a loop's segments start and end and which of them start with a controller call:
/// one a period, or (a computation delay that is not a whole number of periods) two, the
/// second starting when the command in flight comes due.
#[derive(Debug, Clone, Copy)]
struct Schedule {
    period: f64,
    /// The time into a period at which a delayed command comes due.
    due: Option<f64>,
    sampled: bool,
}

impl Schedule {
    fn continuous(t_end: f64) -> Self {
        Self {
            period: t_end,
            due: None,
            sampled: false,
        }
    }

    fn sampled(period: f64, delay: f64) -> Self {
        let frac = delay - (delay / period).floor() * period;
        let whole = frac < 1e-9 * period || frac > period * (1.0 - 1e-9);
        Self {
            period,
            due: (!whole).then_some(frac),
            sampled: true,
        }
    }

    /// Segment `j`: `(start, end, starts with a call)`, the end clipped to `t_end`.
    fn segment(&self, j: usize, t_end: f64) -> (f64, f64, bool) {
        let p = self.period;
        match self.due {
            None => (j as f64 * p, ((j + 1) as f64 * p).min(t_end), true),
            Some(d) => {
                let k = (j / 2) as f64;
                if j.is_multiple_of(2) {
                    (k * p, (k * p + d).min(t_end), true)
                } else {
                    (k * p + d, ((k + 1.0) * p).min(t_end), false)
                }
            }
        }
    }
}

/// A loop from `y0`: one segment per controller period (sampled-data, `before_segment` calls the
/// controller when the segment starts with a call) or one segment over the whole run
/// (continuous).
fn run_loop<S: Observed>(
    prep: &Prepared,
    sys: &mut S,
    y0: &[f64],
    method: Method,
    schedule: Schedule,
    mut before_segment: impl FnMut(&mut S, f64, &[f64], bool) -> Result<(), SimError>,
) -> Simulated {
    let sim = &prep.sim;
    let mut traj = Trajectory {
        layout: prep.columns.clone(),
        values: Vec::with_capacity(prep.columns.len() * ((sim.t_end / sim.dt_out) as usize + 2)),
    };
    let mut rec = Recorder::new(prep.weights(), &prep.columns);
    let mut monitor = Monitor::new(prep.weights(), true);
    let mut stepper = Stepper::new(method, 0.0, y0, 1e-3);
    // A fixed step does not evaluate the held command's right-hand side at a period's end.
    stepper.set_lazy_stop(schedule.sampled && matches!(sim.held, HeldMethod::Rk4 { .. }));
    let mut clock = Clock::new(sim.dt_out, sim.t_end);
    let limits = Limits {
        max_steps: sim.max_steps,
        divergence_limit: sim.divergence_limit,
        rate: schedule.sampled.then(|| 1.0 / schedule.period),
        report: crate::progress::observed().then_some(sim.t_end),
        deadline: sim.max_wall_seconds.and_then(|s| {
            std::time::Instant::now().checked_add(std::time::Duration::try_from_secs_f64(s).ok()?)
        }),
    };
    let mut failure = None;
    let mut y = y0.to_vec();
    let mut j = 0usize;
    loop {
        let (t0, t1, call) = schedule.segment(j, sim.t_end);
        if t0 >= sim.t_end - 1e-12 * sim.t_end.max(1.0) {
            break;
        }
        y.copy_from_slice(stepper.y());
        if let Err(e) = before_segment(sys, t0, &y, call) {
            if traj.is_empty() {
                // Keep the start, so that a run refused at its first call still shows it.
                sys.record(&mut rec, t0, &y, &mut traj);
            }
            failure = Some(e);
            break;
        }
        if j > 0 {
            stepper.reset(t0, &y, stepper.next_step().min(t1 - t0));
        }
        let r = advance(
            sys,
            &mut stepper,
            t1,
            &mut monitor,
            &mut clock,
            limits,
            &mut |s, t, y| s.record(&mut rec, t, y, &mut traj),
        );
        if let Err(e) = r {
            failure = Some(e);
            break;
        }
        j += 1;
    }
    let quadratures = sys.quadratures(stepper.y());
    Simulated {
        trajectory: traj,
        stats: stepper.stats(),
        failure,
        quadratures,
        controller_calls: 0,
        clipping: sys.clipping(),
        contact: monitor.contact,
        call_seconds: Vec::new(),
        call_work: Vec::new(),
        degraded: None,
        perception: None,
    }
}

/// The controller a simulation would start with (for users' own loops and the benches).
///
/// # Errors
/// What [`Prepared::controller`] refuses.
pub fn controller_for(
    prep: &Prepared,
    xi0: &[f64],
) -> Result<Controller, aiauv_control::ControlError> {
    prep.controller(xi0, prep.sim.controller_period())
}
