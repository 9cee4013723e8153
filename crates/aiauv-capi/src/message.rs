//! Errors at the boundary: the typed failure, its status, the per-handle message buffer (written
//! without allocating), the per-thread message of a failed creation, and the panic guard.

use crate::AiauvStatus;
use aiauv_control::ControlError;
use aiauv_model::geometry::ShapeKind;
use std::cell::RefCell;
use std::ffi::c_char;
use std::fmt::{self, Write};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// Bytes of a handle's message buffer, the terminating NUL included; longer messages are cut at
/// a character boundary.
pub const AIAUV_MESSAGE_CAPACITY: usize = 1024;

/// Why a call failed.
#[derive(Debug)]
pub(crate) enum Failure {
    /// The controller (or its model) refused.
    Control(ControlError),
    /// A NULL pointer where one is needed.
    Null(&'static str),
    /// An array of the wrong length.
    WrongLength {
        what: &'static str,
        expected: usize,
        found: usize,
    },
    /// A non-finite entry of a measured obstacle.
    NonFinite {
        what: &'static str,
        index: usize,
        field: &'static str,
        entry: usize,
        value: f64,
    },
    /// An unusable measured obstacle.
    BadObstacle {
        index: usize,
        why: &'static str,
        value: f64,
    },
    /// A measured obstacle of a kind no shape has.
    UnknownShape { index: usize, kind: u32 },
    /// An option out of range.
    Invalid {
        what: &'static str,
        value: f64,
        valid: &'static str,
    },
    /// The scenario (text, validation, ξ(0)).
    Scenario(String),
    /// The ξ(0) search.
    Search(String),
    /// A file.
    Io(String),
    /// The simulated plant.
    Plant(String),
    /// A caught panic.
    Panic(String),
    /// A handle poisoned by an earlier panic.
    Poisoned,
}

impl Failure {
    pub(crate) fn status(&self) -> AiauvStatus {
        match self {
            Self::Control(e) => match e {
                ControlError::WrongLength { .. } => AiauvStatus::WrongLength,
                ControlError::NonFiniteMeasurement { .. } => AiauvStatus::NonFinite,
                ControlError::BadQuaternion { .. } => AiauvStatus::BadMeasurement,
                ControlError::BadSetting { .. } => AiauvStatus::InvalidArgument,
                _ => AiauvStatus::Control,
            },
            Self::Null(_) => AiauvStatus::NullArgument,
            Self::WrongLength { .. } => AiauvStatus::WrongLength,
            Self::NonFinite { .. } => AiauvStatus::NonFinite,
            Self::BadObstacle { .. } | Self::UnknownShape { .. } => AiauvStatus::BadMeasurement,
            Self::Invalid { .. } => AiauvStatus::InvalidArgument,
            Self::Scenario(_) => AiauvStatus::Scenario,
            Self::Search(_) => AiauvStatus::Search,
            Self::Io(_) => AiauvStatus::Io,
            Self::Plant(_) => AiauvStatus::Plant,
            Self::Panic(_) | Self::Poisoned => AiauvStatus::Panic,
        }
    }
}

impl From<ControlError> for Failure {
    fn from(e: ControlError) -> Self {
        Self::Control(e)
    }
}

impl fmt::Display for Failure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Control(e) => write!(f, "{e}"),
            Self::Null(what) => write!(f, "{what} is NULL; a valid pointer is needed"),
            Self::WrongLength {
                what,
                expected,
                found,
            } => write!(f, "{what} has {found} entries where {expected} are needed"),
            Self::NonFinite {
                what,
                index,
                field,
                entry,
                value,
            } => write!(
                f,
                "the measured {what}[{index}].{field}[{entry}] = {value} is not a finite number"
            ),
            Self::BadObstacle { index, why, value } => {
                write!(f, "the measured obstacles[{index}] {why} (got {value})")
            }
            Self::UnknownShape { index, kind } => {
                write!(f, "the measured obstacles[{index}] has an unknown kind (")?;
                for (i, k) in ShapeKind::ALL.iter().enumerate() {
                    let sep = if i == 0 { "" } else { ", " };
                    write!(f, "{sep}{} {}", k.code(), k.name())?;
                }
                write!(f, " are valid) (got {kind})")
            }
            Self::Invalid { what, value, valid } => {
                write!(f, "{what} = {value} is invalid: {valid}")
            }
            Self::Scenario(m) | Self::Search(m) | Self::Io(m) | Self::Plant(m) => f.write_str(m),
            Self::Panic(m) => write!(f, "internal error (a panic, caught): {m}"),
            Self::Poisoned => f.write_str(
                "this handle was poisoned by an earlier internal error (a panic); free it and \
                 create a new one",
            ),
        }
    }
}

/// A NUL-terminated message in a fixed buffer: written without allocating.
#[derive(Clone)]
pub(crate) struct Message {
    buf: [u8; AIAUV_MESSAGE_CAPACITY],
    len: usize,
}

impl Message {
    pub(crate) fn new() -> Self {
        Self {
            buf: [0; AIAUV_MESSAGE_CAPACITY],
            len: 0,
        }
    }

    pub(crate) fn clear(&mut self) {
        self.len = 0;
        self.buf[0] = 0;
    }

    pub(crate) fn set(&mut self, f: &Failure) {
        self.clear();
        // A full buffer ends the write early; what fits is kept.
        let _ = write!(self, "{f}");
        self.buf[self.len] = 0;
    }

    pub(crate) fn as_ptr(&self) -> *const c_char {
        self.buf.as_ptr().cast()
    }

    #[cfg(test)]
    pub(crate) fn as_str(&self) -> &str {
        std::str::from_utf8(&self.buf[..self.len]).unwrap_or("")
    }
}

impl Write for Message {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        let room = AIAUV_MESSAGE_CAPACITY - 1 - self.len;
        let mut take = s.len().min(room);
        while !s.is_char_boundary(take) {
            take -= 1;
        }
        self.buf[self.len..self.len + take].copy_from_slice(&s.as_bytes()[..take]);
        self.len += take;
        if take < s.len() {
            Err(fmt::Error)
        } else {
            Ok(())
        }
    }
}

/// The text of a panic's payload.
fn payload(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".into())
}

/// Runs `body` with panics caught: a failure (or a panic, which poisons) is written into
/// `message` and returned as its status.
pub(crate) fn guarded<T>(
    state: &mut T,
    message: &mut Message,
    poisoned: &mut bool,
    body: impl FnOnce(&mut T) -> Result<(), Failure>,
) -> AiauvStatus {
    if *poisoned {
        message.set(&Failure::Poisoned);
        return AiauvStatus::Panic;
    }
    let r = catch_unwind(AssertUnwindSafe(|| body(state)))
        .unwrap_or_else(|p| Err(Failure::Panic(payload(p.as_ref()))));
    match r {
        Ok(()) => {
            message.clear();
            AiauvStatus::Ok
        }
        Err(f) => {
            if matches!(f, Failure::Panic(_)) {
                *poisoned = true;
            }
            message.set(&f);
            f.status()
        }
    }
}

thread_local! {
    // A fixed buffer: the pointer handed out stays valid for the thread's life.
    static LAST: RefCell<Message> = RefCell::new(Message::new());
}

fn set_last(f: Option<&Failure>) {
    let _ = LAST.try_with(|l| match f {
        Some(f) => l.borrow_mut().set(f),
        None => l.borrow_mut().clear(),
    });
}

/// Runs a creation with panics caught; a failure's message goes to the thread's last error.
pub(crate) fn creating<T>(
    out: *mut *mut T,
    body: impl FnOnce() -> Result<T, Failure>,
) -> AiauvStatus {
    let r = if out.is_null() {
        Err(Failure::Null("the output handle pointer"))
    } else {
        catch_unwind(AssertUnwindSafe(body))
            .unwrap_or_else(|p| Err(Failure::Panic(payload(p.as_ref()))))
    };
    match r {
        Ok(v) => {
            // SAFETY: `out` is not NULL, and the caller promises it is writable.
            unsafe { *out = Box::into_raw(Box::new(v)) };
            set_last(None);
            AiauvStatus::Ok
        }
        Err(f) => {
            if !out.is_null() {
                // SAFETY: as above.
                unsafe { *out = std::ptr::null_mut() };
            }
            set_last(Some(&f));
            f.status()
        }
    }
}

/// The message of the last failed creation (`aiauv_controller_from_*`, `aiauv_sim_from_*`,
/// `aiauv_sim_run_sampled`) on the calling thread, NUL-terminated; empty after a successful one.
/// The pointer stays valid for the thread's life; the text changes at the next creation on this
/// thread.
#[unsafe(no_mangle)]
pub extern "C" fn aiauv_last_error_message() -> *const c_char {
    LAST.try_with(|l| l.borrow().as_ptr())
        .unwrap_or(c"".as_ptr())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_a_status_with_its_message_and_poisons() {
        let (mut m, mut poisoned) = (Message::new(), false);
        let mut state = 0;
        let s = guarded(
            &mut state,
            &mut m,
            &mut poisoned,
            |_| -> Result<(), Failure> { panic!("index 9 out of range") },
        );
        assert_eq!(s, AiauvStatus::Panic);
        assert!(poisoned);
        assert_eq!(
            m.as_str(),
            "internal error (a panic, caught): index 9 out of range"
        );
        // Poisoned: refused without running.
        let s = guarded(&mut state, &mut m, &mut poisoned, |s| {
            *s = 1;
            Ok(())
        });
        assert_eq!((s, state), (AiauvStatus::Panic, 0));
        assert!(m.as_str().contains("poisoned"));
    }

    #[test]
    fn a_long_message_is_cut_at_a_character_boundary() {
        let mut m = Message::new();
        m.set(&Failure::Scenario("é".repeat(2000)));
        assert_eq!(m.as_str().len(), AIAUV_MESSAGE_CAPACITY - 2);
        assert!(m.as_str().chars().all(|c| c == 'é'));
        m.set(&Failure::Null("q"));
        assert_eq!(m.as_str(), "q is NULL; a valid pointer is needed");
    }

    #[test]
    fn a_failed_creation_leaves_null_and_its_message() {
        let mut out: *mut u8 = std::ptr::dangling_mut::<u8>();
        let s = creating(&mut out, || -> Result<u8, Failure> {
            Err(Failure::Io("no such file".into()))
        });
        assert_eq!(s, AiauvStatus::Io);
        assert!(out.is_null());
        // SAFETY: a NUL-terminated string of this thread.
        let msg = unsafe { std::ffi::CStr::from_ptr(aiauv_last_error_message()) };
        assert_eq!(msg.to_str().unwrap(), "no such file");
        let s = creating(&mut out, || -> Result<u8, Failure> { panic!("boom") });
        assert_eq!(s, AiauvStatus::Panic);
    }
}
