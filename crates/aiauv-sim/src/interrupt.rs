//! Stopping long work from outside: a process-wide request (set by a Ctrl-C handler, say) that
//! every integration and every ξ(0) search checks. A run interrupted this way stops with
//! [`crate::SimError::Interrupted`] and keeps what it computed; a search stops and reports its
//! best attempt.
//!
//! ```
//! aiauv_sim::interrupt::request();
//! assert!(aiauv_sim::interrupt::requested());
//! aiauv_sim::interrupt::clear();
//! assert!(!aiauv_sim::interrupt::requested());
//! ```

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Asks every running integration and search to stop (safe to call from a signal handler's
/// thread).
pub fn request() {
    REQUESTED.store(true, Ordering::SeqCst);
}

/// Whether a stop was requested.
pub fn requested() -> bool {
    REQUESTED.load(Ordering::Relaxed)
}

/// Withdraws the request (before starting new work).
pub fn clear() {
    REQUESTED.store(false, Ordering::SeqCst);
}
