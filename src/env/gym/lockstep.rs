//! A lockstep pool: persistent worker threads that each run a fixed function on their
//! share of a set of slots whenever the caller asks, the caller's thread taking slot 0.
//!
//! Between rounds a worker spins for up to [`SPIN`] before it parks, so a caller that
//! asks again within that time (an RL loop stepping a vector env) never pays a thread
//! wake-up; on a VM a wake-up can cost as much as an env step.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker spins before parking.
const SPIN: Duration = Duration::from_micros(200);

struct Shared {
    /// Incremented by the caller to start a round.
    round: AtomicU64,
    /// Workers that finished the current round.
    done: AtomicUsize,
    stop: AtomicBool,
}

/// `slots` shared by the caller and `workers.len()` threads; slot i belongs to
/// participant i mod (workers + 1), participant 0 being the caller.
pub(crate) struct Lockstep<S: Send + 'static> {
    slots: Vec<Arc<Mutex<S>>>,
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    work: fn(&mut S),
}

impl<S: Send + 'static> Lockstep<S> {
    /// A pool over `slots` running `work` with `threads` workers besides the caller
    /// (fewer if there are fewer slots). Fails if the OS refuses a thread.
    pub fn new(slots: Vec<S>, work: fn(&mut S), threads: usize) -> std::io::Result<Self> {
        let slots: Vec<Arc<Mutex<S>>> = slots.into_iter().map(|s| Arc::new(Mutex::new(s))).collect();
        let threads = threads.min(slots.len().saturating_sub(1));
        let shared =
            Arc::new(Shared { round: AtomicU64::new(0), done: AtomicUsize::new(0), stop: AtomicBool::new(false) });
        let mut pool = Self { slots, shared, workers: Vec::with_capacity(threads), work };
        for w in 1..=threads {
            let mine: Vec<Arc<Mutex<S>>> = pool.slots.iter().skip(w).step_by(threads + 1).cloned().collect();
            let shared = pool.shared.clone();
            let handle = std::thread::Builder::new()
                .name(format!("reachlab-env-{w}"))
                .spawn(move || worker(&shared, &mine, work))?;
            pool.workers.push(handle);
        }
        Ok(pool)
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Slot i, locked (between rounds nothing else holds it). A slot whose work panicked
    /// is handed out as it was left.
    pub fn slot(&self, i: usize) -> Option<MutexGuard<'_, S>> {
        self.slots.get(i).map(|s| s.lock().unwrap_or_else(|poisoned| poisoned.into_inner()))
    }

    /// Runs `work` once on every slot, in parallel, and returns when all are done.
    pub fn run(&self) {
        let shared = &*self.shared;
        shared.done.store(0, Ordering::Relaxed);
        shared.round.fetch_add(1, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        for slot in self.slots.iter().step_by(self.workers.len() + 1) {
            let _ = catch_unwind(AssertUnwindSafe(|| (self.work)(&mut slot.lock().unwrap_or_else(|p| p.into_inner()))));
        }
        let started = Instant::now();
        while shared.done.load(Ordering::Acquire) < self.workers.len() {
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
        self.shared.round.fetch_add(1, Ordering::Release);
        for w in self.workers.drain(..) {
            w.thread().unpark();
            let _ = w.join();
        }
    }
}

fn worker<S>(shared: &Shared, mine: &[Arc<Mutex<S>>], work: fn(&mut S)) {
    // Rounds count from 0 at construction: a round started before this thread ran is
    // still this thread's to do.
    let mut seen = 0;
    loop {
        let idle = Instant::now();
        while shared.round.load(Ordering::Acquire) == seen {
            if idle.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                std::thread::park_timeout(Duration::from_millis(10));
            }
        }
        seen = shared.round.load(Ordering::Acquire);
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        for slot in mine {
            // A panic poisons only this slot's mutex; the round still completes.
            let _ = catch_unwind(AssertUnwindSafe(|| work(&mut slot.lock().unwrap_or_else(|p| p.into_inner()))));
        }
        shared.done.fetch_add(1, Ordering::Release);
    }
}
