//! A lockstep pool: persistent worker threads that, whenever the caller asks, run a
//! fixed function once on every one of a set of slots, together with the caller's
//! thread.
//!
//! Slots are claimed one at a time from a counter, so whoever is free takes the next
//! one: when a VM's host takes a worker's core away before it has claimed anything, the
//! caller steps that slot itself instead of waiting for the core to come back. Between
//! rounds a worker spins for up to [`SPIN`] before it parks, so a caller that asks again
//! within that time (an RL loop stepping a vector env) never pays a thread wake-up; on a
//! VM a wake-up can cost as much as an env step.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker spins before parking.
const SPIN: Duration = Duration::from_micros(200);

struct Shared<S> {
    slots: Vec<Mutex<S>>,
    work: fn(&mut S),
    /// The current round in the high 32 bits, the next unclaimed slot in the low ones:
    /// one word, so a claim can never land in a round other than the one it read.
    claim: AtomicU64,
    /// Slots finished in the current round.
    finished: AtomicUsize,
    stop: AtomicBool,
}

impl<S> Shared<S> {
    /// Claims and runs slots of `round` until none is left; a panic in `work` poisons
    /// only that slot's mutex and the round still completes.
    fn run_round(&self, round: u64) {
        let mut seen = self.claim.load(Ordering::Acquire);
        while seen >> 32 == round & 0xffff_ffff && ((seen & 0xffff_ffff) as usize) < self.slots.len() {
            match self.claim.compare_exchange_weak(seen, seen + 1, Ordering::AcqRel, Ordering::Acquire) {
                Ok(_) => {
                    let slot = &self.slots[(seen & 0xffff_ffff) as usize];
                    let _ = catch_unwind(AssertUnwindSafe(|| (self.work)(&mut lock(slot))));
                    self.finished.fetch_add(1, Ordering::Release);
                    seen = self.claim.load(Ordering::Acquire);
                }
                Err(now) => seen = now,
            }
        }
    }
}

/// `slots` shared by the caller and up to `threads` worker threads.
pub(crate) struct Lockstep<S: Send + 'static> {
    shared: Arc<Shared<S>>,
    workers: Vec<JoinHandle<()>>,
    round: u64,
}

impl<S: Send + 'static> Lockstep<S> {
    /// A pool over `slots` running `work` with `threads` workers besides the caller
    /// (fewer if there are fewer slots). Fails if the OS refuses a thread.
    pub fn new(slots: Vec<S>, work: fn(&mut S), threads: usize) -> std::io::Result<Self> {
        let threads = threads.min(slots.len().saturating_sub(1));
        let shared = Arc::new(Shared {
            slots: slots.into_iter().map(Mutex::new).collect(),
            work,
            claim: AtomicU64::new(0),
            finished: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
        });
        let mut pool = Self { shared, workers: Vec::with_capacity(threads), round: 0 };
        for w in 1..=threads {
            let shared = pool.shared.clone();
            let handle =
                std::thread::Builder::new().name(format!("reachlab-env-{w}")).spawn(move || worker(&shared))?;
            pool.workers.push(handle);
        }
        Ok(pool)
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.shared.slots.len()
    }

    /// Slot i, locked (between rounds nothing else holds it). A slot whose work panicked
    /// is handed out as it was left.
    pub fn slot(&self, i: usize) -> Option<MutexGuard<'_, S>> {
        self.shared.slots.get(i).map(lock)
    }

    /// Runs `work` once on every slot, in parallel, and returns when all are done.
    pub fn run(&mut self) {
        let shared = &*self.shared;
        self.round += 1;
        shared.finished.store(0, Ordering::Relaxed);
        shared.claim.store((self.round & 0xffff_ffff) << 32, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        shared.run_round(self.round);
        let started = Instant::now();
        while shared.finished.load(Ordering::Acquire) < shared.slots.len() {
            if started.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }
}

impl<S: Send + 'static> Drop for Lockstep<S> {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        for w in self.workers.drain(..) {
            w.thread().unpark();
            let _ = w.join();
        }
    }
}

fn lock<S>(slot: &Mutex<S>) -> MutexGuard<'_, S> {
    slot.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

fn worker<S>(shared: &Shared<S>) {
    // Rounds count from 0 at construction: a round started before this thread ran is
    // still this thread's to join.
    let mut seen = 0;
    loop {
        let idle = Instant::now();
        while shared.claim.load(Ordering::Acquire) >> 32 == seen && !shared.stop.load(Ordering::Acquire) {
            if idle.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                std::thread::park_timeout(Duration::from_millis(10));
            }
        }
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        seen = shared.claim.load(Ordering::Acquire) >> 32;
        shared.run_round(seen);
    }
}

#[cfg(test)]
mod tests {
    use super::Lockstep;

    #[test]
    fn every_slot_runs_exactly_once_per_round_and_a_panic_does_not_stop_the_round() {
        fn work(count: &mut u64) {
            *count += 1;
            if *count == 7 {
                panic!("slot work panicked");
            }
        }
        for threads in 0..4 {
            for slots in 1..8 {
                let mut pool = Lockstep::new(vec![0u64; slots], work, threads).unwrap();
                for _ in 0..300 {
                    pool.run();
                }
                for i in 0..slots {
                    assert_eq!(*pool.slot(i).unwrap(), 300, "{threads} threads, {slots} slots: slot {i}");
                }
            }
        }
    }
}
