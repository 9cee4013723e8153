//! The closed loops, both built on the controller component ([`aiauv_control::Controller`]):
//! - [`ContinuousLoop`]: ξ of (11) and the plant in one error-controlled ODE (the paper's figures);
//! - [`HeldLoop`]: the plant alone with the controller's command held between calls (zero-order
//!   hold), the controller called at its rate ([`crate::simulate_sampled`]) — the way a vehicle runs.

mod actuators;
mod continuous;
mod perception;
mod plant;
mod sampled;
mod sensors;
mod ticks;

pub use actuators::ActuatorConfig;
pub use continuous::ContinuousLoop;
pub use perception::{Perception, PerceptionConfig, PerceptionStats};
pub(crate) use plant::AiauvState;
pub use plant::{Clipping, SimPlant};
pub use sampled::{Hardware, HeldLoop};
pub use sensors::{SensorConfig, Sensors};

use crate::ode::OdeSystem;
use crate::record::{Recorder, Sample, Trajectory};
use aiauv_control::{ControlError, Controller};
use aiauv_model::ModelError;

/// Why a closed-loop right-hand side could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoopError {
    /// The controller refused (ξ on a pole of its weights, say).
    #[error(transparent)]
    Controller(#[from] ControlError),
    /// The plant refused (a mass matrix that lost definiteness).
    #[error(transparent)]
    Model(#[from] ModelError),
}

/// What the integration loop needs from a closed loop besides its right-hand side.
pub trait Observed: OdeSystem<Error = LoopError> {
    /// The controller.
    fn controller(&mut self) -> &mut Controller;
    /// Components `0..guarded()` of the state are checked for divergence (the quadratures after
    /// them are not).
    fn guarded(&self) -> usize;
    /// Name of component `i` of the state.
    fn component_name(&self, i: usize) -> String;
    /// Lets the controller observe the state `y` at `t` (reference, error state, world context)
    /// and returns the ξ it holds there.
    ///
    /// # Errors
    /// What the controller refuses of the measurement.
    fn observe<'a>(&'a mut self, t: f64, y: &'a [f64]) -> Result<&'a [f64], LoopError>;
    /// `[∫‖u‖² dt, ∫‖w_injected‖² dt]` in the state `y`.
    fn quadratures(&self, y: &[f64]) -> [f64; 2];
    /// One output row at `(t, y)`.
    fn record(&mut self, rec: &mut Recorder, t: f64, y: &[f64], out: &mut Trajectory);
    /// The commands the plant clipped over the rows recorded so far.
    fn clipping(&self) -> Clipping;
}

/// `[Σ u², Σ w_injected²]` of the controller's last evaluation (u the applied input).
fn squares(ctrl: &Controller, inject: bool) -> [f64; 2] {
    let (mut uu, mut ww) = (0.0, 0.0);
    for i in 0..ctrl.n() {
        let u = ctrl.u_applied()[i];
        let w = if inject { ctrl.w_star()[i] } else { 0.0 };
        uu += u * u;
        ww += w * w;
    }
    [uu, ww]
}

/// What a loop hands the recorder besides the controller.
struct RowInputs<'a> {
    t: f64,
    y: &'a [f64],
    /// `ẏ`, when the right-hand side could be evaluated.
    dy: Option<&'a [f64]>,
    /// Joint torques applied.
    tau: Option<&'a [f64]>,
    /// The u* of a held command, its filtered input and the filter's report.
    held: Option<(&'a [f64], &'a [f64], Option<aiauv_control::FilterReport>)>,
    /// What the sensors gave the controller, when not the truth.
    measured: Option<(&'a [f64], &'a [f64])>,
}

/// A row from the controller's evaluation at `(t, y)`.
fn record_row(
    ctrl: &mut Controller,
    plant: &SimPlant,
    rec: &mut Recorder,
    r: &RowInputs<'_>,
    out: &mut Trajectory,
) {
    let n = plant.n();
    let (q, qdot) = plant.joints(r.y);
    let o = plant.qdd_offset();
    let sample = Sample {
        t: r.t,
        q,
        qdot,
        qdd: r.dy.map(|d| &d[o..o + n]),
        u: r.held.map(|h| h.0),
        u_applied: r.held.map(|h| h.1),
        filter: r.held.and_then(|h| h.2),
        base: plant.base(r.y),
        tau: r.tau,
        thrust: plant.applied_thrust(),
        measured: r.measured,
    };
    rec.record(ctrl, &sample, out);
}
