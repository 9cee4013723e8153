//! `AiauvController`: the controller component behind an opaque handle.

use crate::AiauvStatus;
use crate::message::{Failure, Message, creating, guarded};
use crate::scenario::{AiauvOptions, Source, ready, text, utf8};
use crate::types::{
    AiauvCertificate, AiauvFilterReport, AiauvMargins, AiauvMeasurement, obstacle, slice,
};
use aiauv_control::{Controller, Measurement, ObstacleState};
use std::ffi::{CString, c_char};

/// The controller of a scenario (opaque). Create with `aiauv_controller_from_*`, free with
/// [`aiauv_controller_free`]. Not internally synchronised: see the crate's thread contract.
#[derive(Clone)]
pub struct AiauvController {
    pub(crate) ctrl: Controller,
    pub(crate) obstacles: Vec<ObstacleState>,
    pub(crate) names: Vec<CString>,
    pub(crate) xi0: Vec<f64>,
    pub(crate) q0: Vec<f64>,
    message: Message,
    poisoned: bool,
}

impl AiauvController {
    fn new(source: Source<'_>, options: *const AiauvOptions) -> Result<Self, Failure> {
        // SAFETY: the extern callers pass the options of their own `# Safety`.
        let r = unsafe { ready(source, options) }?;
        let ctrl = aiauv_sim::controller_for(&r.prep, &r.xi0)?;
        let names = r
            .prep
            .world
            .names()
            .into_iter()
            .map(|n| CString::new(n.replace('\0', " ")).unwrap_or_default())
            .collect();
        Ok(Self {
            obstacles: r.prep.world.state_buffer(),
            names,
            ctrl,
            xi0: r.xi0,
            q0: r.prep.q0.clone(),
            message: Message::new(),
            poisoned: false,
        })
    }

    /// The Rust measurement of a C one, its obstacles converted into `buf`. Allocates nothing.
    ///
    /// # Safety
    /// As [`aiauv_controller_update`]'s `m`.
    unsafe fn measurement<'a>(
        m: &'a AiauvMeasurement,
        buf: &'a mut [ObstacleState],
    ) -> Result<Measurement<'a>, Failure> {
        // SAFETY: the caller's promise on the arrays of `m`.
        let (q, qdot, obs) = unsafe {
            (
                slice(m.q, m.q_len, "measurement.q")?,
                slice(m.qdot, m.qdot_len, "measurement.qdot")?,
                slice(m.obstacles, m.obstacles_len, "measurement.obstacles")?,
            )
        };
        if obs.len() != buf.len() {
            return Err(Failure::WrongLength {
                what: "measurement.obstacles",
                expected: buf.len(),
                found: obs.len(),
            });
        }
        for (k, o) in obs.iter().enumerate() {
            buf[k] = obstacle(k, o)?;
        }
        Ok(Measurement {
            base_position: m.base_position,
            base_orientation: m.base_orientation,
            base_twist: m.base_twist,
            obstacles: buf,
            ..Measurement::joints(q, qdot)
        })
    }
}

fn check_time(t: f64) -> Result<(), Failure> {
    if t.is_finite() {
        return Ok(());
    }
    Err(Failure::Invalid {
        what: "t",
        value: t,
        valid: "the time of a call must be a finite number (s)",
    })
}

/// A controller from TOML text (`len` bytes, UTF-8, not necessarily NUL-terminated).
///
/// # Safety
/// `toml` must point to `len` readable bytes; `options` must be NULL or valid (its `xi0` pointing
/// to `xi0_len` values); `out` must be writable. On failure `*out` is NULL and the message is
/// [`crate::aiauv_last_error_message`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_from_toml(
    toml: *const c_char,
    len: usize,
    options: *const AiauvOptions,
    out: *mut *mut AiauvController,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let t = unsafe { text(toml, len) }?;
        AiauvController::new(Source::Text(t), options)
    })
}

/// A controller from a scenario file (the TOML `aiauv run` reads).
///
/// # Safety
/// `path` must be a NUL-terminated string; `options` and `out` as [`aiauv_controller_from_toml`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_from_file(
    path: *const c_char,
    options: *const AiauvOptions,
    out: *mut *mut AiauvController,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let p = unsafe { utf8(path, "path") }?;
        AiauvController::new(Source::File(p), options)
    })
}

/// A controller from a built-in scenario (`"paper-case2"`, …; `aiauv list` shows them).
///
/// # Safety
/// `name` must be a NUL-terminated string; `options` and `out` as [`aiauv_controller_from_toml`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_from_builtin(
    name: *const c_char,
    options: *const AiauvOptions,
    out: *mut *mut AiauvController,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let n = unsafe { utf8(name, "name") }?;
        AiauvController::new(Source::Builtin(n), options)
    })
}

/// An independent copy of a controller (its own ξ, telemetry and buffers): for a second loop, or
/// to restart from a saved state. Allocates (call it outside the control loop).
///
/// # Safety
/// `h` must be a live handle (NULL: `NullArgument`); `out` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_clone(
    h: *const AiauvController,
    out: *mut *mut AiauvController,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let h = unsafe { h.as_ref() }.ok_or(Failure::Null("the controller handle"))?;
        if h.poisoned {
            return Err(Failure::Poisoned);
        }
        Ok(h.clone())
    })
}

/// Frees a controller (NULL is ignored).
///
/// # Safety
/// `h` must be NULL or a handle from `aiauv_controller_from_*` not yet freed; it is invalid after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_free(h: *mut AiauvController) {
    if !h.is_null() {
        // SAFETY: created by `Box::into_raw` and not yet freed (the caller's promise).
        drop(unsafe { Box::from_raw(h) });
    }
}

/// One control period at time `t` (s): the reference, the game's `u*`, `w*` (12), the safety
/// filter, the torques (41); then ξ advanced by `dt`. Allocates nothing. On failure ξ and the
/// outputs are those of the last successful call, and the message names the field, the entry and
/// the value (`WrongLength`, `NonFinite`, `BadMeasurement`, `InvalidArgument` for a non-finite
/// `t`, `Control`).
///
/// # Safety
/// `h` must be a live handle (NULL returns `NullArgument`); `m` NULL or a valid measurement whose
/// arrays hold their stated lengths.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_update(
    h: *mut AiauvController,
    t: f64,
    m: *const AiauvMeasurement,
) -> AiauvStatus {
    // SAFETY: a live handle or NULL (the caller's promise).
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    let AiauvController {
        ctrl,
        obstacles,
        message,
        poisoned,
        ..
    } = h;
    guarded(
        &mut (ctrl, obstacles),
        message,
        poisoned,
        |(ctrl, obstacles)| {
            // SAFETY: the caller's promise.
            let m = unsafe { m.as_ref() }.ok_or(Failure::Null("the measurement"))?;
            check_time(t)?;
            // SAFETY: the caller's promise.
            let meas = unsafe { AiauvController::measurement(m, obstacles) }?;
            ctrl.update(t, &meas)?;
            Ok(())
        },
    )
}

/// The message of the last call on `h` that returns a status: NUL-terminated, empty after a
/// success; valid until the next call on `h`. `""` for a NULL handle.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_message(h: *const AiauvController) -> *const c_char {
    // SAFETY: the caller's promise.
    match unsafe { h.as_ref() } {
        Some(h) => h.message.as_ptr(),
        None => c"".as_ptr(),
    }
}

/// The HJI certificate (10) at the state and ξ of the last update. Allocates nothing.
///
/// # Safety
/// `h` live (or NULL: `NullArgument`); `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_certificate(
    h: *mut AiauvController,
    out: *mut AiauvCertificate,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.ctrl, &mut h.message, &mut h.poisoned, |c| {
        // SAFETY: the caller's promise.
        let out = unsafe { out.as_mut() }.ok_or(Failure::Null("out"))?;
        *out = c.certificate()?.into();
        Ok(())
    })
}

/// The barrier margins at the configuration of the last update (views into the handle, valid
/// until its next mutating call). Allocates nothing.
///
/// # Safety
/// `h` live (or NULL: `NullArgument`); `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_margins(
    h: *mut AiauvController,
    out: *mut AiauvMargins,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.ctrl, &mut h.message, &mut h.poisoned, |c| {
        // SAFETY: the caller's promise.
        let out = unsafe { out.as_mut() }.ok_or(Failure::Null("out"))?;
        let m = c.margins();
        *out = AiauvMargins {
            pair_clearance: m.pair_clearance.as_ptr(),
            pair_pole: m.pair_pole.as_ptr(),
            pairs: m.pair_clearance.len(),
            obstacle_clearance: m.obstacle_clearance.as_ptr(),
            obstacle_clearance_len: m.obstacle_clearance.len(),
        };
        Ok(())
    })
}

/// What the safety filter did at the last update (`present` false, all zero, without a filter).
///
/// # Safety
/// `h` live (or NULL: `NullArgument`); `out` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_filter_report(
    h: *mut AiauvController,
    out: *mut AiauvFilterReport,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.ctrl, &mut h.message, &mut h.poisoned, |c| {
        // SAFETY: the caller's promise.
        let out = unsafe { out.as_mut() }.ok_or(Failure::Null("out"))?;
        *out = c.filter().map(|f| f.report().into()).unwrap_or_default();
        Ok(())
    })
}

/// Replaces ξ (a reset; e.g. to `aiauv_controller_xi0` on re-activation). `WrongLength` unless
/// `len` = 2n, `NonFinite` for a NaN or infinite entry.
///
/// # Safety
/// `h` live (or NULL: `NullArgument`); `xi` pointing to `len` values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_set_xi(
    h: *mut AiauvController,
    xi: *const f64,
    len: usize,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    guarded(&mut h.ctrl, &mut h.message, &mut h.poisoned, |c| {
        // SAFETY: the caller's promise.
        let xi = unsafe { slice(xi, len, "xi") }?;
        if let Some(index) = xi.iter().position(|v| !v.is_finite()) {
            return Err(Failure::Control(
                aiauv_control::ControlError::NonFiniteMeasurement {
                    what: "xi",
                    index,
                    value: xi[index],
                },
            ));
        }
        c.set_xi(xi)?;
        Ok(())
    })
}

/// Benchmark helper: `count` updates at `t0 + k dt` with the measurement `m`, called from Rust
/// (no C in the loop); writes the mean seconds per call to `seconds`. The baseline the C call
/// overhead is measured against. Changes ξ as `count` updates do.
///
/// # Safety
/// As [`aiauv_controller_update`]; `seconds` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_time_updates(
    h: *mut AiauvController,
    t0: f64,
    m: *const AiauvMeasurement,
    count: usize,
    seconds: *mut f64,
) -> AiauvStatus {
    // SAFETY: the caller's promise.
    let Some(h) = (unsafe { h.as_mut() }) else {
        return AiauvStatus::NullArgument;
    };
    let AiauvController {
        ctrl,
        obstacles,
        message,
        poisoned,
        ..
    } = h;
    guarded(
        &mut (ctrl, obstacles),
        message,
        poisoned,
        |(ctrl, obstacles)| {
            // SAFETY: the caller's promise.
            let m = unsafe { m.as_ref() }.ok_or(Failure::Null("the measurement"))?;
            // SAFETY: the caller's promise.
            let out = unsafe { seconds.as_mut() }.ok_or(Failure::Null("seconds"))?;
            check_time(t0)?;
            // SAFETY: the caller's promise.
            let meas = unsafe { AiauvController::measurement(m, obstacles) }?;
            let dt = ctrl.dt();
            let start = std::time::Instant::now();
            for k in 0..count {
                ctrl.update(t0 + k as f64 * dt, &meas)?;
            }
            *out = start.elapsed().as_secs_f64() / count.max(1) as f64;
            Ok(())
        },
    )
}
