//! ξ and the plant in one ODE: state `[plant, ξ (2n), ∫‖u‖², ∫‖w_injected‖²]`.

use super::{LoopError, Observed, RowInputs, SimPlant, record_row, squares};
use crate::World;
use crate::ode::OdeSystem;
use crate::record::{Recorder, Sample, Trajectory};
use aiauv_control::{Controller, ObstacleState};

/// The controller's law with ξ in the state, integrated with the plant.
#[derive(Debug, Clone)]
pub struct ContinuousLoop {
    /// The controller component.
    pub ctrl: Controller,
    /// The plant.
    pub plant: SimPlant,
    world: World,
    obstacles: Vec<ObstacleState>,
    inject: bool,
    dy: Vec<f64>,
}

impl ContinuousLoop {
    /// The loop; `inject` says whether the controller adds `w*` (for the quadrature of its energy).
    pub fn new(ctrl: Controller, plant: SimPlant, world: World, inject: bool) -> Self {
        let dim = plant.dim() + 2 * ctrl.n() + 2;
        Self {
            obstacles: world.state_buffer(),
            dy: vec![0.0; dim],
            ctrl,
            plant,
            world,
            inject,
        }
    }

    /// The state at t = 0.
    pub fn initial_state(&self, q0: &[f64], qdot0: &[f64], xi0: &[f64]) -> Vec<f64> {
        let mut y = self.plant.initial(q0, qdot0);
        y.extend_from_slice(xi0);
        y.extend_from_slice(&[0.0, 0.0]);
        y
    }
}

impl OdeSystem for ContinuousLoop {
    type Error = LoopError;
    fn dim(&self) -> usize {
        self.plant.dim() + 2 * self.ctrl.n() + 2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), LoopError> {
        let (p, n) = (self.plant.dim(), self.ctrl.n());
        self.world.states(t, &mut self.obstacles);
        let m = self.plant.measure(&y[..p], &self.obstacles);
        self.ctrl.evaluate(t, &m, &y[p..p + 2 * n])?;
        self.plant.set_thrust(self.ctrl.thrust());
        self.plant
            .derivative_at(t, &y[..p], self.ctrl.command(), &mut dy[..p])?;
        dy[p..p + 2 * n].copy_from_slice(self.ctrl.xi_dot());
        let [uu, ww] = squares(&self.ctrl, self.inject);
        dy[p + 2 * n] = uu;
        dy[p + 2 * n + 1] = ww;
        Ok(())
    }
}

impl Observed for ContinuousLoop {
    fn controller(&mut self) -> &mut Controller {
        &mut self.ctrl
    }
    fn guarded(&self) -> usize {
        self.plant.dim() + 2 * self.ctrl.n()
    }
    fn component_name(&self, i: usize) -> String {
        let (p, n) = (self.plant.dim(), self.ctrl.n());
        match i {
            i if i < p => self.plant.component_name(i),
            i if i < p + 2 * n => format!("xi{}", i - p + 1),
            i if i == p + 2 * n => "control effort".into(),
            _ => "disturbance energy".into(),
        }
    }
    fn observe<'a>(&'a mut self, t: f64, y: &'a [f64]) -> Result<&'a [f64], LoopError> {
        let (p, n) = (self.plant.dim(), self.ctrl.n());
        self.world.states(t, &mut self.obstacles);
        let m = self.plant.measure(&y[..p], &self.obstacles);
        self.ctrl.observe(t, &m)?;
        Ok(&y[p..p + 2 * n])
    }
    fn quadratures(&self, y: &[f64]) -> [f64; 2] {
        let k = self.guarded();
        [y[k], y[k + 1]]
    }
    fn clipping(&self) -> super::Clipping {
        self.plant.clipping()
    }
    fn record(&mut self, rec: &mut Recorder, t: f64, y: &[f64], out: &mut Trajectory) {
        if out.layout.derived.is_none() {
            // The state alone: ξ is in the integrated state, nothing is evaluated.
            let (p, n) = (self.plant.dim(), self.ctrl.n());
            let base = self.plant.base(y);
            let joints = self.plant.joints_in(y);
            let s = Sample::state(t, joints, base, None);
            return rec.record_state(&s, &y[p..p + 2 * n], self.ctrl.reference(), out);
        }
        let mut dy = std::mem::take(&mut self.dy);
        let ok = self.rhs(t, y, &mut dy).is_ok();
        self.plant.note_sample(t);
        // The torques the plant applied: the command, saturated at the torque limits.
        let tau = self.plant.applied_torques();
        let row = RowInputs {
            t,
            y,
            dy: ok.then_some(&dy[..]),
            tau,
            held: None,
            measured: None,
        };
        record_row(&mut self.ctrl, &self.plant, rec, &row, out);
        self.dy = dy;
    }
}
