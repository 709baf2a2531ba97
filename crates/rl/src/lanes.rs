//! Persistent helper threads for fine-grained parallel work: the phases of a sharded SAC update
//! (`sac.threads`) and the steps of the Python vector env. The calling thread works on the first chunk of
//! items while each helper works on one of the others; between jobs a helper spins for a short while
//! before it parks. On a VM, waking a parked thread or spawning one costs tens of microseconds — a large
//! part of one env step or update phase — and a thread pool that hands work to sleeping workers (rayon)
//! pays it two or three times per job. Spinning is bounded by [`SPIN`], so idle lanes cost nothing.
//! Which thread runs which chunk never changes a result: chunks are fixed by the item count.
use std::any::Any;
use std::panic::{catch_unwind, resume_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::{self, JoinHandle};
use std::time::{Duration, Instant};

/// How long a helper spins for the next job before it parks.
const SPIN: Duration = Duration::from_micros(2000);

/// A borrowed job, valid until the helper has marked its generation done (see [`Lane::run`]).
struct JobPtr(*mut (dyn FnMut() + Send + 'static));
// SAFETY: the pointee is `Send`, and `Lanes::run` keeps it alive and unaliased until the helper is done.
unsafe impl Send for JobPtr {}

#[derive(Default)]
struct Shared {
    posted: AtomicU64,
    done: AtomicU64,
    stop: AtomicBool,
    job: Mutex<Option<JobPtr>>,
    panic: Mutex<Option<Box<dyn Any + Send>>>,
}

struct Lane {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
}

fn helper_loop(shared: &Shared) {
    let mut seen = 0;
    loop {
        let since = Instant::now();
        while shared.posted.load(Ordering::Acquire) == seen {
            if shared.stop.load(Ordering::Acquire) {
                return;
            }
            if since.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                // unpark() before park() leaves a token, so a job posted in between is not missed.
                thread::park_timeout(Duration::from_millis(50));
            }
        }
        seen = shared.posted.load(Ordering::Acquire);
        let job = shared.job.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take();
        if let Some(JobPtr(f)) = job {
            // SAFETY: see `Lanes::run`: the closure lives until `done` reaches `seen`.
            if let Err(p) = catch_unwind(AssertUnwindSafe(|| unsafe { (*f)() })) {
                *shared.panic.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(p);
            }
        }
        shared.done.store(seen, Ordering::Release);
    }
}

impl Lane {
    fn spawn() -> Self {
        let shared = Arc::new(Shared::default());
        let theirs = Arc::clone(&shared);
        let thread = thread::Builder::new().name("skillchain-vector".into()).spawn(move || helper_loop(&theirs)).expect("spawning a vector-env thread");
        Self { shared, thread: Some(thread) }
    }

    fn post(&self, job: &mut (dyn FnMut() + Send + '_)) -> u64 {
        // SAFETY (lifetime erasure): `Lanes::run` waits for this generation before `job` goes out of scope.
        let ptr: *mut (dyn FnMut() + Send + 'static) = unsafe { std::mem::transmute(job as *mut (dyn FnMut() + Send + '_)) };
        *self.shared.job.lock().unwrap_or_else(std::sync::PoisonError::into_inner) = Some(JobPtr(ptr));
        let generation = self.shared.posted.fetch_add(1, Ordering::AcqRel) + 1;
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
        generation
    }

    fn wait(&self, generation: u64) -> Option<Box<dyn Any + Send>> {
        let since = Instant::now();
        while self.shared.done.load(Ordering::Acquire) < generation {
            if since.elapsed() < SPIN {
                std::hint::spin_loop();
            } else {
                thread::yield_now();
            }
        }
        self.shared.panic.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take()
    }
}

impl Drop for Lane {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Release);
        if let Some(t) = self.thread.take() {
            t.thread().unpark();
            let _ = t.join();
        }
    }
}

/// The calling thread plus up to `cores - 1` helpers.
pub struct Lanes {
    helpers: Vec<Lane>,
    /// Held for the whole of a [`Lanes::run`], so that lanes shared between clones (see `Sac`) never take
    /// two jobs at once.
    busy: Mutex<()>,
}

impl std::fmt::Debug for Lanes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Lanes").field("helpers", &self.helpers.len()).finish()
    }
}

impl Lanes {
    /// Enough helpers for `items` items on this machine's cores (none for one item or one core).
    pub fn new(items: usize) -> Self {
        let cores = thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get);
        Self::with_helpers(items.min(cores).saturating_sub(1))
    }

    /// Exactly `helpers` helper threads (tests).
    pub fn with_helpers(helpers: usize) -> Self {
        Self { helpers: (0..helpers).map(|_| Lane::spawn()).collect(), busy: Mutex::new(()) }
    }

    /// Runs `f(i, &mut items[i])` for every item, in contiguous chunks: the first on this thread, the
    /// others on the helpers. A panic in any chunk is re-raised here after every chunk has finished.
    pub fn run<T: Send>(&self, items: &mut [T], f: &(dyn Fn(usize, &mut T) + Sync)) {
        if items.is_empty() {
            return;
        }
        let _busy = self.busy.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        let lanes = self.helpers.len() + 1;
        let size = items.len().div_ceil(lanes).max(1);
        let mut chunks: Vec<(usize, &mut [T])> = items.chunks_mut(size).enumerate().map(|(c, ch)| (c * size, ch)).collect();
        let mut jobs: Vec<Box<dyn FnMut() + Send + '_>> = chunks
            .drain(1..)
            .map(|(start, chunk)| Box::new(move || chunk.iter_mut().enumerate().for_each(|(j, it)| f(start + j, it))) as Box<dyn FnMut() + Send + '_>)
            .collect();
        let posted: Vec<(usize, u64)> = jobs.iter_mut().enumerate().map(|(h, job)| (h, self.helpers[h].post(job.as_mut()))).collect();
        let mine = chunks.pop().map(|(start, chunk)| catch_unwind(AssertUnwindSafe(|| chunk.iter_mut().enumerate().for_each(|(j, it)| f(start + j, it)))));
        // Every posted job must finish before `jobs` (and the borrows inside) can be dropped.
        let theirs: Vec<Box<dyn Any + Send>> = posted.into_iter().filter_map(|(h, g)| self.helpers[h].wait(g)).collect();
        drop(jobs);
        if let Some(Err(p)) = mine {
            resume_unwind(p);
        }
        if let Some(p) = theirs.into_iter().next() {
            resume_unwind(p);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_item_is_visited_once_with_its_index() {
        let lanes = Lanes::with_helpers(2);
        for n in [0, 1, 2, 3, 7] {
            let mut items: Vec<(usize, u32)> = vec![(usize::MAX, 0); n];
            for _ in 0..100 {
                lanes.run(&mut items, &|i, it: &mut (usize, u32)| {
                    it.0 = i;
                    it.1 += 1;
                });
            }
            assert!(items.iter().enumerate().all(|(i, it)| *it == (i, 100)), "{n}: {items:?}");
        }
    }

    #[test]
    fn a_panic_on_a_helper_reaches_the_caller_and_the_lanes_stay_usable() {
        let lanes = Lanes::with_helpers(1);
        let mut items = vec![0u32; 4];
        let r = catch_unwind(AssertUnwindSafe(|| lanes.run(&mut items, &|i, _| assert!(i != 3, "item three"))));
        assert!(r.is_err());
        lanes.run(&mut items, &|_, it| *it += 1);
        assert_eq!(items, vec![1; 4]);
    }
}
