//! # aiauv-capi — the controller component through a C ABI
//!
//! [`aiauv_control::Controller`] (the mixed H2/H∞ controller with its safety filter) for a C or
//! C++ control loop: built once from a scenario (a file, TOML text or a built-in name, with ξ(0)
//! and the call rate given explicitly or taken from the scenario), then called at its period with
//! what the vehicle measures ([`AiauvMeasurement`]); it returns the joint torques of (41), the
//! thruster forces, `u*` and `w*` (12), the HJI certificate (10), the barrier margins and the
//! safety filter's activity.
//!
//! The header `include/aiauv.h` is generated from this crate by cbindgen (and checked to be
//! current by the tests); `include/aiauv.hpp` is a header-only C++17/20 wrapper over it.
//!
//! ## Contract
//! - **Errors.** Every fallible call returns an [`AiauvStatus`]; the message of the last call on
//!   a handle is [`aiauv_controller_message`] (NUL-terminated, empty after a success). A failed
//!   creation has no handle: its message is [`aiauv_last_error_message`] (per thread).
//! - **No panic crosses the boundary.** Every call that returns a status runs under
//!   `catch_unwind` (the read-outs only borrow); a panic becomes [`AiauvStatus::Panic`] with its
//!   message, and the handle is poisoned (every later call on it returns `Panic` until it is
//!   freed), since its state may be half-updated. (A library built with `panic = "abort"` would
//!   abort instead; this workspace's profiles unwind.)
//! - **No allocation in `update`**, in its success and in its error path (the message is written
//!   into a fixed buffer of [`AIAUV_MESSAGE_CAPACITY`] bytes, truncated at a character boundary).
//! - **Threads.** A handle has no internal lock: calls on one handle must not overlap (one
//!   control thread, or the caller's mutex). A handle may be moved to another thread between
//!   calls. Distinct handles are independent and may be used on distinct threads at once.
//! - **Borrowed views.** Arrays returned by pointer (`aiauv_controller_command`, …) belong to the
//!   handle and stay valid until the next mutating call on it (`update`, `set_xi`, `free`).

mod controller;
mod message;
mod readout;
mod scenario;
mod sim;
mod trajectory;
mod types;

pub use controller::*;
pub use message::{AIAUV_MESSAGE_CAPACITY, aiauv_last_error_message};
pub use readout::*;
pub use scenario::AiauvOptions;
pub use sim::*;
pub use trajectory::*;
pub use types::*;

/// Version of this ABI: the major part (`/ 10000`) changes with any incompatible change of a
/// function or struct in `aiauv.h`, the minor part (`% 10000`) when functions are added.
pub const AIAUV_ABI_VERSION: u32 = 10000;

/// What a call did.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AiauvStatus {
    /// Success.
    Ok = 0,
    /// A pointer argument that must not be NULL was NULL (or an array of non-zero length had a
    /// NULL pointer).
    NullArgument = 1,
    /// An array has the wrong number of entries (the message names it, the length given and the
    /// length needed).
    WrongLength = 2,
    /// A measured value is NaN or infinite (the message names the field, the entry and the value).
    NonFinite = 3,
    /// A measurement is unusable otherwise: a base quaternion of norm ≈ 0, an unknown obstacle
    /// shape kind, a negative radius.
    BadMeasurement = 4,
    /// An argument or option is out of range (the message names it and what would be valid).
    InvalidArgument = 5,
    /// The scenario could not be read or is invalid (the message names the field).
    Scenario = 6,
    /// A file could not be read.
    Io = 7,
    /// The ξ(0) search found no admissible point.
    Search = 8,
    /// The controller refused: ξ on a pole of the weights, a mass matrix that lost definiteness,
    /// the ξ step budget used up, ξ non-finite, the filter's program unsolvable.
    Control = 9,
    /// The simulated plant failed (integration step collapsed, state diverged, non-finite).
    Plant = 10,
    /// A panic inside the library (a bug): caught at the boundary; the handle is poisoned.
    Panic = 11,
}

/// The ABI version of the library linked ([`AIAUV_ABI_VERSION`] when it was built): compare the
/// major part with the header's at start-up.
#[unsafe(no_mangle)]
pub extern "C" fn aiauv_abi_version() -> u32 {
    AIAUV_ABI_VERSION
}

/// A static, NUL-terminated name of a status value (`"ok"`, `"wrong_length"`, …; `"unknown"`
/// for a value that is no [`AiauvStatus`]).
#[unsafe(no_mangle)]
pub extern "C" fn aiauv_status_name(status: std::ffi::c_int) -> *const std::ffi::c_char {
    let s: &'static std::ffi::CStr = match status {
        0 => c"ok",
        1 => c"null_argument",
        2 => c"wrong_length",
        3 => c"non_finite",
        4 => c"bad_measurement",
        5 => c"invalid_argument",
        6 => c"scenario",
        7 => c"io",
        8 => c"search",
        9 => c"control",
        10 => c"plant",
        11 => c"panic",
        _ => c"unknown",
    };
    s.as_ptr()
}
