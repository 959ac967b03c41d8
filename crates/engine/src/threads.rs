//! The threads a world runs on: the calling thread and a pool of `threads − 1` workers.
//!
//! Parallel work is a list of `n` items taken one at a time from a shared counter by the
//! calling thread and every worker: the caller starts at once instead of sleeping while a worker
//! wakes up (tens to hundreds of µs in a virtual machine), a late worker just takes fewer items,
//! and no worker is left idle beside the caller competing for a core. Which thread runs an item
//! changes no result: every item writes its own output.

use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// How long a worker stays awake after a parallel region, waiting for the next one: a step's
/// serial part between two regions takes tens of µs, and a worker put to sleep takes 10–30 µs
/// to start on the next (on this project's 2-core virtual machine, 2026-12-15: the time from a
/// region's start to the worker's first item, 10–30 µs a step at dense 1e5 on two threads).
/// Kept short so that a world stepped now and then (between outputs, from Python) leaves the
/// cores idle between its steps.
const STAY_AWAKE: Duration = Duration::from_micros(500);

/// A pool of worker threads that works beside the calling thread.
#[derive(Debug)]
pub struct Threads {
    pool: rayon::ThreadPool,
    /// Counts the parallel regions: a worker kept awake after one ([`STAY_AWAKE`]) returns to
    /// the pool as soon as the next starts.
    regions: Arc<AtomicU64>,
}

impl Threads {
    /// `threads` threads in all (the caller and `threads − 1` workers); `None` for one thread.
    /// Fails if the operating system cannot start the workers.
    pub fn new(threads: usize) -> Result<Option<Self>, String> {
        if threads <= 1 {
            return Ok(None);
        }
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads - 1)
            .build()
            .map(|pool| {
                Some(Self {
                    pool,
                    regions: Arc::new(AtomicU64::new(0)),
                })
            })
            .map_err(|e| format!("cannot start {threads} threads: {e}"))
    }

    /// Threads in all, the caller included.
    pub fn count(&self) -> usize {
        self.pool.current_num_threads() + 1
    }

    /// Runs `work(k)` once for every k in `0..n`, on the calling thread and the workers; returns
    /// when all are done.
    pub fn run<F: Fn(usize) + Sync>(&self, n: usize, work: F) {
        let next = AtomicUsize::new(0);
        let take = || loop {
            let k = next.fetch_add(1, Ordering::Relaxed);
            if k >= n {
                break;
            }
            work(k);
        };
        let helpers = self.pool.current_num_threads().min(n.saturating_sub(1));
        // Releases the workers kept awake after the last region.
        self.regions.fetch_add(1, Ordering::Release);
        let finished = AtomicUsize::new(0);
        self.pool.in_place_scope(|scope| {
            for _ in 0..helpers {
                scope.spawn(|_| {
                    // Counts the helper as finished even if `work` panics (the scope then
                    // re-raises the panic on this thread).
                    let _done = Finished(&finished);
                    take();
                });
            }
            take();
            // Wait for the helpers without sleeping: a thread put to sleep in the scope's
            // blocking wait takes 100-200 µs to wake in a virtual machine, a few percent of a
            // step. Spin briefly, then yield the core in case there are more threads than cores.
            wait_until(|| finished.load(Ordering::Acquire) >= helpers);
        });
        // Keeps every worker awake a while for the next region, which then finds it running
        // (a task on each worker that returns when the next region starts, or after
        // STAY_AWAKE; it yields the core between checks once past a short spin, in case
        // there are more threads than cores).
        let region = self.regions.load(Ordering::Acquire);
        for _ in 0..self.pool.current_num_threads() {
            let regions = Arc::clone(&self.regions);
            self.pool.spawn(move || {
                let until = Instant::now() + STAY_AWAKE;
                wait_until_or(|| regions.load(Ordering::Acquire) != region, Some(until));
            });
        }
    }
}

/// `f(k)` for every k in `0..n`, on `pool`'s threads where there is a pool and more than one
/// item, in the order of k (which thread computes an item changes nothing).
pub(crate) fn map_items<T: Send>(
    pool: Option<&Threads>,
    n: usize,
    f: impl Fn(usize) -> T + Sync,
) -> Vec<T> {
    match pool {
        Some(pool) if n > 1 => {
            let slots: Vec<Mutex<Option<T>>> = (0..n).map(|_| Mutex::new(None)).collect();
            pool.run(n, |k| {
                let item = f(k);
                if let Ok(mut slot) = slots[k].lock() {
                    *slot = Some(item);
                }
            });
            // A slot is empty only if its lock was poisoned (a panic elsewhere): redo it.
            (slots.into_iter().enumerate())
                .map(|(k, s)| s.into_inner().ok().flatten().unwrap_or_else(|| f(k)))
                .collect()
        }
        _ => (0..n).map(f).collect(),
    }
}

/// Returns once `ready()` is true: spins briefly, then yields the core between tries in case
/// there are more threads than cores (the thread it waits for may need this one's core).
pub(crate) fn wait_until(ready: impl Fn() -> bool) {
    wait_until_or(ready, None);
}

/// [`wait_until`], giving up at `until` (checked only once past the spin) where it is given.
fn wait_until_or(ready: impl Fn() -> bool, until: Option<Instant>) {
    let mut spins = 0u32;
    while !ready() {
        if spins < 4096 {
            spins += 1;
            std::hint::spin_loop();
        } else if until.is_some_and(|t| Instant::now() >= t) {
            return;
        } else {
            std::thread::yield_now();
        }
    }
}

/// Adds one to a count when dropped (at the end of a helper, or while it unwinds).
struct Finished<'a>(&'a AtomicUsize);

impl Drop for Finished<'_> {
    fn drop(&mut self) {
        self.0.fetch_add(1, Ordering::Release);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every item of every region runs exactly once, whether the next region comes at once
    /// (the workers still awake from the last) or after they have gone back to sleep, and a
    /// pool dropped while its workers are kept awake goes away.
    #[test]
    fn regions_back_to_back_and_apart_run_every_item_once() {
        let pool = Threads::new(3).unwrap().unwrap();
        assert_eq!(pool.count(), 3);
        let runs: Vec<AtomicUsize> = (0..50).map(|_| AtomicUsize::new(0)).collect();
        for region in 0..20 {
            if region % 5 == 4 {
                std::thread::sleep(STAY_AWAKE * 3);
            }
            pool.run(runs.len(), |k| {
                runs[k].fetch_add(1, Ordering::Relaxed);
            });
            // Each region's items are done when `run` returns.
            assert!(runs.iter().all(|r| r.load(Ordering::Relaxed) == region + 1));
        }
        pool.run(1, |k| assert_eq!(k, 0));
        pool.run(0, |_| panic!("no item in an empty region"));
        assert_eq!(pool.regions.load(Ordering::Relaxed), 22);
        drop(pool);
    }
}
