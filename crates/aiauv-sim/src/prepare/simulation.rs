//! The `[simulation]` section of a scenario.

use super::problems::Problems;
use crate::ode::Method;
use crate::spec::{IntegratorKind, Scenario, XiIntegratorKind};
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
    p.positive("simulation.t_end", sim.t_end);
    p.positive("simulation.dt_out", sim.dt_out);
    p.positive("simulation.rtol", sim.rtol);
    p.positive("simulation.atol", sim.atol);
    p.positive("simulation.rk4_step", sim.rk4_step);
    p.positive("simulation.divergence_limit", sim.divergence_limit);
    if sim.max_steps == 0 {
        p.push("simulation.max_steps", "= 0 must be at least 1");
    }
    if sim.dt_out > sim.t_end {
        p.push(
            "simulation.dt_out",
            format!(
                "= {} is longer than simulation.t_end = {}",
                sim.dt_out, sim.t_end
            ),
        );
    }
    if let Some(r) = sim.controller_rate {
        if !(r > 0.0 && r.is_finite() && r <= 1e6) {
            p.push(
                "simulation.controller_rate",
                format!("= {r} Hz must be a finite rate in (0, 1e6] Hz"),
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
    SimSettings {
        xi_integrator: match sim.xi_integrator {
            XiIntegratorKind::Euler => XiIntegrator::Euler { substeps },
            XiIntegratorKind::Heun => XiIntegrator::Heun { substeps },
            XiIntegratorKind::Rk4 => XiIntegrator::Rk4 { substeps },
            XiIntegratorKind::Adaptive => XiIntegrator::Adaptive {
                tol: sim.xi_tolerance,
                max_substeps: substeps,
            },
        },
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
    }
}
