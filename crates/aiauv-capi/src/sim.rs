//! `AiauvSim`: the simulated plant of a scenario through the same ABI, for software-in-the-loop
//! tests of a C or C++ loop: its measurement, the command held (zero-order hold), the plant
//! integrated over a period by the integrator of `aiauv run`'s sampled-data loop; and that Rust
//! loop's own run ([`aiauv_sim_run_sampled`]) to compare with. Not for the vehicle.

use crate::AiauvStatus;
use crate::message::{Failure, Message, creating, guarded};
use crate::scenario::{AiauvOptions, Source, ready, text, utf8};
use crate::types::{AiauvMeasurement, AiauvObstacleState, obstacle_c, slice};
use aiauv_control::ObstacleState;
use aiauv_model::ModelError;
use aiauv_sim::closed_loop::SimPlant;
use aiauv_sim::ode::{OdeSystem, StepError, Stepper};
use aiauv_sim::{DisturbanceMode, Prepared};
use std::ffi::c_char;

/// The plant under a held command, with `∫‖u‖²` and `∫‖w‖²` appended to its state: the system
/// the sampled-data loop of `aiauv run` integrates (its error control sees all of it).
pub(crate) struct Held {
    pub(crate) plant: SimPlant,
    command: Vec<f64>,
    squares: [f64; 2],
}

impl OdeSystem for Held {
    type Error = ModelError;
    fn dim(&self) -> usize {
        self.plant.dim() + 2
    }
    fn rhs(&mut self, t: f64, y: &[f64], dy: &mut [f64]) -> Result<(), ModelError> {
        let p = self.plant.dim();
        self.plant
            .derivative_at(t, &y[..p], &self.command, &mut dy[..p])?;
        dy[p] = self.squares[0];
        dy[p + 1] = self.squares[1];
        Ok(())
    }
}

/// What a controller call hands the plant until the next one.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AiauvHold {
    /// The command (`aiauv_controller_command`), n entries.
    pub command: *const f64,
    /// Entries of `command`.
    pub command_len: usize,
    /// The thruster forces (`aiauv_controller_thrust`): one per thruster, or none (0) to keep
    /// those applied.
    pub thrust: *const f64,
    /// Entries of `thrust`.
    pub thrust_len: usize,
    /// The applied input (`aiauv_controller_u_applied`), n entries: integrated into `∫‖u‖²`.
    pub u_applied: *const f64,
    /// Entries of `u_applied`.
    pub u_applied_len: usize,
    /// `w*` (`aiauv_controller_w_star`), n entries: integrated into `∫‖w‖²` when the scenario
    /// injects the worst case (else ignored; may be NULL with length 0).
    pub w_star: *const f64,
    /// Entries of `w_star`.
    pub w_star_len: usize,
}

/// The simulated plant of a scenario (opaque).
pub struct AiauvSim {
    pub(crate) s: Inner,
    message: Message,
    poisoned: bool,
}

pub(crate) struct Inner {
    pub(crate) prep: Prepared,
    pub(crate) xi0: Vec<f64>,
    pub(crate) sys: Held,
    pub(crate) stepper: Stepper,
    pub(crate) t: f64,
    segments: usize,
    inject: bool,
    obstacles: Vec<ObstacleState>,
    c_obstacles: Vec<AiauvObstacleState>,
    mq: Vec<f64>,
    mqdot: Vec<f64>,
    ybuf: Vec<f64>,
}

impl Inner {
    fn new(source: Source<'_>, options: *const AiauvOptions) -> Result<Self, Failure> {
        // SAFETY: the extern callers pass the options of their own `# Safety`.
        let r = unsafe { ready(source, options) }?;
        let prep = r.prep;
        let plant = SimPlant::new(&prep.plant, &prep.vehicle, &prep.q_d0())
            .map_err(|e| Failure::Control(e.into()))?;
        let mut y0 = plant.initial(&prep.q0, &prep.qdot0);
        y0.extend_from_slice(&[0.0, 0.0]);
        let n = prep.n;
        Ok(Self {
            stepper: Stepper::new(prep.sim.method, 0.0, &y0, 1e-3),
            sys: Held {
                plant,
                command: vec![0.0; n],
                squares: [0.0; 2],
            },
            t: 0.0,
            segments: 0,
            inject: prep.disturbance == DisturbanceMode::WorstCase,
            obstacles: prep.world.state_buffer(),
            c_obstacles: vec![AiauvObstacleState::default(); prep.world.obstacles().len()],
            mq: vec![0.0; n],
            mqdot: vec![0.0; n],
            ybuf: y0.clone(),
            xi0: r.xi0,
            prep,
        })
    }

    fn hold(&mut self, hold: &AiauvHold) -> Result<(), Failure> {
        let n = self.prep.n;
        // SAFETY: the caller's promise on the arrays of `hold`.
        let (c, f, u, w) = unsafe {
            (
                slice(hold.command, hold.command_len, "hold.command")?,
                slice(hold.thrust, hold.thrust_len, "hold.thrust")?,
                slice(hold.u_applied, hold.u_applied_len, "hold.u_applied")?,
                slice(hold.w_star, hold.w_star_len, "hold.w_star")?,
            )
        };
        let thrusters = self.sys.plant.applied_thrust().map_or(0, <[f64]>::len);
        for (what, found, expected) in
            [("hold.command", c.len(), n), ("hold.u_applied", u.len(), n)]
        {
            if found != expected {
                return Err(Failure::WrongLength {
                    what,
                    expected,
                    found,
                });
            }
        }
        if !f.is_empty() && f.len() != thrusters {
            return Err(Failure::WrongLength {
                what: "hold.thrust",
                expected: thrusters,
                found: f.len(),
            });
        }
        if self.inject && w.len() != n {
            return Err(Failure::WrongLength {
                what: "hold.w_star (the scenario injects w*)",
                expected: n,
                found: w.len(),
            });
        }
        self.sys.command.copy_from_slice(c);
        if !f.is_empty() {
            self.sys.plant.set_thrust(f);
        }
        // As the sampled-data loop of `aiauv run` sums them.
        let (mut uu, mut ww) = (0.0, 0.0);
        for i in 0..n {
            let wi = if self.inject { w[i] } else { 0.0 };
            uu += u[i] * u[i];
            ww += wi * wi;
        }
        self.sys.squares = [uu, ww];
        Ok(())
    }

    fn advance(&mut self, t_to: f64) -> Result<(), Failure> {
        if !(t_to > self.t) || !t_to.is_finite() {
            return Err(Failure::Invalid {
                what: "t_to",
                value: t_to,
                valid: "the end of a period must be finite and later than the plant's time",
            });
        }
        if self.segments > 0 {
            // The command jumps at a call: restart the steps there (as `aiauv run` does).
            let h = self.stepper.next_step().min(t_to - self.t);
            self.ybuf.copy_from_slice(self.stepper.y());
            self.stepper.reset(self.t, &self.ybuf, h);
        }
        let p = self.sys.plant.dim();
        while self.stepper.t() < t_to {
            if self.stepper.stats().accepted >= self.prep.sim.max_steps {
                return Err(Failure::Plant(format!(
                    "the plant used its simulation.max_steps = {} steps at t = {} s",
                    self.prep.sim.max_steps,
                    self.stepper.t()
                )));
            }
            self.stepper
                .step(&mut self.sys, t_to)
                .map_err(|e| match e {
                    StepError::StepSizeTooSmall { t, h, cause } => Failure::Plant(format!(
                        "the plant's step size fell to {h:e} s at t = {t} s{}",
                        cause.map(|c| format!(": {c}")).unwrap_or_default()
                    )),
                    StepError::System { t, error } => {
                        Failure::Plant(format!("the plant failed at t = {t} s: {error}"))
                    }
                })?;
            let y = &self.stepper.y()[..p];
            if let Some(i) = y
                .iter()
                .position(|v| !v.is_finite() || v.abs() > self.prep.sim.divergence_limit)
            {
                return Err(Failure::Plant(format!(
                    "the plant's {} reached {} at t = {} s (simulation.divergence_limit = {})",
                    self.sys.plant.component_name(i),
                    y[i],
                    self.stepper.t(),
                    self.prep.sim.divergence_limit
                )));
            }
        }
        self.t = t_to;
        self.segments += 1;
        Ok(())
    }

    fn measure(&mut self, out: &mut AiauvMeasurement) {
        let p = self.sys.plant.dim();
        self.prep.world.states(self.t, &mut self.obstacles);
        let m = self
            .sys
            .plant
            .measure(&self.stepper.y()[..p], &self.obstacles);
        self.mq.copy_from_slice(m.q);
        self.mqdot.copy_from_slice(m.qdot);
        let (bp, bo, bt) = (m.base_position, m.base_orientation, m.base_twist);
        for (c, o) in self.c_obstacles.iter_mut().zip(&self.obstacles) {
            *c = obstacle_c(o);
        }
        *out = AiauvMeasurement {
            q: self.mq.as_ptr(),
            q_len: self.mq.len(),
            qdot: self.mqdot.as_ptr(),
            qdot_len: self.mqdot.len(),
            base_position: bp,
            base_orientation: bo,
            base_twist: bt,
            obstacles: self.c_obstacles.as_ptr(),
            obstacles_len: self.c_obstacles.len(),
        };
    }
}

fn wrap(s: Inner) -> AiauvSim {
    AiauvSim {
        s,
        message: Message::new(),
        poisoned: false,
    }
}

/// A simulated plant from TOML text (`len` bytes), the options as for the controller (its ξ(0)
/// is the one [`aiauv_sim_run_sampled`] starts the Rust loop from).
///
/// # Safety
/// As `aiauv_controller_from_toml`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_from_toml(
    toml: *const c_char,
    len: usize,
    options: *const AiauvOptions,
    out: *mut *mut AiauvSim,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let t = unsafe { text(toml, len) }?;
        Inner::new(Source::Text(t), options).map(wrap)
    })
}

/// A simulated plant from a scenario file.
///
/// # Safety
/// As `aiauv_controller_from_file`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_from_file(
    path: *const c_char,
    options: *const AiauvOptions,
    out: *mut *mut AiauvSim,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let p = unsafe { utf8(path, "path") }?;
        Inner::new(Source::File(p), options).map(wrap)
    })
}

/// A simulated plant from a built-in scenario.
///
/// # Safety
/// As `aiauv_controller_from_builtin`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_from_builtin(
    name: *const c_char,
    options: *const AiauvOptions,
    out: *mut *mut AiauvSim,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let n = unsafe { utf8(name, "name") }?;
        Inner::new(Source::Builtin(n), options).map(wrap)
    })
}

/// Frees a simulated plant (NULL is ignored).
///
/// # Safety
/// `h` must be NULL or a live handle from `aiauv_sim_from_*`; it is invalid after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_free(h: *mut AiauvSim) {
    if !h.is_null() {
        // SAFETY: created by `Box::into_raw`, not yet freed.
        drop(unsafe { Box::from_raw(h) });
    }
}

/// The message of the last call on `h` that returns a status (empty after a success).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_message(h: *const AiauvSim) -> *const c_char {
    // SAFETY: the caller's promise.
    match unsafe { h.as_ref() } {
        Some(h) => h.message.as_ptr(),
        None => c"".as_ptr(),
    }
}

/// What the vehicle would measure now: pointers into the handle, valid until its next call.
///
/// # Safety
/// `h` live (NULL: `NullArgument`); `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_measure(
    h: *mut AiauvSim,
    out: *mut AiauvMeasurement,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.s, &mut h.message, &mut h.poisoned, |h| {
        // SAFETY: the caller's promise.
        let out = unsafe { out.as_mut() }.ok_or(Failure::Null("out"))?;
        h.measure(out);
        Ok(())
    })
}

/// Holds a controller call's output until the next call (zero-order hold).
///
/// # Safety
/// `h` live (NULL: `NullArgument`); `hold` NULL or valid, its arrays holding their lengths.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_hold(h: *mut AiauvSim, hold: *const AiauvHold) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.s, &mut h.message, &mut h.poisoned, |h| {
        // SAFETY: the caller's promise.
        let hold = unsafe { hold.as_ref() }.ok_or(Failure::Null("hold"))?;
        h.hold(hold)
    })
}

/// Integrates the plant under the held command from its time to `t_to` (s), with the
/// scenario's integrator (`simulation.integrator`, its tolerances), restarting the steps at the
/// call as the sampled-data loop of `aiauv run` does. `Plant` when the integration fails or
/// the state diverges.
///
/// # Safety
/// `h` live (NULL: `NullArgument`).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_advance(h: *mut AiauvSim, t_to: f64) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.s, &mut h.message, &mut h.poisoned, |h| {
        h.advance(t_to)
    })
}
