//! The Rust sampled-data loop's run of a simulated plant's scenario, as rows of named columns:
//! what a C or C++ loop is compared with.

use crate::AiauvStatus;
use crate::message::{Failure, creating};
use crate::sim::AiauvSim;
use std::ffi::{CStr, CString, c_char};

/// A trajectory of the Rust sampled-data loop (opaque): rows of named columns (`t`, `q1`, …,
/// `tau1`, …, `base_x`, …), as `aiauv run` writes `trajectory.csv`.
pub struct AiauvTrajectory {
    names: Vec<CString>,
    values: Vec<f64>,
    columns: usize,
    failure: Option<CString>,
}

/// Runs the scenario's sampled-data loop in Rust (`aiauv run` with `simulation.controller_rate`:
/// the controller called every `1 / rate` s from ξ(0) of the handle, the plant integrated in
/// between with the command held), from t = 0 to `simulation.t_end`. The handle's own state is
/// not touched. `InvalidArgument` when the scenario has no controller rate. A run that stopped
/// early still returns its samples, with the reason in [`aiauv_trajectory_failure`].
///
/// # Safety
/// `h` live (NULL: `NullArgument`); `out` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_run_sampled(
    h: *const AiauvSim,
    out: *mut *mut AiauvTrajectory,
) -> AiauvStatus {
    creating(out, || {
        // SAFETY: the caller's promise.
        let s = &unsafe { h.as_ref() }
            .ok_or(Failure::Null("the sim handle"))?
            .s;
        let rate = s.prep.sim.controller_rate.ok_or(Failure::Invalid {
            what: "simulation.controller_rate",
            value: f64::NAN,
            valid: "the sampled-data loop needs a rate: set it in the scenario or the options",
        })?;
        let run = aiauv_sim::simulate_sampled(&s.prep, &s.xi0, rate);
        let names = run
            .trajectory
            .columns()
            .iter()
            .map(|n| CString::new(n.as_str()).unwrap_or_default())
            .collect::<Vec<_>>();
        Ok(AiauvTrajectory {
            columns: names.len(),
            names,
            values: run.trajectory.values,
            failure: run
                .failure
                .map(|e| CString::new(e.to_string().replace('\0', " ")).unwrap_or_default()),
        })
    })
}

/// Frees a trajectory (NULL is ignored).
///
/// # Safety
/// `t` must be NULL or a live trajectory; it is invalid after.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_trajectory_free(t: *mut AiauvTrajectory) {
    if !t.is_null() {
        // SAFETY: created by `Box::into_raw`, not yet freed.
        drop(unsafe { Box::from_raw(t) });
    }
}

/// The samples, row-major: `*rows` rows of `*columns` values (NULL for a NULL handle).
///
/// # Safety
/// `t` NULL or live; `rows`, `columns` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_trajectory_data(
    t: *const AiauvTrajectory,
    rows: *mut usize,
    columns: *mut usize,
) -> *const f64 {
    // SAFETY: the caller's promise.
    let (ptr, r, c) = match unsafe { t.as_ref() } {
        Some(t) if t.columns > 0 => (t.values.as_ptr(), t.values.len() / t.columns, t.columns),
        _ => (std::ptr::null(), 0, 0),
    };
    // SAFETY: the caller's promise.
    unsafe {
        if let Some(r0) = rows.as_mut() {
            *r0 = r;
        }
        if let Some(c0) = columns.as_mut() {
            *c0 = c;
        }
    }
    ptr
}

/// The index of the column `name` (`"q1"`, `"tau3"`, `"base_x"`, …), or −1.
///
/// # Safety
/// `t` NULL or live; `name` NULL or a NUL-terminated string.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_trajectory_column(
    t: *const AiauvTrajectory,
    name: *const c_char,
) -> isize {
    // SAFETY: the caller's promise.
    let (Some(t), false) = (unsafe { t.as_ref() }, name.is_null()) else {
        return -1;
    };
    // SAFETY: non-NULL and NUL-terminated by the caller's promise.
    let name = unsafe { CStr::from_ptr(name) };
    t.names
        .iter()
        .position(|n| n.as_c_str() == name)
        .map_or(-1, |i| i as isize)
}

/// Why the run stopped before `t_end` (NUL-terminated), or NULL when it completed.
///
/// # Safety
/// `t` NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_trajectory_failure(t: *const AiauvTrajectory) -> *const c_char {
    // SAFETY: the caller's promise.
    match unsafe { t.as_ref() }.and_then(|t| t.failure.as_ref()) {
        Some(f) => f.as_ptr(),
        None => std::ptr::null(),
    }
}
