//! `jam_run::merge` against independent references: the merged bytes do
//! not depend on the order of the directories nor on the threads; the
//! pooled tables equal the pair-count-weighted sum of the replicas' own
//! tables; replicas of other state points, unfinished runs and runs of one
//! trajectory are refused in one line; and the errors from the spread
//! between replicas agree with those of one run of the same sampled strain.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

#[path = "support/tables.rs"]
mod tables;

use jam_corr::{LineAccumulator, WindowAccumulator};
use jam_run::merge::{MergedSummary, REPLICA_ERROR_SOURCE, merge};
use jam_run::{Checkpoint, FitModel, FitSummary, RunConfig, RunError, RunOptions, Summary};
use tables::{assert_tables_close, close, table};

/// Replicas of the statistical test: seeds 1..=R.
const R: u64 = 8;
/// Each replica's transient. At phi_J a random start's pressure is still
/// ~1 % high 2 strain units after the start (measured at N = 512, 1e-2):
/// 6 leaves no drift the test can see.
const TRANSIENT: f64 = 6.0;
/// Strain each replica samples; the long run samples R times as much.
const SAMPLED: f64 = 10.0;

/// N = 512 at phi_J, 1e-2. N = 256 was tried first: its box (L = 18.8)
/// leaves exp1 five points on [2, L/4], and xi came out at 57 % relative
/// error from 24 strain units, with single replicas at xi = 1.7e4; at
/// N = 512 the same sampled strain gives about 6 %.
fn config(seed: u64, transient: f64, sampled: f64) -> RunConfig {
    RunConfig {
        n: 512,
        rate: 1e-2,
        seed,
        transient,
        strain: transient + sampled,
        sample_every: 0.01,
        corr_every: 0.01,
        window_every: Some(0.1),
        checkpoint_every: 5.0,
        centres: 4,
        ..RunConfig::default()
    }
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

/// A run on one thread (the machine's other core is not ours to spin on).
fn run(config: RunConfig, dir: &Path) -> Summary {
    let opts = RunOptions::new(dir);
    in_pool(1, || jam_run::start(config, &opts)).unwrap()
}

/// The replicas of the statistical test, made once for every test here.
fn replicas() -> &'static [PathBuf] {
    static DIRS: OnceLock<Vec<PathBuf>> = OnceLock::new();
    DIRS.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("merge-replicas");
        let _ = fs::remove_dir_all(&root);
        (1..=R)
            .map(|seed| {
                let dir = root.join(format!("seed-{seed}"));
                run(config(seed, TRANSIENT, SAMPLED), &dir);
                dir
            })
            .collect()
    })
}

fn read(dir: &Path, name: &str) -> String {
    fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
}

fn checkpoint(dir: &Path) -> Checkpoint {
    Checkpoint::load(&dir.join("checkpoint.json")).unwrap()
}

fn column(header: &[String], name: &str) -> usize {
    header.iter().position(|h| h == name).unwrap()
}

#[test]
fn the_merge_does_not_depend_on_the_order_of_the_dirs_or_the_threads() {
    let dirs = replicas();
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let in_order = in_pool(1, || merge(dirs, &a)).unwrap();
    let mut shuffled: Vec<PathBuf> = dirs.iter().rev().cloned().collect();
    shuffled.rotate_left(3);
    let other = in_pool(2, || merge(&shuffled, &b)).unwrap();
    for file in [
        "summary.json",
        "corr.csv",
        "windows.csv",
        "fit.json",
        "g.svg",
        "windows.svg",
    ] {
        assert_eq!(read(&a, file), read(&b, file), "{file}");
    }
    // As values: a verdict's NaN (written as null) is not equal to itself.
    let value = |s: &MergedSummary| serde_json::to_value(s).unwrap();
    assert_eq!(value(&in_order), value(&other));
    // summary.json reads back as the typed summary the merge returned.
    let back: MergedSummary = serde_json::from_str(&read(&a, "summary.json")).unwrap();
    assert_eq!(value(&back), value(&in_order));
    // Replica order: by seed, whatever the order given.
    let seeds: Vec<u64> = in_order.replica_runs.iter().map(|r| r.seed).collect();
    assert_eq!(seeds, (1..=R).collect::<Vec<_>>());
    assert_eq!(in_order.replicas, R as usize);
    assert_eq!(in_order.fit.jackknife_blocks, Some(R as usize));
    assert_eq!(
        in_order.fit.error_source.as_deref(),
        Some(REPLICA_ERROR_SOURCE)
    );
}

/// The pooled `g`, `g_x`, `C_rot`, ... against each replica's own table
/// (read back from its `corr.csv` and `windows.csv`), weighted by its pair
/// (window) counts and its `<|dv|^2>`; and against the blocks of every
/// replica merged in reverse order.
#[test]
fn the_pooled_tables_are_the_weighted_sum_of_the_replicas_tables() {
    let dirs = replicas();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("merged");
    merge(dirs, &out).unwrap();
    let cks: Vec<Checkpoint> = dirs.iter().map(|d| checkpoint(d)).collect();

    // Line correlations: every column but pairs is C/(norm_r) with one
    // pair count M_r(k), so sum_r M_r v_r norm_r / (sum_r M_r norm).
    let (header, merged) = table(&read(&out, "corr.csv"));
    let tables: Vec<Vec<Vec<f64>>> = dirs.iter().map(|d| table(&read(d, "corr.csv")).1).collect();
    let pairs = column(&header, "pairs");
    // <|dv|^2>/2 for g and the c_ne_se columns, C_xx(0) and C_yy(0) for g_x, g_y.
    let line: Vec<LineAccumulator> = cks
        .iter()
        .map(|c| {
            let mut acc = LineAccumulator::new();
            for b in &c.line_blocks {
                acc.merge(b).unwrap();
            }
            acc
        })
        .collect();
    let half = |acc: &LineAccumulator| 0.5 * acc.sum_dv2() / acc.occupied() as f64;
    let c0 = |acc: &LineAccumulator, s: &[f64]| s[0] / acc.pairs()[0] as f64;
    let norms = |acc: &LineAccumulator| -> [f64; 5] {
        let h = half(acc);
        [c0(acc, acc.s_xx()), c0(acc, acc.s_yy()), h, h, h]
    };
    let mut total = LineAccumulator::new();
    for acc in &line {
        total.merge(acc).unwrap();
    }
    let total_norms = norms(&total);
    for (k, row) in merged.iter().enumerate() {
        let m: Vec<u64> = tables.iter().map(|t| t[k][pairs] as u64).collect();
        assert_eq!(row[pairs] as u64, m.iter().sum::<u64>(), "pairs at row {k}");
        for (c, name) in ["g_x", "g_y", "g", "c_ne_se", "c_se_ne"].iter().enumerate() {
            let j = column(&header, name);
            let sum: f64 = (0..dirs.len())
                .filter(|&r| m[r] > 0)
                .map(|r| m[r] as f64 * tables[r][k][j] * norms(&line[r])[c])
                .sum();
            let expect = sum / (row[pairs] * total_norms[c]);
            let expect = if row[pairs] == 0.0 { f64::NAN } else { expect };
            assert!(
                close(row[j], expect, 1e-9),
                "{name} at row {k}: {} vs {expect}",
                row[j]
            );
        }
    }

    // Windows: C = sum/(W half), so sum_r W_r C_r half_r / (W half).
    let (header, merged_w) = table(&read(&out, "windows.csv"));
    let tables: Vec<Vec<Vec<f64>>> = dirs
        .iter()
        .map(|d| table(&read(d, "windows.csv")).1)
        .collect();
    let windows = column(&header, "windows");
    let w_half: Vec<f64> = cks
        .iter()
        .map(|c| {
            let (dv2, n) = c
                .window_blocks
                .iter()
                .fold((0.0, 0), |(s, n), b| (s + b.sum_dv2(), n + b.particles()));
            0.5 * dv2 / n as f64
        })
        .collect();
    let all_half = w_half
        .iter()
        .zip(&cks)
        .map(|(h, c)| 2.0 * h * c.window_blocks.iter().map(|b| b.particles()).sum::<u64>() as f64)
        .sum::<f64>()
        / (2.0
            * cks
                .iter()
                .flat_map(|c| &c.window_blocks)
                .map(|b| b.particles())
                .sum::<u64>() as f64);
    for (k, row) in merged_w.iter().enumerate() {
        let w: Vec<f64> = tables.iter().map(|t| t[k][windows]).collect();
        assert_eq!(row[windows], w.iter().sum::<f64>(), "windows at row {k}");
        for name in ["c_rot", "c_div"] {
            let j = column(&header, name);
            let sum: f64 = (0..dirs.len())
                .filter(|&r| w[r] > 0.0)
                .map(|r| w[r] * tables[r][k][j] * w_half[r])
                .sum();
            let expect = sum / (row[windows] * all_half);
            assert!(
                close(row[j], expect, 1e-9),
                "{name} at row {k}: {} vs {expect}",
                row[j]
            );
        }
    }

    // Every block of every replica merged in reverse order: the same table
    // up to the order of the float sums.
    let mut reversed = LineAccumulator::new();
    let mut reversed_w = WindowAccumulator::new();
    for c in cks.iter().rev() {
        for b in c.line_blocks.iter().rev() {
            reversed.merge(b).unwrap();
        }
        for b in c.window_blocks.iter().rev() {
            reversed_w.merge(b).unwrap();
        }
    }
    let mut text = Vec::new();
    reversed.result().unwrap().to_csv(&mut text).unwrap();
    assert_tables_close(
        &String::from_utf8(text).unwrap(),
        &read(&out, "corr.csv"),
        1e-12,
    );
    let mut text = Vec::new();
    reversed_w.result().unwrap().to_csv(&mut text).unwrap();
    assert_tables_close(
        &String::from_utf8(text).unwrap(),
        &read(&out, "windows.csv"),
        1e-12,
    );
}

/// `xi` of exp1 on the protocol's exp1 range: the fit itself when the
/// protocol chose exp1, else its comparison fit beside exp2.
fn exp1_xi(fit: &FitSummary) -> (f64, f64) {
    let (xi, err) = match fit.model {
        Some(FitModel::Exp1) => (fit.xi, fit.xi_error),
        _ => (fit.xi_exp1, fit.xi_exp1_error),
    };
    (
        xi.expect("an exp1 xi"),
        err.expect("a jackknife error of xi"),
    )
}

/// The key statistical test: R replicas merged against one run of the same
/// sampled strain. An error estimated from `R` replicas is uncertain by
/// `1/sqrt(2(R-1))` relative; the long run's blocking error by
/// `1/sqrt(2(B-1))` with `B` the blocks of its plateau level, its
/// jackknife error of xi by `1/sqrt(2(10-1))`. The ratio of the two errors
/// must lie within 3 of the combined relative sigmas (in log), the means
/// within 3 combined errors.
#[test]
fn merged_errors_agree_with_one_long_run_of_the_same_sampled_strain() {
    let started = std::time::Instant::now();
    let dirs = replicas();
    let tmp = tempfile::tempdir().unwrap();
    let long_dir = tmp.path().join("long");
    let long = run(config(100, TRANSIENT, SAMPLED * R as f64), &long_dir);
    let out = tmp.path().join("merged");
    let merged = merge(dirs, &out).unwrap();

    // The statics against a direct computation from the replicas' own
    // summary.json means and sample counts.
    let summaries: Vec<Summary> = dirs
        .iter()
        .map(|d| serde_json::from_str(&read(d, "summary.json")).unwrap())
        .collect();
    let n: Vec<f64> = summaries.iter().map(|s| s.samples as f64).collect();
    let m: Vec<f64> = summaries.iter().map(|s| s.p.mean.unwrap()).collect();
    let total: f64 = n.iter().sum();
    let mean = m.iter().zip(&n).map(|(m, n)| m * n).sum::<f64>() / total;
    let var = m
        .iter()
        .zip(&n)
        .map(|(m, n)| n * (m - mean).powi(2))
        .sum::<f64>()
        / ((R - 1) as f64 * total);
    let all: Vec<f64> = dirs
        .iter()
        .flat_map(|d| checkpoint(d).samples)
        .map(|s| s.pressure)
        .collect();
    let direct = all.iter().sum::<f64>() / all.len() as f64;
    let (mp, me) = (merged.p.mean.unwrap(), merged.p.error.unwrap());
    assert!(
        close(mp, mean, 1e-12) && close(mp, direct, 1e-12),
        "{mp} {mean} {direct}"
    );
    assert!(close(me, var.sqrt(), 1e-9), "{me} vs {}", var.sqrt());
    assert_eq!(merged.p.samples, all.len());
    assert_eq!(merged.p.replica_means, m);
    assert_eq!(merged.samples, long.samples, "the same sampled strain");

    // p: the error between replicas against the long run's blocking error.
    let blocking = jam_observables::block_average(
        &checkpoint(&long_dir)
            .samples
            .iter()
            .map(|s| s.pressure)
            .collect::<Vec<_>>(),
    )
    .unwrap();
    let (lp, le) = (long.p.mean.unwrap(), long.p.error.unwrap());
    assert_eq!(le, blocking.std_error);
    let level = &blocking.levels[blocking.chosen_level];
    let u_long = level.std_error_uncertainty / level.std_error;
    let u_r = 1.0 / (2.0 * (R - 1) as f64).sqrt();
    let sigma_ln = (u_r * u_r + u_long * u_long).sqrt();
    let ratio_p = me / le;
    let z_p = (mp - lp) / (me * me + le * le).sqrt();

    // xi: the jackknife over replicas against the jackknife over the long
    // run's blocks of frames.
    let (mx, mxe) = exp1_xi(&merged.fit);
    let (lx, lxe) = exp1_xi(&long.fit);
    let blocks = long.fit.jackknife_blocks.unwrap();
    let u_blocks = 1.0 / (2.0 * (blocks - 1) as f64).sqrt();
    let sigma_ln_xi = (u_r * u_r + u_blocks * u_blocks).sqrt();
    let ratio_xi = mxe / lxe;
    let z_xi = (mx - lx) / (mxe * mxe + lxe * lxe).sqrt();

    eprintln!(
        "R = {R} replicas of {SAMPLED} strain (transient {TRANSIENT}) against one run of {}:",
        SAMPLED * R as f64
    );
    eprintln!(
        "  p: merged {mp:.6e} +- {me:.3e} (blocking of the replicas {:.3e}, drift {:.2e} +- {:.2e}), long {lp:.6e} +- {le:.3e} (plateau {}, {} blocks); error ratio {ratio_p:.3} (1 +- {sigma_ln:.3} in log), means {z_p:+.2} sigma",
        merged.p.blocking_error.unwrap(),
        merged.p.drift.unwrap(),
        merged.p.drift_error.unwrap(),
        blocking.plateau,
        level.n_blocks
    );
    eprintln!(
        "  xi (exp1; models {:?} / {:?}): merged {mx:.4} +- {mxe:.4}, long {lx:.4} +- {lxe:.4}; error ratio {ratio_xi:.3} (1 +- {sigma_ln_xi:.3} in log), means {z_xi:+.2} sigma",
        merged.fit.model, long.fit.model
    );
    eprintln!("  {:.1} s", started.elapsed().as_secs_f64());
    assert!(
        ratio_p.ln().abs() <= 3.0 * sigma_ln,
        "p error ratio {ratio_p}"
    );
    assert!(z_p.abs() <= 3.0, "p means differ by {z_p} sigma");
    assert!(
        ratio_xi.ln().abs() <= 3.0 * sigma_ln_xi,
        "xi error ratio {ratio_xi}"
    );
    assert!(z_xi.abs() <= 3.0, "xi means differ by {z_xi} sigma");
    assert!(merged.p.warning.is_none(), "{:?}", merged.p.warning);
}

/// Tiny runs for the refusals.
fn tiny(seed: u64) -> RunConfig {
    RunConfig {
        n: 128,
        rate: 1e-2,
        seed,
        transient: 0.1,
        strain: 0.4,
        sample_every: 0.01,
        corr_every: 0.02,
        window_every: Some(0.1),
        checkpoint_every: 0.2,
        centres: 4,
        ..RunConfig::default()
    }
}

fn refusal(dirs: &[&Path], out: &Path) -> String {
    let dirs: Vec<PathBuf> = dirs.iter().map(|d| d.to_path_buf()).collect();
    match merge(&dirs, out) {
        Err(RunError::Failed(e)) => {
            assert!(!e.contains('\n'), "one line: {e}");
            e
        }
        other => panic!("expected a refusal, got {other:?}"),
    }
}

fn copy_dir(from: &Path, to: &Path) {
    fs::create_dir_all(to).unwrap();
    for e in fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn other_state_points_unfinished_runs_and_one_trajectory_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name);
    let out = dir("out");
    run(tiny(1), &dir("a"));
    run(tiny(2), &dir("b"));
    // Seed, strain and transient may differ.
    run(
        RunConfig {
            strain: 0.5,
            transient: 0.2,
            ..tiny(3)
        },
        &dir("longer"),
    );
    let ok = merge(&[dir("a"), dir("b"), dir("longer")], &out).unwrap();
    assert_eq!(ok.replicas, 3);
    assert_eq!(ok.replica_runs[2].strain, 0.5);

    run(
        RunConfig {
            grid_h: 0.4,
            ..tiny(4)
        },
        &dir("grid"),
    );
    let e = refusal(&[&dir("a"), &dir("grid")], &dir("out2"));
    assert!(
        e.contains("grid_h 0.5 vs 0.4") && e.contains("different state points"),
        "{e}"
    );
    assert!(e.contains(&dir("grid").display().to_string()), "{e}");
    run(
        RunConfig {
            rate: 2e-2,
            ..tiny(5)
        },
        &dir("rate"),
    );
    let e = refusal(&[&dir("rate"), &dir("b")], &dir("out2"));
    // Named in replica order (by seed): b first.
    assert!(e.contains("rate 0.01 vs 0.02"), "{e}");
    assert!(!dir("out2").exists(), "nothing written on a refusal");

    // Unfinished: stopped with a checkpoint, so no summary.json.
    let opts = RunOptions {
        stop_after: Some(100),
        ..RunOptions::new(dir("stopped"))
    };
    let stopped = in_pool(1, || jam_run::start(tiny(6), &opts));
    assert!(matches!(stopped, Err(RunError::Stopped { .. })));
    let e = refusal(&[&dir("a"), &dir("stopped")], &out);
    assert!(
        e.contains("not a finished run") && e.contains(&dir("stopped").display().to_string()),
        "{e}"
    );
    let e = refusal(&[&dir("a"), &dir("missing")], &out);
    assert!(
        e.contains("missing") && e.contains("not a directory"),
        "{e}"
    );

    // One replica, one directory twice, a copy (same seed).
    let e = refusal(&[&dir("a")], &out);
    assert!(e.contains("at least 2 replicas"), "{e}");
    let e = refusal(&[&dir("a"), &dir("a")], &out);
    assert!(e.contains("same directory"), "{e}");
    copy_dir(&dir("a"), &dir("copy"));
    let e = refusal(&[&dir("a"), &dir("copy")], &out);
    assert!(e.contains("same configuration (seed 1)"), "{e}");
    // The output may not be a replica.
    let e = refusal(&[&dir("a"), &dir("b")], &dir("a"));
    assert!(e.contains("holds a run"), "{e}");

    // Two runs from frames of one trajectory at its own state point follow
    // it: the merge sees the equal samples and refuses.
    let parent = dir("parent");
    run(
        RunConfig {
            strain: 0.6,
            frames_every: 0.1,
            ..tiny(7)
        },
        &parent,
    );
    let frames = jam_core::read_frames(std::io::BufReader::new(
        fs::File::open(parent.join("frames.xyz")).unwrap(),
    ))
    .unwrap();
    let mut starts = Vec::new();
    for (k, strain) in [0.2, 0.3].into_iter().enumerate() {
        let f = frames
            .iter()
            .find(|f| (f.strain - strain).abs() < 1e-9)
            .unwrap();
        let path = dir(&format!("start-{k}.xyz"));
        let mut w = fs::File::create(&path).unwrap();
        jam_core::write_frame(&mut w, f).unwrap();
        let replica = dir(&format!("from-{k}"));
        run(
            RunConfig {
                from: Some(path.display().to_string()),
                transient: 0.05,
                strain: 0.4,
                ..tiny(8 + k as u64)
            },
            &replica,
        );
        starts.push(replica);
    }
    let e = refusal(&[&starts[0], &starts[1]], &out);
    assert!(
        e.contains("follow one trajectory") && e.contains("strain"),
        "{e}"
    );
}
