//! Prediction of a closed-loop run from a candidate ξ(0), for the trajectory-constrained ξ(0)
//! search.
//!
//! Sec. V of the paper: whether the solution stays in the region Ω where (10) holds "depends, at
//! least in part, on the choice of ξ(0). Finding such a ξ(0) is not easy and often relies on much
//! trial and error. In addition, a new ξ(0) is required for every new motion." The barrier weights
//! keep `h2ᵀh2` finite only while the robot stays off their poles, and the strategies (12) have no
//! term that pushes the robot off a pole (u* sees the weights only through `P̄(ξ)`, at the
//! extension). The prediction makes the trial and error automatic: it integrates the scenario's
//! continuous closed loop from ξ(0) over a horizon, looking past contacts of the robot, and
//! returns the smallest margin to every pole the weights have (β ≠ 0): clearance of each
//! collision pair and of each link to each obstacle (m), and distance of each joint to its
//! physical limit (rad).

use super::{Predicted, Prediction};
use crate::closed_loop::{ContinuousLoop, Observed};
use crate::integrate::{Clock, Limits, advance};
use crate::monitor::Monitor;
use crate::ode::{OdeSystem, Stepper};
use crate::{DisturbanceMode, PredictSettings, Prepared, SimError};
use aiauv_control::{BarrierWeights, MarginEvent, MarginLayout, MarginValues};
use std::time::Instant;

/// What a predicted margin measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MarginKind {
    /// A barrier margin of the layout (position `k`): a surface clearance (m) or, for a joint,
    /// `q_phys,i - |q_i|` (rad).
    Barrier(usize),
    /// `τ_max - |τ_i|` of joint `i` (N·m): an actuator limit, not a pole of the weights.
    Torque(usize, f64),
}

/// The margins a prediction tracks: the poles of the weights (β ≠ 0), with readable names.
#[derive(Debug, Clone, PartialEq)]
pub struct MarginSet {
    /// What each margin is.
    pub kinds: Vec<MarginKind>,
    /// `predicted clearance of links 1 and 9`, `predicted physical limit of joint 3`, ...
    pub names: Vec<String>,
}

impl MarginSet {
    /// The margins of every pole of `w` (pairs if some β^c ≠ 0, joint i if β^l_i ≠ 0, every
    /// link–obstacle pair if some β^o ≠ 0 and the obstacle's weight ≠ 0).
    pub fn of(w: &BarrierWeights, layout: &MarginLayout) -> Self {
        let (mut kinds, mut names) = (Vec::new(), Vec::new());
        for (k, id) in layout.ids().iter().enumerate() {
            if !layout.has_pole(w, *id) {
                continue;
            }
            kinds.push(MarginKind::Barrier(k));
            names.push(layout.say(w, *id, MarginEvent::Predicted));
        }
        Self { kinds, names }
    }

    /// Adds the actuator limit `|τ_i| ≤ tau_max` of every joint.
    pub fn with_torque_limit(mut self, n: usize, tau_max: f64) -> Self {
        for i in 0..n {
            self.kinds.push(MarginKind::Torque(i, tau_max));
            self.names
                .push(format!("predicted torque margin of joint {} (N·m)", i + 1));
        }
        self
    }

    /// Number of margins.
    pub fn len(&self) -> usize {
        self.kinds.len()
    }

    /// Whether there is nothing to track (all β = 0).
    pub fn is_empty(&self) -> bool {
        self.kinds.is_empty()
    }
}

/// Integrates the continuous loop of `prep` from ξ(0) = `xi0` over `[0, horizon]` and writes the
/// smallest value of every margin of `set` over the samples (every `dt_out`) into `out`.
///
/// Contacts of the robot do not stop a prediction: their margins go negative and say by how
/// much. The closed loop itself can fail (the ξ configuration crosses a pole, the state becomes
/// non-finite or diverges, the step size collapses): then `out` holds the margins up to that
/// moment and the [`SimError`] is returned.
/// With a `deadline`, it stops with [`SimError::OverBudget`] once that has passed.
fn predict_margins(
    prep: &Prepared,
    set: &MarginSet,
    horizon: f64,
    xi0: &[f64],
    out: &mut [f64],
    deadline: Option<Instant>,
) -> Option<SimError> {
    out.iter_mut().for_each(|m| *m = f64::INFINITY);
    let (ctrl, plant) = match crate::simulate::parts(prep, xi0, prep.sim.dt_out) {
        Ok(p) => p,
        Err(error) => return Some(SimError::Loop { time: 0.0, error }),
    };
    let inject = prep.disturbance == DisturbanceMode::WorstCase;
    let mut sys = ContinuousLoop::new(ctrl, plant, prep.world.clone(), inject);
    let y0 = sys.initial_state(&prep.q0, &prep.qdot0, xi0);
    let mut values = MarginValues::new(prep.weights());
    let mut dy = vec![0.0; y0.len()];
    let torques = set
        .kinds
        .iter()
        .any(|k| matches!(k, MarginKind::Torque(..)));
    let mut stepper = Stepper::new(prep.sim.method, 0.0, &y0, 1e-3);
    let mut monitor = Monitor::new(prep.weights(), false);
    let mut clock = Clock::new(prep.sim.dt_out, horizon);
    let limits = Limits {
        max_steps: prep.sim.max_steps,
        divergence_limit: prep.sim.divergence_limit,
        rate: None,
        report: None,
        deadline,
    };
    let phys = &prep.physical_limit;
    let mut sample = |sys: &mut ContinuousLoop, t: f64, y: &[f64]| {
        // A loop without actuators reports no torque: its margins stay NaN, never met.
        let tau_ok = torques && sys.rhs(t, y, &mut dy).is_ok() && sys.ctrl.drives_torques();
        if sys.observe(t, y).is_err() {
            return;
        }
        let n = sys.ctrl.n();
        values.compute(sys.ctrl.weights(), &sys.ctrl.error_state()[..n]);
        let layout = sys.ctrl.margin_layout();
        for (m, kind) in out.iter_mut().zip(&set.kinds) {
            let v = match *kind {
                MarginKind::Barrier(k) => values.physical(layout, phys, k),
                MarginKind::Torque(i, max) if tau_ok => max - sys.ctrl.command()[i].abs(),
                MarginKind::Torque(..) => f64::NAN,
            };
            // NaN-propagating minimum: an unknown torque makes the margin unknown.
            *m = if v.is_nan() || m.is_nan() {
                f64::NAN
            } else {
                m.min(v)
            };
        }
    };
    advance(
        &mut sys,
        &mut stepper,
        horizon,
        &mut monitor,
        &mut clock,
        limits,
        &mut sample,
    )
    .err()
}

/// The prediction of the trajectory-constrained ξ(0) search: the scenario's own closed loop over
/// the horizon, every barrier margin of the weights kept at the clearance (joints within their
/// physical limits, torques within the limit). `None` when there is nothing to constrain:
/// without barrier weights (β = 0) there is no pole to keep off.
pub fn predictor(prep: &Prepared, settings: PredictSettings) -> Option<Predicted<'static>> {
    predictor_until(prep, settings, None)
}

/// [`predictor`] whose predicted runs stop at `deadline` (the search's time budget), so that a
/// search cannot outlast its budget by more than one step of each run in flight.
pub(crate) fn predictor_until(
    prep: &Prepared,
    settings: PredictSettings,
    deadline: Option<Instant>,
) -> Option<Predicted<'static>> {
    let own = prep.clone();
    let layout = MarginLayout::new(own.weights(), &own.world.names());
    let mut set = MarginSet::of(own.weights(), &layout);
    if let Some(tau) = settings.max_torque {
        set = set.with_torque_limit(own.n, tau);
    }
    if set.is_empty() {
        return None;
    }
    let required = set
        .kinds
        .iter()
        .map(|k| match k {
            MarginKind::Barrier(k) if layout.ids()[*k].is_joint_limit() => 0.0,
            MarginKind::Torque(..) => 0.0,
            MarginKind::Barrier(_) => settings.clearance,
        })
        .collect();
    let names = set.names.clone();
    let horizon = settings.horizon;
    let predict = move |xi0: &[f64]| -> Prediction {
        let mut out = vec![0.0; set.len()];
        let r = predict_margins(&own, &set, horizon, xi0, &mut out, deadline);
        Prediction {
            margins: out,
            failure: r.map(|e| (e.time() / horizon, e.to_string())),
        }
    };
    Some(Predicted {
        names,
        required,
        predict: Box::new(predict),
    })
}
