//! A small spin-waiting pool for the parallel loop of every time step
//! (used by [`VerletList`](crate::VerletList) when its `spin_pool` is set).
//!
//! **Why not rayon here.** A time step at N = 16384 on two threads is
//! ~80 µs of work in one parallel region. Rayon's idle workers yield about
//! 34 times and then sleep on a futex, and on a virtual machine waking a
//! sleeping vCPU costs ~25–35 µs (measured here by `docs/wake-latency.c`:
//! a futex ping-pong round trip of 57–77 µs, against 5.4 µs spinning).
//! Rayon's two threads slept about once per step between them (`perf
//! stat`: ~5000 context switches in 6600 steps). MPI codes such as LAMMPS busy-poll and never pay it.
//! This pool's workers poll (then yield) for [`SPIN`] after each region
//! before they park, so within a run of steps no worker sleeps: in one
//! process, alternating blocks of two drivers from the same state, the
//! two-thread Euler step went from 11.9 to 10.4 ns per particle (best
//! blocks; medians 19.2 to 13.2) at N = 16384 and from 19.1 to 15.0 at
//! N = 65536, with the same bits.
//!
//! **What it does.** [`SpinPool::run`] calls `job(c)` once for every chunk
//! index `c < n`, on the caller and the workers. Each thread has a
//! contiguous range of chunks and then helps with the others' (see
//! `Region`), so which thread runs a chunk can vary: a job must write only
//! its own chunk's outputs, and the results are then the same for any
//! thread count (the crate's rule: fixed chunks, fixed reductions). `run`
//! returns when every chunk is done, and no worker touches `job` after it
//! returns.
//!
//! The protocol (all orderings `SeqCst`): the caller publishes the region,
//! then opens the epoch (odd); a worker announces itself in `active` and
//! only then re-reads the epoch, using the region only while it is still
//! the one it saw; the caller, once every chunk is complete, closes the
//! epoch (even) and waits until `active` is zero. Either the caller's read
//! of `active` sees the worker, or the worker's re-read sees the closed
//! epoch (a Dekker handshake), so the region outlives every use.
#![allow(unsafe_code)]

use std::panic::{AssertUnwindSafe, catch_unwind, resume_unwind};
use std::sync::atomic::{AtomicBool, AtomicPtr, AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// How long an idle worker keeps polling after a region before it parks.
pub const SPIN: Duration = Duration::from_micros(200);
/// Of which the first part with the CPU's spin hint only; after it the
/// worker yields between polls, so that other runnable threads (rayon's
/// workers in a rebuild, say) get the core.
const SPIN_HOT: Duration = Duration::from_micros(50);

/// One parallel loop, on the caller's stack for the duration of `run`.
///
/// The chunks are cut into one contiguous range per thread, each with its
/// own cursor. A thread works through its own range first, then helps with
/// the others' (claiming from their cursors), so every chunk runs once and
/// a slow thread is made up for. Contiguous ranges keep each thread's
/// chunks the same from one region (time step) to the next, so their data
/// stay in that core's cache (claiming every chunk from one shared counter
/// was 20% slower at N = 16384 on two threads).
struct Region<'a> {
    job: &'a (dyn Fn(usize) + Sync),
    n: usize,
    /// Per thread: the next chunk of its range (padded: one cache line each).
    cursors: &'a [Cursor],
    complete: AtomicUsize,
    panic: Mutex<Option<Box<dyn std::any::Any + Send>>>,
}

/// A cursor on its own cache line.
#[repr(align(128))]
#[derive(Default)]
struct Cursor(AtomicUsize);

impl Region<'_> {
    /// The range of chunks of thread `k`.
    fn range(&self, k: usize) -> (usize, usize) {
        let t = self.cursors.len();
        (k * self.n / t, (k + 1) * self.n / t)
    }

    /// Thread `k` claims and runs chunks, its own range first, until none
    /// is left anywhere.
    fn work(&self, k: usize) {
        let t = self.cursors.len();
        for r in (0..t).map(|i| (k + i) % t) {
            let end = self.range(r).1;
            loop {
                let c = self.cursors[r].0.fetch_add(1, SeqCst);
                if c >= end {
                    break;
                }
                if let Err(p) = catch_unwind(AssertUnwindSafe(|| (self.job)(c))) {
                    let mut slot = self.panic.lock().unwrap_or_else(PoisonError::into_inner);
                    slot.get_or_insert(p);
                }
                self.complete.fetch_add(1, SeqCst);
            }
        }
    }
}

#[derive(Default)]
struct Shared {
    /// Odd while a region is open.
    epoch: AtomicU64,
    /// The open region (a `Region<'_>` with its lifetime erased).
    region: AtomicPtr<()>,
    /// Workers between their announcement and their last use of a region.
    active: AtomicUsize,
    /// Workers parked (or about to park) on `wake`.
    sleepers: AtomicUsize,
    exit: AtomicBool,
    lock: Mutex<()>,
    wake: Condvar,
}

/// A pool of `threads - 1` spinning workers; the caller of [`run`](Self::run)
/// is the other thread.
///
/// ```
/// use jam_core::spin::SpinPool;
/// use std::sync::Mutex;
/// let mut pool = SpinPool::new(2);
/// let out: Vec<Mutex<usize>> = (0..10).map(|_| Mutex::new(0)).collect();
/// pool.run(10, &|c| *out[c].lock().unwrap() = c * c);
/// assert_eq!(*out[9].lock().unwrap(), 81);
/// ```
pub struct SpinPool {
    shared: Arc<Shared>,
    workers: Vec<JoinHandle<()>>,
    threads: usize,
    cursors: Vec<Cursor>,
}

impl std::fmt::Debug for SpinPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpinPool")
            .field("threads", &self.threads)
            .finish()
    }
}

impl SpinPool {
    /// A pool of `threads` threads in all (the caller and `threads - 1`
    /// workers; `0` counts as `1`). A worker thread that cannot be started
    /// is left out: the pool then runs with fewer threads, never fails.
    pub fn new(threads: usize) -> Self {
        let shared = Arc::new(Shared::default());
        let workers: Vec<_> = (1..threads.max(1))
            .filter_map(|k| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("jam-spin-{k}"))
                    .spawn(move || worker(&shared, k))
                    .ok()
            })
            .collect();
        let threads = workers.len() + 1;
        Self {
            shared,
            workers,
            threads,
            cursors: (0..threads).map(|_| Cursor::default()).collect(),
        }
    }

    /// Threads that take part in a region, the caller included.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// Run `job(c)` once for every `c < n`, spread over the pool; returns
    /// when all are done. A panic in a job is raised again here, after the
    /// region. (`&mut self`: one region at a time, which the protocol needs.)
    pub fn run(&mut self, n: usize, job: &(dyn Fn(usize) + Sync)) {
        if self.workers.is_empty() || n <= 1 {
            (0..n).for_each(job);
            return;
        }
        let region = Region {
            job,
            n,
            cursors: &self.cursors,
            complete: AtomicUsize::new(0),
            panic: Mutex::new(None),
        };
        for k in 0..self.threads {
            region.cursors[k].0.store(region.range(k).0, SeqCst);
        }
        let sh = &*self.shared;
        sh.region
            .store(std::ptr::from_ref(&region).cast::<()>().cast_mut(), SeqCst);
        let open = sh.epoch.load(SeqCst) + 1;
        sh.epoch.store(open, SeqCst);
        if sh.sleepers.load(SeqCst) > 0 {
            let _guard = sh.lock.lock().unwrap_or_else(PoisonError::into_inner);
            sh.wake.notify_all();
        }
        region.work(0);
        wait_until(|| region.complete.load(SeqCst) >= n);
        sh.epoch.store(open + 1, SeqCst);
        wait_until(|| sh.active.load(SeqCst) == 0);
        sh.region.store(std::ptr::null_mut(), SeqCst);
        let panic = region
            .panic
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        if let Some(p) = panic {
            resume_unwind(p);
        }
    }
}

impl Drop for SpinPool {
    fn drop(&mut self) {
        self.shared.exit.store(true, SeqCst);
        {
            let _guard = self
                .shared
                .lock
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            self.shared.wake.notify_all();
        }
        for w in self.workers.drain(..) {
            // A worker only ends by seeing `exit`; a join error would mean
            // it panicked outside a job, which `Region::work` prevents.
            let _ = w.join();
        }
    }
}

/// Poll `done` with the CPU's spin hint, and after [`SPIN_HOT`] yield
/// between polls: a worker still running a chunk may be waiting for this
/// core (more threads than cores).
fn wait_until(done: impl Fn() -> bool) {
    let start = Instant::now();
    while !done() {
        if start.elapsed() < SPIN_HOT {
            std::hint::spin_loop();
        } else {
            std::thread::yield_now();
        }
    }
}

fn worker(sh: &Shared, k: usize) {
    let mut seen = sh.epoch.load(SeqCst);
    // A region this worker has not yet taken part in is open at epoch `e`.
    let new_region = |e: u64, seen: u64| e % 2 == 1 && e != seen;
    let mut idle_since = Instant::now();
    loop {
        if sh.exit.load(SeqCst) {
            return;
        }
        let e = sh.epoch.load(SeqCst);
        if new_region(e, seen) {
            sh.active.fetch_add(1, SeqCst);
            if sh.epoch.load(SeqCst) == e {
                let ptr = sh.region.load(SeqCst).cast::<Region<'_>>();
                // SAFETY: the epoch is still `e` after this worker announced
                // itself in `active`, so the caller of `run` has not yet
                // passed its wait for `active == 0`: the region it published
                // for `e` is alive until this worker's decrement below.
                if let Some(region) = unsafe { ptr.as_ref() } {
                    region.work(k);
                }
            }
            sh.active.fetch_sub(1, SeqCst);
            seen = e;
            idle_since = Instant::now();
            continue;
        }
        let idle = idle_since.elapsed();
        if idle < SPIN_HOT {
            std::hint::spin_loop();
        } else if idle < SPIN {
            std::thread::yield_now();
        } else {
            let guard = sh.lock.lock().unwrap_or_else(PoisonError::into_inner);
            sh.sleepers.fetch_add(1, SeqCst);
            // Not `epoch == seen`: after a region the epoch is closed (even,
            // `seen + 1`), and a worker that waited only for `seen` never
            // parked again after its first region.
            if !new_region(sh.epoch.load(SeqCst), seen) && !sh.exit.load(SeqCst) {
                // The timeout is a safety net only: `run` notifies.
                let _ = sh
                    .wake
                    .wait_timeout(guard, Duration::from_millis(50))
                    .unwrap_or_else(PoisonError::into_inner);
            }
            sh.sleepers.fetch_sub(1, SeqCst);
            // Spin again only when woken for work, not after a timeout.
            if new_region(sh.epoch.load(SeqCst), seen) {
                idle_since = Instant::now();
            }
        }
    }
}

/// Mutable chunks of a slice, handed out by index to the jobs of one
/// [`SpinPool::run`], which calls each index once.
pub(crate) struct Chunks<'a, T> {
    ptr: *mut T,
    len: usize,
    size: usize,
    _borrow: std::marker::PhantomData<&'a mut [T]>,
}

// SAFETY: the chunks are disjoint and each goes to one job (see `get`), so
// sharing the handle moves `&mut [T]` to other threads: `T: Send` suffices.
unsafe impl<T: Send> Sync for Chunks<'_, T> {}

impl<'a, T> Chunks<'a, T> {
    /// Chunks of `size` elements (the last may be shorter).
    pub(crate) fn new(slice: &'a mut [T], size: usize) -> Self {
        Self {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            size,
            _borrow: std::marker::PhantomData,
        }
    }

    /// Chunk `c` (empty past the end).
    ///
    /// # Safety
    /// At most one reference to chunk `c` may exist at a time: call this
    /// once per index inside the job of one region.
    #[allow(clippy::mut_from_ref)]
    pub(crate) unsafe fn get(&self, c: usize) -> &'a mut [T] {
        let start = (c * self.size).min(self.len);
        let end = (start + self.size).min(self.len);
        // SAFETY: `start..end` lies inside the borrowed slice, and the
        // caller guarantees no other reference to this range exists.
        unsafe { std::slice::from_raw_parts_mut(self.ptr.add(start), end - start) }
    }
}

/// A lazily started [`SpinPool`] sized to the rayon pool it is used from,
/// as a field: cloning gives an empty one (each clone starts its own).
#[derive(Default)]
pub(crate) struct LazyPool(Option<(usize, SpinPool)>);

impl LazyPool {
    /// The pool for the current rayon thread count, started (or restarted,
    /// when that count changed) on first use. Keyed by the count asked
    /// for, not the threads started, so that a failed spawn is not retried
    /// at every call.
    pub(crate) fn get(&mut self) -> &mut SpinPool {
        let threads = rayon::current_num_threads();
        if self.0.as_ref().is_some_and(|(t, _)| *t != threads) {
            self.0 = None;
        }
        &mut self
            .0
            .get_or_insert_with(|| (threads, SpinPool::new(threads)))
            .1
    }
}

impl Clone for LazyPool {
    fn clone(&self) -> Self {
        Self(None)
    }
}

impl std::fmt::Debug for LazyPool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.as_ref().map(|(_, pool)| pool).fmt(f)
    }
}
