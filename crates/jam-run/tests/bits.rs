//! The bits of a fixed run, pinned: a refactoring of the run, the kernels or
//! the steppers that changes a trajectory, a sampled static or a pooled
//! correlation by one bit fails here. The pinned digests were taken from
//! commit 182a5a8 (before the run became generic over its pair law and
//! observables); a change that is meant to alter the bits must say so and
//! re-pin them.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use jam_run::{Checkpoint, RunConfig, RunOptions};

/// FNV-1a over the bit patterns: stable across Rust versions and platforms.
fn digest(values: impl IntoIterator<Item = f64>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for v in values {
        for b in v.to_bits().to_le_bytes() {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn numbers(csv: &str) -> Vec<f64> {
    csv.lines()
        .skip(1)
        .flat_map(|l| {
            l.split(',')
                .map(|v| v.trim().parse::<f64>().unwrap_or(f64::NAN))
        })
        .collect()
}

/// The pinned run: N = 256 at 1e-2, 0.4 strain with 0.1 of transient.
fn fixed_run() -> RunConfig {
    RunConfig {
        n: 256,
        rate: 1e-2,
        transient: 0.1,
        strain: 0.4,
        corr_every: 0.02,
        window_every: Some(0.1),
        checkpoint_every: 0.1,
        ..RunConfig::default()
    }
}

#[test]
fn a_fixed_run_keeps_its_bits() {
    let dir = tempfile::tempdir().unwrap();
    let config = fixed_run();
    let opts = RunOptions {
        out: dir.path().to_path_buf(),
        ..RunOptions::default()
    };
    jam_run::start(config, &opts).unwrap();
    let text = std::fs::read_to_string(dir.path().join("checkpoint.json")).unwrap();
    let ck: Checkpoint = serde_json::from_str(&text).unwrap();
    let positions = digest(ck.x.iter().chain(&ck.y).copied());
    let statics = digest(
        ck.samples
            .iter()
            .flat_map(|r| [r.energy, r.pressure, r.p_xy, r.sigma, r.z, r.z_nr]),
    );
    let corr = digest(numbers(
        &std::fs::read_to_string(dir.path().join("corr.csv")).unwrap(),
    ));
    let windows = digest(numbers(
        &std::fs::read_to_string(dir.path().join("windows.csv")).unwrap(),
    ));
    println!("{positions:#x} {statics:#x} {corr:#x} {windows:#x}");
    assert_eq!(
        [positions, statics, corr, windows],
        [
            0xe87a7b2c914ef011,
            0x0cc0f2545740c534,
            0xb780e247df51fb1c,
            0x994430043847f867
        ],
        "the run's bits changed"
    );
}

/// A run stopped on 2 threads and resumed on 1 (and one resumed on 3)
/// ends with the bits of the run made on 1 thread throughout: the
/// reductions have a fixed order, and the checkpoint carries the list's
/// build for a bit-exact restart.
#[test]
fn a_resume_on_another_thread_count_keeps_the_bits() {
    let pool = |t: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .unwrap()
    };
    let config = fixed_run();
    let whole = tempfile::tempdir().unwrap();
    pool(1).install(|| jam_run::start(config.clone(), &RunOptions::new(whole.path())).unwrap());
    for (first, second) in [(2, 1), (1, 3)] {
        let parts = tempfile::tempdir().unwrap();
        let stop = RunOptions {
            stop_after: Some(123),
            ..RunOptions::new(parts.path())
        };
        let stopped = pool(first).install(|| jam_run::start(config.clone(), &stop));
        assert!(matches!(
            stopped,
            Err(jam_run::RunError::Stopped { step: 123, .. })
        ));
        pool(second).install(|| jam_run::resume(&RunOptions::new(parts.path())).unwrap());
        for file in [
            "timeseries.csv",
            "corr.csv",
            "windows.csv",
            "checkpoint.xyz",
        ] {
            let a = std::fs::read(whole.path().join(file)).unwrap();
            let b = std::fs::read(parts.path().join(file)).unwrap();
            assert!(a == b, "{file} differs after {first} then {second} threads");
        }
    }
}
