//! The spinning pool against a direct count: every chunk index runs exactly
//! once per region and is done when `run` returns, for any thread count
//! (more threads than cores included), region sizes from 0 up, and jobs of
//! uneven length; a job's panic reaches the caller and leaves the pool
//! usable.
#![allow(clippy::unwrap_used)]

use std::collections::HashSet;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

use jam_core::spin::SpinPool;

/// Held while a pool starts its workers (until each has named itself), so
/// that the worker threads of a pool can be told from those of another
/// test's pool by their ids.
static STARTING: Mutex<()> = Mutex::new(());

/// The ids of this process's pool workers (threads named `jam-spin-K`).
fn worker_tids() -> HashSet<u64> {
    std::fs::read_dir("/proc/self/task")
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| {
            std::fs::read_to_string(e.path().join("comm"))
                .is_ok_and(|c| c.trim_end().starts_with("jam-spin-"))
        })
        .filter_map(|e| e.file_name().to_str()?.parse().ok())
        .collect()
}

/// A pool of `threads` and the ids of its worker threads.
fn pool_with_workers(threads: usize) -> (SpinPool, Vec<u64>) {
    let _starting = STARTING.lock().unwrap_or_else(|e| e.into_inner());
    let before = worker_tids();
    let pool = SpinPool::new(threads);
    // A worker names itself once it runs: wait for all of them, so that
    // none is still unnamed when the next pool starts.
    let t0 = Instant::now();
    loop {
        let mut tids: Vec<u64> = worker_tids().difference(&before).copied().collect();
        if tids.len() == pool.threads() - 1 {
            tids.sort_unstable();
            return (pool, tids);
        }
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "the workers never started: {tids:?}"
        );
        std::thread::yield_now();
    }
}

/// Wait until thread `tid` of this process is asleep in the kernel (state
/// `S` in `/proc/self/task/TID/stat`): a pool worker is so only when it
/// has parked on the pool's condition variable (polling and yielding it is
/// runnable, `R`). Fails after a generous bound that only a worker that
/// never parks reaches.
fn wait_until_parked(tid: u64) {
    let stat = format!("/proc/self/task/{tid}/stat");
    let t0 = Instant::now();
    loop {
        let text = std::fs::read_to_string(&stat).unwrap();
        // The state follows the parenthesised command name.
        let state = text.rsplit_once(')').unwrap().1.split_whitespace().next();
        if state == Some("S") {
            return;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(600),
            "worker {tid} never parked (state {state:?})"
        );
        std::thread::sleep(Duration::from_micros(100));
    }
}

#[test]
fn every_index_runs_once_per_region() {
    for threads in [1, 2, 3, 5] {
        let (mut pool, _) = pool_with_workers(threads);
        assert_eq!(pool.threads(), threads);
        let counts: Vec<AtomicU32> = (0..97).map(|_| AtomicU32::new(0)).collect();
        for region in 0..1500u32 {
            let n = (region as usize * 7) % counts.len();
            pool.run(n, &|c| {
                // Uneven work, so that threads finish out of turn and help
                // with each other's ranges.
                if (c * 31 + region as usize).is_multiple_of(11) {
                    std::thread::yield_now();
                }
                counts[c].fetch_add(1, Ordering::Relaxed);
            });
            for (c, count) in counts.iter().enumerate() {
                let want = u32::from(c < n);
                assert_eq!(
                    count.swap(0, Ordering::Relaxed),
                    want,
                    "{threads} threads, region {region}, n = {n}, index {c}"
                );
            }
        }
    }
}

#[test]
fn regions_after_an_idle_spell_wake_the_parked_workers() {
    let (mut pool, workers) = pool_with_workers(2);
    assert_eq!(workers.len(), 1, "{workers:?}");
    let done = AtomicU32::new(0);
    for _ in 0..3 {
        // Each region starts once the worker has parked (the event, not a
        // sleep that a loaded machine can make too short).
        wait_until_parked(workers[0]);
        pool.run(64, &|_| {
            done.fetch_add(1, Ordering::Relaxed);
        });
    }
    assert_eq!(done.load(Ordering::Relaxed), 192);
}

#[test]
fn a_panicking_job_reaches_the_caller_and_the_pool_goes_on() {
    let (mut pool, _) = pool_with_workers(3);
    let hit = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        pool.run(40, &|c| assert!(c != 17, "chunk 17 fails"));
    }));
    let message = hit.unwrap_err();
    let text = message
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| message.downcast_ref::<String>().cloned())
        .unwrap_or_default();
    assert!(text.contains("chunk 17 fails"), "{text:?}");
    let sum = AtomicU32::new(0);
    pool.run(40, &|c| {
        sum.fetch_add(c as u32, Ordering::Relaxed);
    });
    assert_eq!(sum.load(Ordering::Relaxed), 780);
}
