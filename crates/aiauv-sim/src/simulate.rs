//! The two ways to simulate a prepared scenario with the controller component:
//! [`simulate`] (continuous: ξ and the plant in one error-controlled ODE, the paper's figures)
//! and [`simulate_sampled`] (the controller called at its rate, its command held in between).

use crate::closed_loop::{ContinuousLoop, HeldLoop, Observed, SimPlant};
use crate::integrate::{Clock, Limits, advance};
use crate::monitor::Monitor;
use crate::ode::{Stats, Stepper};
use crate::record::{Recorder, Trajectory};
use crate::{Prepared, SimError};
use aiauv_control::Controller;
use aiauv_model::ModelError;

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
    run_loop(prep, &mut sys, &y0, None, |_, _, _| Ok(()))
}

/// The sampled-data loop: the controller called every `1 / controller_rate` s (its ξ advanced by
/// its own discretisation), the plant integrated in between with the command held. A rate too
/// slow for stability stops with [`SimError::UnstableRate`].
pub fn simulate_sampled(prep: &Prepared, xi0: &[f64], rate: f64) -> Simulated {
    let (ctrl, plant) = match parts(prep, xi0, 1.0 / rate) {
        Ok(p) => p,
        Err(e) => return failed_to_start(prep, e),
    };
    let inject = prep.disturbance == crate::DisturbanceMode::WorstCase;
    let mut sys = HeldLoop::new(ctrl, plant, prep.world.clone(), inject);
    let y0 = sys.initial_state(&prep.q0, &prep.qdot0);
    let mut seconds = Vec::with_capacity((prep.sim.t_end * rate) as usize + 2);
    let mut out = run_loop(prep, &mut sys, &y0, Some(rate), |sys, t, y| {
        let start = std::time::Instant::now();
        let r = sys.call(t, y);
        seconds.push(start.elapsed().as_secs_f64());
        r.map_err(|error| SimError::Loop { time: t, error })
    });
    out.controller_calls = seconds.len();
    out.call_seconds = seconds;
    out
}

/// A loop from `y0`: one segment per controller period (sampled-data, `before_segment` calls the
/// controller) or one segment over the whole run (continuous).
fn run_loop<S: Observed>(
    prep: &Prepared,
    sys: &mut S,
    y0: &[f64],
    rate: Option<f64>,
    mut before_segment: impl FnMut(&mut S, f64, &[f64]) -> Result<(), SimError>,
) -> Simulated {
    let sim = &prep.sim;
    let mut traj = Trajectory {
        layout: prep.columns.clone(),
        values: Vec::with_capacity(prep.columns.len() * ((sim.t_end / sim.dt_out) as usize + 2)),
    };
    let mut rec = Recorder::new(prep.weights(), &prep.columns);
    let mut monitor = Monitor::new(prep.weights(), true);
    let mut stepper = Stepper::new(sim.method, 0.0, y0, 1e-3);
    let mut clock = Clock::new(sim.dt_out, sim.t_end);
    let limits = Limits {
        max_steps: sim.max_steps,
        divergence_limit: sim.divergence_limit,
        rate,
        report: crate::progress::observed().then_some(sim.t_end),
        deadline: sim.max_wall_seconds.and_then(|s| {
            std::time::Instant::now().checked_add(std::time::Duration::try_from_secs_f64(s).ok()?)
        }),
    };
    let period = limits.rate.map_or(sim.t_end, |r| 1.0 / r);
    let mut failure = None;
    let mut k = 0usize;
    loop {
        let t0 = k as f64 * period;
        if t0 >= sim.t_end - 1e-12 * sim.t_end.max(1.0) {
            break;
        }
        let t1 = ((k + 1) as f64 * period).min(sim.t_end);
        let y = stepper.y().to_vec();
        if let Err(e) = before_segment(sys, t0, &y) {
            if traj.is_empty() {
                // Keep the start, so that a run refused at its first call still shows it.
                sys.record(&mut rec, t0, &y, &mut traj);
            }
            failure = Some(e);
            break;
        }
        if k > 0 {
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
        k += 1;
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
