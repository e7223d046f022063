//! The spinning pool against a direct count: every chunk index runs exactly
//! once per region and is done when `run` returns, for any thread count
//! (more threads than cores included), region sizes from 0 up, and jobs of
//! uneven length; a job's panic reaches the caller and leaves the pool
//! usable.
#![allow(clippy::unwrap_used)]

use std::sync::atomic::{AtomicU32, Ordering};

use jam_core::spin::SpinPool;

#[test]
fn every_index_runs_once_per_region() {
    for threads in [1, 2, 3, 5] {
        let mut pool = SpinPool::new(threads);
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
    let mut pool = SpinPool::new(2);
    let done = AtomicU32::new(0);
    for _ in 0..3 {
        // Longer than the polling window: the worker parks in between.
        std::thread::sleep(jam_core::spin::SPIN * 3);
        pool.run(64, &|_| {
            done.fetch_add(1, Ordering::Relaxed);
        });
    }
    assert_eq!(done.load(Ordering::Relaxed), 192);
}

#[test]
fn a_panicking_job_reaches_the_caller_and_the_pool_goes_on() {
    let mut pool = SpinPool::new(3);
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
