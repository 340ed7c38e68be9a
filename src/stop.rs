//! A process-wide stop request: what a SIGINT or SIGTERM handler sets, and what every
//! long loop (the episode engine, the live server's wait) reads.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by [`request_stop`].
static STOP: AtomicBool = AtomicBool::new(false);

/// Asks every running episode to end at its next control step with
/// [`Error::Interrupted`](crate::Error::Interrupted), closing its recording properly
/// (what a SIGINT or SIGTERM handler calls; safe from any thread).
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}
