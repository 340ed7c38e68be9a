//! Stop requests: what a SIGINT or SIGTERM handler sends, and what every long piece of
//! work (an episode, a batch of IK problems, an evaluation, the live server's wait)
//! watches.
//!
//! A request stops the work under way when it is made, and only that: each piece of
//! work notes the [`stop_generation`] when it starts and stops once it has moved on, so
//! a process that embeds reachlab runs its later episodes normally after one Ctrl-C.
//! A loop that starts new work (one episode after another: `run`, `eval`, `ik`) notes
//! the generation once, at its own start, and checks it before each piece, so a request
//! between two pieces still ends it.

use std::sync::atomic::{AtomicU64, Ordering};

/// How many stops have been requested.
static REQUESTS: AtomicU64 = AtomicU64::new(0);

/// Asks all work under way to stop: a running episode ends at its next control step
/// with [`Error::Interrupted`](crate::Error::Interrupted), closing its recording
/// properly. What a SIGINT or SIGTERM handler calls; safe from any thread.
pub fn request_stop() {
    REQUESTS.fetch_add(1, Ordering::Relaxed);
}

/// The number of stop requests so far: note it when work starts, and ask
/// [`stopped_since`] while it runs.
pub fn stop_generation() -> u64 {
    REQUESTS.load(Ordering::Relaxed)
}

/// Whether a stop was requested since `generation` was noted.
pub fn stopped_since(generation: u64) -> bool {
    stop_generation() != generation
}
