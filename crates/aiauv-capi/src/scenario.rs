//! Scenarios in: a file, TOML text or a built-in name, with the options that override it
//! (ξ(0), the call rate), prepared and validated by `aiauv-sim` (field-named errors).

use crate::message::Failure;
use crate::types::slice;
use aiauv_sim::{Prepared, Scenario};
use std::ffi::{CStr, c_char};

/// Settings that override the scenario's. A NULL `AiauvOptions*` means all defaults.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct AiauvOptions {
    /// ξ(0) (2n entries), or NULL: the scenario's `xi.initial`, else the ξ(0) search that
    /// `aiauv run` does (which can take seconds: pass the ξ(0) a search found, e.g. read back with
    /// `aiauv_controller_xi0`, to skip it).
    pub xi0: *const f64,
    /// Entries of `xi0`.
    pub xi0_len: usize,
    /// Controller call rate (Hz), or 0: the scenario's `simulation.controller_rate` (without one,
    /// the controller is called every `simulation.dt_out`).
    pub controller_rate: f64,
}

/// The scenario of a source.
pub(crate) enum Source<'a> {
    /// TOML text.
    Text(&'a str),
    /// A TOML file.
    File(&'a str),
    /// A built-in scenario by name.
    Builtin(&'a str),
}

/// A NUL-terminated UTF-8 string argument.
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string valid for the call.
pub(crate) unsafe fn utf8<'a>(s: *const c_char, what: &'static str) -> Result<&'a str, Failure> {
    if s.is_null() {
        return Err(Failure::Null(what));
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's promise.
    let c = unsafe { CStr::from_ptr(s) };
    c.to_str()
        .map_err(|e| Failure::Scenario(format!("{what} is not valid UTF-8: {e}")))
}

/// TOML text given as pointer and length (not NUL-terminated).
///
/// # Safety
/// `text` must point to `len` readable bytes (or be NULL with `len` 0).
pub(crate) unsafe fn text<'a>(text: *const c_char, len: usize) -> Result<&'a str, Failure> {
    // SAFETY: forwarded.
    let bytes = unsafe { slice(text.cast::<u8>(), len, "the scenario text") }?;
    std::str::from_utf8(bytes)
        .map_err(|e| Failure::Scenario(format!("the scenario text is not valid UTF-8: {e}")))
}

/// A prepared scenario with its ξ(0).
pub(crate) struct Ready {
    pub prep: Prepared,
    pub xi0: Vec<f64>,
}

/// Reads, overrides, prepares the scenario and finds its ξ(0).
///
/// # Safety
/// `options` must be NULL or point to a valid [`AiauvOptions`] whose `xi0` points to `xi0_len`
/// readable values.
pub(crate) unsafe fn ready(
    source: Source<'_>,
    options: *const AiauvOptions,
) -> Result<Ready, Failure> {
    let mut s = match source {
        Source::Text(t) => Scenario::from_toml(t).map_err(|e| Failure::Scenario(e.to_string()))?,
        Source::File(path) => {
            let t = std::fs::read_to_string(path)
                .map_err(|e| Failure::Io(format!("cannot read the scenario file {path:?}: {e}")))?;
            Scenario::from_toml(&t).map_err(|e| Failure::Scenario(format!("{path}: {e}")))?
        }
        Source::Builtin(name) => Scenario::builtin(name).ok_or_else(|| {
            Failure::Scenario(format!(
                "there is no built-in scenario {name:?}; the built-in ones are {}",
                aiauv_sim::BUILTIN.join(", ")
            ))
        })?,
    };
    // SAFETY: the caller's promise.
    let opts = unsafe { options.as_ref() };
    let mut xi0 = None;
    if let Some(o) = opts {
        if o.controller_rate != 0.0 {
            // Validated with the scenario (a positive, finite rate).
            s.simulation.controller_rate = Some(o.controller_rate);
        }
        if !o.xi0.is_null() || o.xi0_len > 0 {
            // SAFETY: the caller's promise.
            xi0 = Some(unsafe { slice(o.xi0, o.xi0_len, "options.xi0") }?.to_vec());
        }
    }
    let mut prep = aiauv_sim::prepare(&s).map_err(|e| Failure::Scenario(e.to_string()))?;
    let xi0 = match xi0 {
        Some(x) => {
            let n = prep.n;
            if x.len() != 2 * n {
                return Err(Failure::WrongLength {
                    what: "options.xi0",
                    expected: 2 * n,
                    found: x.len(),
                });
            }
            if let Some(i) = x.iter().position(|v| !v.is_finite()) {
                return Err(Failure::Scenario(format!(
                    "options.xi0[{i}] = {} is not a finite number; ξ(0) needs {} finite entries",
                    x[i],
                    2 * n
                )));
            }
            x
        }
        None => {
            aiauv_sim::initial_xi(&mut prep)
                .map_err(|e| Failure::Search(e.to_string()))?
                .0
        }
    };
    Ok(Ready { prep, xi0 })
}
