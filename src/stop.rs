//! A stop request: what a SIGINT or SIGTERM handler sets, and what every long loop (the
//! episode engine, the live server's wait) takes.
//!
//! A request is taken once: the episode (or wait) that ends on it clears it, so a process
//! that embeds reachlab runs its later episodes normally after one Ctrl-C.

use std::sync::atomic::{AtomicBool, Ordering};

/// Set by [`request_stop`], cleared by [`take_stop`].
static STOP: AtomicBool = AtomicBool::new(false);

/// Asks the running episode to end at its next control step with
/// [`Error::Interrupted`](crate::Error::Interrupted), closing its recording properly
/// (what a SIGINT or SIGTERM handler calls; safe from any thread). With several episodes
/// running at once (a vector env), the first to step takes the request.
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Whether a stop was requested and no episode has taken it yet.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// Takes a pending stop request: true once per [`request_stop`].
pub(crate) fn take_stop() -> bool {
    STOP.swap(false, Ordering::Relaxed)
}
