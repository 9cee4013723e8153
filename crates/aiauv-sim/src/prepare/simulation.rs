//! The `[simulation]` section of a scenario.

use super::problems::{Bound, Problems, num};
use crate::ode::Method;
use crate::spec::{HeldIntegratorKind, IntegratorKind, Scenario, SimulationSpec, XiIntegratorKind};
use aiauv_control::XiIntegrator;

/// Integration and output settings, validated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Final time (s).
    pub t_end: f64,
    /// Output sample interval (s).
    pub dt_out: f64,
    /// Integrator.
    pub method: Method,
    /// Accepted-step budget.
    pub max_steps: usize,
    /// Divergence limit on every state component.
    pub divergence_limit: f64,
    /// Controller rate (Hz) of a sampled-data run; `None`: continuous.
    pub controller_rate: Option<f64>,
    /// How the controller advances ξ between calls.
    pub xi_integrator: XiIntegrator,
    /// The sampled-data controller's fall-back, if any.
    pub fallback: Option<aiauv_control::Fallback>,
    /// Wall-clock budget (s) of the simulation, if any.
    pub max_wall_seconds: Option<f64>,
    /// How a sampled-data run integrates the plant over a period.
    pub held: HeldMethod,
}

/// How a sampled-data run integrates the plant over one controller period, the command held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HeldMethod {
    /// [`SimSettings::method`], restarted at every call.
    Adaptive,
    /// Fixed RK4 steps: `steps` a period, or (none) the fewest whose estimated error over the
    /// first period meets `tolerance` ([`crate::simulate_sampled`]).
    Rk4 {
        /// Steps per period.
        steps: Option<usize>,
        /// Error target per period: `|e_i| ≤ tolerance (1 + |y_i|)`.
        tolerance: f64,
    },
}

impl SimSettings {
    /// The period of the controller calls: `1 / controller_rate`, or `dt_out` for the continuous
    /// loop (where ξ is integrated with the plant and the period only matters to `update`).
    pub fn controller_period(&self) -> f64 {
        self.controller_rate.map_or(self.dt_out, |r| 1.0 / r)
    }
}

/// Reads and checks `[simulation]`.
pub(super) fn settings(s: &Scenario, p: &mut Problems) -> SimSettings {
    let sim = &s.simulation;
    check_run(s, p);
    let xi_integrator = xi_integrator(sim, p);
    if let Some(w) = sim.max_wall_seconds {
        p.positive("simulation.max_wall_seconds", w);
    }
    if let Some(k) = sim.fallback {
        p.positive("simulation.fallback", k);
    }
    let held = held_method(sim, p);
    SimSettings {
        held,
        xi_integrator,
        fallback: sim
            .fallback
            .map(|damping| aiauv_control::Fallback { damping }),
        t_end: sim.t_end,
        dt_out: sim.dt_out,
        method: match sim.integrator {
            IntegratorKind::Dopri5 => Method::Dopri5 {
                rtol: sim.rtol,
                atol: sim.atol,
            },
            IntegratorKind::Rk4 => Method::Rk4 { h: sim.rk4_step },
        },
        max_steps: sim.max_steps,
        divergence_limit: sim.divergence_limit,
        controller_rate: sim.controller_rate,
        max_wall_seconds: sim.max_wall_seconds,
    }
}

/// The run's span, sampling, tolerances, budget and controller rate.
fn check_run(s: &Scenario, p: &mut Problems) {
    let sim = &s.simulation;
    p.positive("simulation.t_end", sim.t_end);
    p.positive("simulation.dt_out", sim.dt_out);
    if let Some(why) = Bound::PositiveUpTo(1.0).refuses(sim.rtol, "") {
        p.push(
            "simulation.rtol",
            format!("= {} {why} (a relative tolerance)", num(sim.rtol)),
        );
    }
    p.positive("simulation.atol", sim.atol);
    p.positive("simulation.rk4_step", sim.rk4_step);
    p.positive("simulation.divergence_limit", sim.divergence_limit);
    if sim.columns == crate::ColumnSet::State && s.tip.is_some() {
        p.push(
            "simulation.columns",
            "= \"state\" cannot record a run with [tip]: its joint reference is solved at each \
             evaluation of the closed loop, which the state alone does not make; use \"all\"",
        );
    }
    if sim.max_steps == 0 {
        p.push("simulation.max_steps", "= 0 must be at least 1");
    }
    let valid = |v: f64| v > 0.0 && v.is_finite();
    if valid(sim.dt_out) && valid(sim.t_end) && sim.dt_out > sim.t_end {
        p.push(
            "simulation.dt_out",
            format!(
                "= {} s is longer than simulation.t_end = {} s",
                num(sim.dt_out),
                num(sim.t_end)
            ),
        );
    }
    if let Some(r) = sim.controller_rate {
        if !(r > 0.0 && r.is_finite() && r <= super::perception::MAX_RATE) {
            p.push(
                "simulation.controller_rate",
                format!(
                    "= {r} Hz must be a finite rate in (0, {:e}] Hz",
                    super::perception::MAX_RATE
                ),
            );
        } else if 1.0 / r > sim.t_end {
            p.push(
                "simulation.controller_rate",
                format!(
                    "= {r} Hz calls the controller less than once in simulation.t_end = {} s",
                    sim.t_end
                ),
            );
        }
    }
}

/// How the sampled-data controller advances ξ over a period (`xi_integrator`, `xi_substeps`,
/// `xi_tolerance`).
fn xi_integrator(sim: &crate::spec::SimulationSpec, p: &mut Problems) -> XiIntegrator {
    let adaptive = sim.xi_integrator == XiIntegratorKind::Adaptive;
    let substeps = sim
        .xi_substeps
        .unwrap_or(if adaptive { 100_000 } else { 1 });
    if substeps == 0 || substeps > 1_000_000 {
        p.push(
            "simulation.xi_substeps",
            format!("= {substeps} must be between 1 and 1000000"),
        );
    }
    if adaptive {
        p.positive("simulation.xi_tolerance", sim.xi_tolerance);
    }
    let substeps = substeps.max(1);
    match sim.xi_integrator {
        XiIntegratorKind::Euler => XiIntegrator::Euler { substeps },
        XiIntegratorKind::Heun => XiIntegrator::Heun { substeps },
        XiIntegratorKind::Rk4 => XiIntegrator::Rk4 { substeps },
        XiIntegratorKind::Adaptive => XiIntegrator::Adaptive {
            tol: sim.xi_tolerance,
            max_substeps: substeps,
        },
    }
}

/// How the plant is integrated between controller calls (`held_integrator`, `held_steps`,
/// `held_tolerance`).
fn held_method(sim: &crate::spec::SimulationSpec, p: &mut Problems) -> HeldMethod {
    let held = match sim.held_integrator {
        HeldIntegratorKind::Adaptive => HeldMethod::Adaptive,
        HeldIntegratorKind::Rk4 => {
            if let Some(k) = sim.held_steps
                && !(1..=MAX_HELD_STEPS).contains(&k)
            {
                p.push(
                    "simulation.held_steps",
                    format!("= {k} must be between 1 and {MAX_HELD_STEPS}"),
                );
            }
            if let Some(why) = Bound::PositiveUpTo(1.0).refuses(sim.held_tolerance, "") {
                p.push(
                    "simulation.held_tolerance",
                    format!(
                        "= {} {why} (an error target per period)",
                        num(sim.held_tolerance)
                    ),
                );
            }
            HeldMethod::Rk4 {
                steps: sim.held_steps,
                tolerance: sim.held_tolerance,
            }
        }
    };
    if sim.held_integrator != HeldIntegratorKind::Adaptive && sim.controller_rate.is_none() {
        p.push(
            "simulation.held_integrator",
            "integrates the plant between controller calls: set simulation.controller_rate",
        );
    }
    if sim.held_steps.is_some() && sim.held_integrator != HeldIntegratorKind::Rk4 {
        p.push(
            "simulation.held_steps",
            "counts the steps of simulation.held_integrator = \"rk4\": set it",
        );
    }
    held
}

/// Most RK4 steps a period of `held_integrator = "rk4"`.
pub const MAX_HELD_STEPS: usize = 64;

/// Bytes per value of `trajectory.csv` (19–22 measured on the built-ins: shortest round-trip
/// decimals and a comma).
pub const CSV_BYTES_PER_VALUE: f64 = 21.0;

/// Bytes per value held in memory during a run: the samples and one copy of them.
pub const MEMORY_BYTES_PER_VALUE: f64 = 16.0;

/// What a run will write and hold, estimated before it starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Estimate {
    /// Output samples.
    pub samples: f64,
    /// Columns per sample.
    pub columns: usize,
    /// Size of `trajectory.csv` (MB).
    pub output_mb: f64,
    /// Memory of the samples (MB).
    pub memory_mb: f64,
}

impl Estimate {
    /// The estimate for these settings and this many columns.
    pub fn new(sim: &SimulationSpec, columns: usize) -> Self {
        let samples = (sim.t_end / sim.dt_out).floor() + 1.0;
        let values = samples * columns as f64;
        Self {
            samples,
            columns,
            output_mb: values * CSV_BYTES_PER_VALUE / 1e6,
            memory_mb: values * MEMORY_BYTES_PER_VALUE / 1e6,
        }
    }
}

/// Refuses a run whose estimated output or memory exceeds the scenario's limits.
pub(super) fn resources(sim: &SimulationSpec, columns: usize, p: &mut Problems) -> Estimate {
    let e = Estimate::new(sim, columns);
    p.positive("simulation.max_output_mb", sim.max_output_mb);
    p.positive("simulation.max_memory_mb", sim.max_memory_mb);
    let what = format!(
        "= {} s at simulation.dt_out = {} s is {:.3e} samples of {columns} columns",
        num(sim.t_end),
        num(sim.dt_out),
        e.samples
    );
    if e.output_mb > sim.max_output_mb {
        p.push(
            "simulation.t_end",
            format!(
                "{what}: trajectory.csv would take about {:.0} MB, more than simulation.max_output_mb = {} MB; \
                 raise that key, shorten t_end or lengthen dt_out",
                e.output_mb, sim.max_output_mb
            ),
        );
    }
    if e.memory_mb > sim.max_memory_mb {
        p.push(
            "simulation.t_end",
            format!(
                "{what}: the samples would take about {:.0} MB of memory, more than simulation.max_memory_mb = {} MB; \
                 raise that key, shorten t_end or lengthen dt_out",
                e.memory_mb, sim.max_memory_mb
            ),
        );
    }
    e
}
