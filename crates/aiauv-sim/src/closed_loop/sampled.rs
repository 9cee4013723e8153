//! The plant with the controller's command held between calls (zero-order hold):
//! state `[plant, ∫‖u‖², ∫‖w_injected‖²]`, the controller's ξ advanced by its own
//! [`aiauv_control::Controller::update`].

use super::{LoopError, Observed, RowInputs, SimPlant, record_row, squares};
use crate::World;
use crate::ode::OdeSystem;
use crate::record::{Recorder, Trajectory};
use aiauv_control::{Controller, ObstacleState};

/// The plant under a held command, and the controller that computes it at each call.
#[derive(Debug, Clone)]
pub struct HeldLoop {
    /// The controller component.
    pub ctrl: Controller,
    /// The plant.
    pub plant: SimPlant,
    world: World,
    obstacles: Vec<ObstacleState>,
    inject: bool,
    command: Vec<f64>,
    u_held: Vec<f64>,
    u_applied: Vec<f64>,
    report: Option<aiauv_control::FilterReport>,
    squares: [f64; 2],
    xi: Vec<f64>,
    dy: Vec<f64>,
}

impl HeldLoop {
    /// The loop; `inject` says whether the controller adds `w*`.
    pub fn new(ctrl: Controller, plant: SimPlant, world: World, inject: bool) -> Self {
        let n = ctrl.n();
        Self {
            obstacles: world.state_buffer(),
            dy: vec![0.0; plant.dim() + 2],
            command: vec![0.0; n],
            u_held: vec![0.0; n],
            u_applied: vec![0.0; n],
            report: None,
            xi: ctrl.xi().to_vec(),
            squares: [0.0; 2],
            ctrl,
            plant,
            world,
            inject,
        }
    }

    /// The state at t = 0.
    pub fn initial_state(&self, q0: &[f64], qdot0: &[f64]) -> Vec<f64> {
        let mut y = self.plant.initial(q0, qdot0);
        y.extend_from_slice(&[0.0, 0.0]);
        y
    }

    /// One controller call at `(t, y)`: the command to hold until the next call.
    ///
    /// # Errors
    /// What the controller refuses.
    pub fn call(&mut self, t: f64, y: &[f64]) -> Result<(), LoopError> {
        let p = self.plant.dim();
        self.world.states(t, &mut self.obstacles);
        let m = self.plant.measure(&y[..p], &self.obstacles);
        let c = self.ctrl.update(t, &m)?;
        self.command.copy_from_slice(c);
        // The thrust is held with the torques.
        self.plant.set_thrust(self.ctrl.thrust());
        self.u_held.copy_from_slice(self.ctrl.u_star());
        self.u_applied.copy_from_slice(self.ctrl.u_applied());
        self.report = self.ctrl.filter().map(|f| f.report());
        self.squares = squares(&self.ctrl, self.inject);
        Ok(())
    }
}

impl OdeSystem for HeldLoop {
    type Error = LoopError;
    fn dim(&self) -> usize {
        self.plant.dim() + 2
    }
    fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopError> {
        let p = self.plant.dim();
        self.plant
            .derivative(&y[..p], &self.command, &mut dy[..p])?;
        dy[p] = self.squares[0];
        dy[p + 1] = self.squares[1];
        Ok(())
    }
}

impl Observed for HeldLoop {
    fn controller(&mut self) -> &mut Controller {
        &mut self.ctrl
    }
    fn guarded(&self) -> usize {
        self.plant.dim()
    }
    fn component_name(&self, i: usize) -> String {
        let p = self.plant.dim();
        match i {
            i if i < p => self.plant.component_name(i),
            i if i == p => "control effort".into(),
            _ => "disturbance energy".into(),
        }
    }
    fn observe<'a>(&'a mut self, t: f64, y: &'a [f64]) -> Result<&'a [f64], LoopError> {
        let p = self.plant.dim();
        self.world.states(t, &mut self.obstacles);
        let m = self.plant.measure(&y[..p], &self.obstacles);
        self.ctrl.observe(t, &m)?;
        Ok(self.ctrl.xi())
    }
    fn quadratures(&self, y: &[f64]) -> [f64; 2] {
        let p = self.plant.dim();
        [y[p], y[p + 1]]
    }
    /// The row shows the state at `t`, the u* and torques held since the last call, and the
    /// certificate and margins at the state and the controller's ξ now.
    fn clipping(&self) -> super::Clipping {
        self.plant.clipping()
    }
    fn record(&mut self, rec: &mut Recorder, t: f64, y: &[f64], out: &mut Trajectory) {
        let p = self.plant.dim();
        let mut dy = std::mem::take(&mut self.dy);
        let ok = self.rhs(t, y, &mut dy).is_ok();
        self.plant.note_sample(t);
        self.world.states(t, &mut self.obstacles);
        self.xi.copy_from_slice(self.ctrl.xi());
        let m = self.plant.measure(&y[..p], &self.obstacles);
        // Evaluated for the row only (certificate and margins at the state now); the command
        // stays the one held.
        let _ = self.ctrl.evaluate(t, &m, &self.xi);
        let row = RowInputs {
            t,
            y,
            dy: ok.then_some(&dy[..]),
            tau: self.plant.applied_torques(),
            held: Some((&self.u_held, &self.u_applied, self.report)),
        };
        record_row(&mut self.ctrl, &self.plant, rec, &row, out);
        self.dy = dy;
    }
}
