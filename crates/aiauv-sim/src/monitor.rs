//! Barrier crossings: after every accepted step, the margins of the robot's configuration (a
//! contact, a joint past its barrier) and of the ξ configuration (the weights passing a pole) are
//! checked; a sign change is located by bisection on the dense output.

use crate::closed_loop::Observed;
use aiauv_control::{BarrierWeights, MarginEvent, MarginLayout, MarginValues};

/// A margin that is not positive.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Violation {
    /// Of the robot (`true`) or of the ξ configuration.
    pub robot: bool,
    /// Position in the layout.
    pub k: usize,
}

/// The monitor's buffers.
#[derive(Debug, Clone)]
pub(crate) struct Monitor {
    robot: MarginValues,
    xi: MarginValues,
    xi_q: Vec<f64>,
    qe: Vec<f64>,
    /// Whether contacts of the robot stop the run (a prediction looks past them).
    robot_contacts: bool,
    /// A state-sized buffer of the integration loop (dense output), kept across its segments.
    pub(crate) buf: Vec<f64>,
    /// The time and surface clearance (m, not positive) of a located contact of the robot (a
    /// pair or an obstacle; not a joint past its barrier).
    pub(crate) contact: Option<(f64, f64)>,
}

impl Monitor {
    pub(crate) fn new(w: &BarrierWeights, robot_contacts: bool) -> Self {
        let n = w.q_d.len();
        Self {
            robot: MarginValues::new(w),
            xi: MarginValues::new(w),
            xi_q: vec![0.0; n],
            qe: vec![0.0; n],
            robot_contacts,
            buf: Vec::new(),
            contact: None,
        }
    }

    /// The surface clearance (m) of robot margin `k` at the last check, when it is a pair or an
    /// (obstacle, link) pair.
    pub(crate) fn clearance(&self, layout: &MarginLayout, k: usize) -> Option<f64> {
        let id = layout.ids()[k];
        id.is_contact().then(|| self.robot.physical(layout, &[], k))
    }

    /// The first margin (robot, then ξ) that is not positive at `(t, y)`.
    pub(crate) fn violated<S: Observed>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Option<Violation> {
        let n = self.qe.len();
        let xi = sys.observe(t, y).ok()?;
        self.xi_q.copy_from_slice(&xi[..n]);
        let ctrl = sys.controller();
        self.qe.copy_from_slice(&ctrl.error_state()[..n]);
        let (w, layout) = (ctrl.weights(), ctrl.margin_layout());
        if self.robot_contacts {
            self.robot.compute(w, &self.qe);
            if let Some(k) = (0..layout.len()).find(|&k| !(self.robot.pole(layout, w, k) > 0.0)) {
                return Some(Violation { robot: true, k });
            }
        }
        // After a step, the controller's last evaluation at ξ is that of the step's end.
        self.xi
            .compute_reusing(w, &self.xi_q, ctrl.game().cache_at_xi());
        (0..layout.len())
            .find(|&k| !(self.xi.pole(layout, w, k) > 0.0) && layout.has_pole(w, layout.ids()[k]))
            .map(|k| Violation { robot: false, k })
    }

    /// The pole of the weights nearest to the ξ configuration at `(t, y)`, described: why a
    /// step size collapses (the weights, evaluated at ξ, are stiff next to a pole).
    pub(crate) fn nearest_pole<S: Observed>(
        &mut self,
        sys: &mut S,
        t: f64,
        y: &[f64],
    ) -> Option<String> {
        let n = self.qe.len();
        let xi = sys.observe(t, y).ok()?;
        self.xi_q.copy_from_slice(&xi[..n]);
        let ctrl = sys.controller();
        let (w, layout) = (ctrl.weights(), ctrl.margin_layout());
        self.xi.compute(w, &self.xi_q);
        let (k, m) = (0..layout.len())
            .filter(|&k| layout.has_pole(w, layout.ids()[k]))
            .map(|k| (k, self.xi.pole(layout, w, k)))
            .min_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))?;
        let what = layout.say(w, layout.ids()[k], MarginEvent::XiNear);
        Some(format!(
            "nearest pole of the weights, margin {m:.1e}: {what}"
        ))
    }
}

/// What a violation means, in words.
pub(crate) fn describe(layout: &MarginLayout, w: &BarrierWeights, v: Violation) -> String {
    let event = if v.robot {
        MarginEvent::Crossed
    } else {
        MarginEvent::XiCrossed
    };
    layout.say(w, layout.ids()[v.k], event)
}
