//! What a controller or a simulated plant reads out without changing: views of its arrays
//! (borrowed, valid until the next mutating call on the handle) and its scalars.

use crate::controller::AiauvController;
use crate::sim::{AiauvSim, Inner};
use std::ffi::c_char;

/// A view of one of the handle's arrays: pointer and length (NULL, 0 for a NULL handle).
///
/// # Safety
/// `h` NULL or live; `len` NULL or writable.
unsafe fn view(
    h: *const AiauvController,
    len: *mut usize,
    pick: impl FnOnce(&AiauvController) -> &[f64],
) -> *const f64 {
    // SAFETY: the caller's promise.
    let v: &[f64] = match unsafe { h.as_ref() } {
        Some(h) => pick(h),
        None => &[],
    };
    if !len.is_null() {
        // SAFETY: the caller's promise.
        unsafe { *len = v.len() };
    }
    if v.is_empty() {
        std::ptr::null()
    } else {
        v.as_ptr()
    }
}

/// The command of the last update: joint torques (N·m) through (41) on the AIAUV, joint
/// accelerations (rad/s²) on the double integrator (`aiauv_controller_drives_torques`).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_command(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.command()) }
}

/// The thruster forces of the last update (N): the nominal ones, or those the safety filter
/// chose when the thrusters are its inputs (empty on the double integrator).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_thrust(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.thrust()) }
}

/// `u*` (12) of the last update (rad/s²).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_u_star(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.u_star()) }
}

/// `w*` (12), the worst-case disturbance, of the last update (rad/s²).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_w_star(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.w_star()) }
}

/// The input applied: `u*` after the safety filter (`u*` without one).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_u_applied(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.u_applied()) }
}

/// ξ now (advanced by `dt` at each update), 2n entries.
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_xi(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.xi()) }
}

/// ξ(0) the controller started from (given, or found by the search).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_xi0(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| &c.xi0) }
}

/// `ξ̇` (11) of the last update.
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_xi_dot(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.xi_dot()) }
}

/// The error state `x = [q − q_d; q̇ − q̇_d]` of the last update.
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_error_state(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.error_state()) }
}

/// The reference `q_d` of the last update (rad).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_q_desired(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| c.ctrl.q_desired()) }
}

/// `q(0)` of the scenario (rad).
///
/// Returns a pointer to `*len` values owned by the handle, valid until the next mutating call on
/// it (NULL and 0 for an empty array or a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_q_initial(
    h: *const AiauvController,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { view(h, len, |c| &c.q0) }
}

/// Number of joints n (0 for a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_n(h: *const AiauvController) -> usize {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(0, |c| c.ctrl.n())
}

/// The call period `dt` (s) (NaN for a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_dt(h: *const AiauvController) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(f64::NAN, |c| c.ctrl.dt())
}

/// Time of the last update (s) (NaN for a NULL handle).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_time(h: *const AiauvController) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(f64::NAN, |c| c.ctrl.time())
}

/// Number of obstacles a measurement must carry.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_obstacle_count(h: *const AiauvController) -> usize {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(0, |c| c.obstacles.len())
}

/// Number of thrusters (entries of `aiauv_controller_thrust`).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_thruster_count(h: *const AiauvController) -> usize {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(0, |c| c.ctrl.thrust().len())
}

/// Whether the command is a joint torque through (41) (else a joint acceleration).
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_drives_torques(h: *const AiauvController) -> bool {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.is_some_and(|c| c.ctrl.drives_torques())
}

/// The name of obstacle `k` (the order of `AiauvMeasurement::obstacles`), NUL-terminated and
/// owned by the handle; NULL when `k` is out of range.
///
/// # Safety
/// `h` must be NULL or a live handle.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_controller_obstacle_name(
    h: *const AiauvController,
    k: usize,
) -> *const c_char {
    // SAFETY: the caller's promise.
    match unsafe { h.as_ref() }.and_then(|c| c.names.get(k)) {
        Some(s) => s.as_ptr(),
        None => std::ptr::null(),
    }
}

/// A view of the handle's arrays (pointer and length; NULL, 0 for a NULL handle).
///
/// # Safety
/// `h` NULL or live; `len` NULL or writable.
unsafe fn sim_view(
    h: *const AiauvSim,
    len: *mut usize,
    pick: impl FnOnce(&Inner) -> &[f64],
) -> *const f64 {
    // SAFETY: the caller's promise.
    let v: &[f64] = match unsafe { h.as_ref() } {
        Some(h) => pick(&h.s),
        None => &[],
    };
    if !len.is_null() {
        // SAFETY: the caller's promise.
        unsafe { *len = v.len() };
    }
    if v.is_empty() {
        std::ptr::null()
    } else {
        v.as_ptr()
    }
}

/// The plant state now (`[p(3), quaternion(4), q(n), base twist(6), q̇(n)]` on the AIAUV,
/// `[q − q_d(0), q̇]` on the double integrator), valid until the next call on `h`.
///
/// # Safety
/// `h` NULL or live; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_state(h: *const AiauvSim, len: *mut usize) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { sim_view(h, len, |s| &s.stepper.y()[..s.sys.plant.dim()]) }
}

/// `[∫‖u‖² dt, ∫‖w_injected‖² dt]` now.
///
/// # Safety
/// `h` NULL or live; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_quadratures(h: *const AiauvSim, len: *mut usize) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { sim_view(h, len, |s| &s.stepper.y()[s.sys.plant.dim()..]) }
}

/// The joint torques the plant applied at its last evaluation (the held command, saturated at
/// the scenario's torque limits; empty on the double integrator).
///
/// # Safety
/// `h` NULL or live; `len` NULL or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_applied_torques(
    h: *const AiauvSim,
    len: *mut usize,
) -> *const f64 {
    // SAFETY: forwarded.
    unsafe { sim_view(h, len, |s| s.sys.plant.applied_torques().unwrap_or(&[])) }
}

/// The plant's time (s); NaN for a NULL handle.
///
/// # Safety
/// `h` NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_time(h: *const AiauvSim) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(f64::NAN, |s| s.s.t)
}

/// The scenario's `simulation.t_end` (s); NaN for a NULL handle.
///
/// # Safety
/// `h` NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_t_end(h: *const AiauvSim) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(f64::NAN, |s| s.s.prep.sim.t_end)
}

/// The scenario's controller rate (Hz, after the options), 0 when it has none; NaN for NULL.
///
/// # Safety
/// `h` NULL or live.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn aiauv_sim_controller_rate(h: *const AiauvSim) -> f64 {
    // SAFETY: the caller's promise.
    unsafe { h.as_ref() }.map_or(f64::NAN, |s| s.s.prep.sim.controller_rate.unwrap_or(0.0))
}
