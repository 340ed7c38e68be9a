//! A lockstep pool: persistent worker threads that, whenever the caller asks, run a
//! fixed function once on every one of a set of slots, together with the caller's
//! thread.
//!
//! Slot i belongs to thread i mod (workers + 1) (the caller is thread 0), so each env
//! stays on one core and keeps its caches warm there. (When every slot went to whichever
//! thread claimed it first, envs changed cores between rounds, and a VecEnv of 2 on 2
//! cores got 77–84 % of what the same envs give on threads that never wait for each
//! other, against 83–93 % now.) A thread that has run its own slots takes any others not
//! yet claimed, so when a VM's host takes a worker's core away before it has started, the
//! caller steps that slot itself instead of waiting for the core to come back. Between
//! rounds a worker spins for twice as long as it waited the last time, within [`SPIN`] and
//! [`SPIN_MAX`], before it parks: a caller that asks again at a steady pace (an RL loop
//! whose learner takes up to 1 ms between steps) never pays a thread wake-up, which on a VM
//! costs as much as an env step, and a pool left idle costs its cores at most 2 ms.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// The shortest an idle worker spins before parking, and how long the caller spins
/// waiting for workers before it yields its core.
const SPIN: Duration = Duration::from_micros(200);

/// The longest an idle worker spins before parking.
const SPIN_MAX: Duration = Duration::from_millis(2);

struct Shared<S> {
    slots: Vec<Slot<S>>,
    work: fn(&mut S),
    /// The current round; a worker joins when it changes.
    round: AtomicU64,
    /// Threads taking part: the caller and the workers.
    threads: usize,
    /// Slots finished in the current round.
    finished: AtomicUsize,
    stop: AtomicBool,
}

/// Aligned to 128 bytes (two cache lines, as adjacent-line prefetch pairs them) so that
/// one thread claiming or locking its slot never evicts a line another thread's slot is
/// using.
#[repr(align(128))]
struct Slot<S> {
    state: Mutex<S>,
    /// The last round that claimed this slot.
    claimed: AtomicU64,
}

impl<S> Shared<S> {
    fn new(slots: Vec<S>, work: fn(&mut S), threads: usize) -> Self {
        Self {
            slots: slots.into_iter().map(|s| Slot { state: Mutex::new(s), claimed: AtomicU64::new(0) }).collect(),
            work,
            round: AtomicU64::new(0),
            threads,
            finished: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
        }
    }

    /// Runs `thread`'s own slots of `round`, then any other slot no thread has claimed; a
    /// panic in `work` poisons only that slot's mutex and the round still completes.
    fn run_round(&self, round: u64, thread: usize) {
        let own = (thread..self.slots.len()).step_by(self.threads);
        // Others' slots from the back of their lists, where their owners get last.
        let others = (0..self.slots.len()).rev().filter(|i| i % self.threads != thread);
        for slot in own.chain(others).map(|i| &self.slots[i]) {
            let last = slot.claimed.load(Ordering::Acquire);
            if last < round && slot.claimed.compare_exchange(last, round, Ordering::AcqRel, Ordering::Acquire).is_ok() {
                let _ = catch_unwind(AssertUnwindSafe(|| (self.work)(&mut lock(&slot.state))));
                self.finished.fetch_add(1, Ordering::Release);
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
        let shared = Arc::new(Shared::new(slots, work, threads + 1));
        let mut pool = Self { shared, workers: Vec::with_capacity(threads), round: 0 };
        for w in 1..=threads {
            let shared = pool.shared.clone();
            let handle =
                std::thread::Builder::new().name(format!("reachlab-env-{w}")).spawn(move || worker(&shared, w))?;
            pool.workers.push(handle);
        }
        Ok(pool)
    }

    /// Number of slots.
    pub fn len(&self) -> usize {
        self.shared.slots.len()
    }

    /// Worker threads besides the caller's.
    pub fn threads(&self) -> usize {
        self.workers.len()
    }

    /// Slot i, locked (between rounds nothing else holds it). A slot whose work panicked
    /// is handed out as it was left.
    pub fn slot(&self, i: usize) -> Option<MutexGuard<'_, S>> {
        self.shared.slots.get(i).map(|slot| lock(&slot.state))
    }

    /// Runs `work` once on every slot, in parallel, and returns when all are done.
    pub fn run(&mut self) {
        let shared = &*self.shared;
        self.round += 1;
        shared.finished.store(0, Ordering::Relaxed);
        shared.round.store(self.round, Ordering::Release);
        for w in &self.workers {
            w.thread().unpark();
        }
        shared.run_round(self.round, 0);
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

fn worker<S>(shared: &Shared<S>, thread: usize) {
    // Rounds count from 0 at construction: a round started before this thread ran is
    // still this thread's to join.
    let (mut seen, mut spin) = (0, SPIN);
    loop {
        let idle = Instant::now();
        while shared.round.load(Ordering::Acquire) == seen && !shared.stop.load(Ordering::Acquire) {
            if idle.elapsed() < spin {
                std::hint::spin_loop();
            } else {
                std::thread::park_timeout(Duration::from_millis(10));
            }
        }
        spin = (2 * idle.elapsed()).clamp(SPIN, SPIN_MAX);
        if shared.stop.load(Ordering::Acquire) {
            return;
        }
        seen = shared.round.load(Ordering::Acquire);
        shared.run_round(seen, thread);
    }
}

#[cfg(test)]
mod tests {
    use super::{Lockstep, Shared};
    use std::sync::atomic::Ordering;

    #[test]
    fn a_thread_runs_its_own_slots_then_those_of_threads_that_have_not_started() {
        use std::sync::atomic::AtomicU64;
        static RUNS: AtomicU64 = AtomicU64::new(0);
        // Each slot records when it ran: 1 for the first slot run, 2 for the next, ...
        let shared = Shared::new(vec![0u64; 7], |when| *when = RUNS.fetch_add(1, Ordering::Relaxed) + 1, 3);
        shared.round.store(1, Ordering::Release);
        shared.run_round(1, 0);
        shared.run_round(1, 2); // too late: nothing is left
        let order: Vec<u64> = shared.slots.iter().map(|s| *s.state.lock().unwrap()).collect();
        // Thread 0 owns slots 0, 3 and 6, then takes the others from the back.
        assert_eq!(order, [1, 7, 6, 2, 5, 4, 3]);
        assert_eq!(shared.finished.load(Ordering::Acquire), 7);
    }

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
