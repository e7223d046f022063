//! `jam_run::blocks` against independent references: the complete blocks
//! of a stopped run are the same blocks as those of the same run finished;
//! all the blocks of a finished run give its own `corr.csv`, `windows.csv`
//! and fit; two runs pooled give `jam merge`'s tables; a blocks file reads
//! back as the set it was written from; a pool directory is its blocks
//! files pooled in name order; other state points, unequal blocks and
//! foreign files are refused in one line.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

#[path = "support/tables.rs"]
mod tables;

use jam_corr::LineAccumulator;
use jam_fit::Protocol;
use jam_run::blocks::{BLOCKS_FORMAT, BlockFilter, BlockSet};
use jam_run::merge::merge;
use jam_run::{Checkpoint, RunConfig, RunError, RunOptions, Summary};
use tables::assert_tables_close;

/// Steps per strain unit at the rate below (dt = 0.2).
const STEPS_PER_STRAIN: f64 = 1.0 / (1e-2 * 0.2);

/// N = 256 at 1e-2: 100 line frames in 10 blocks of 10, 10 window frames.
fn config(seed: u64, rate: f64, sampled: f64) -> RunConfig {
    RunConfig {
        n: 256,
        rate,
        seed,
        transient: 0.2,
        strain: 0.2 + sampled,
        corr_every: 0.01,
        window_every: Some(0.1),
        checkpoint_every: 0.5,
        centres: 4,
        ..RunConfig::default()
    }
}

fn run_in(config: RunConfig, dir: &Path, stop_after: Option<u64>) -> Result<Summary, RunError> {
    let opts = RunOptions {
        stop_after,
        ..RunOptions::new(dir)
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| jam_run::start(config, &opts))
}

/// The runs every test reads, made once: `a` (seed 1) and `b` (seed 2)
/// finished, `a-stopped` the run `a` stopped in its fifth block.
fn runs() -> &'static (PathBuf, Summary) {
    static ROOT: OnceLock<(PathBuf, Summary)> = OnceLock::new();
    ROOT.get_or_init(|| {
        let root = Path::new(env!("CARGO_TARGET_TMPDIR")).join("blocks-runs");
        let _ = fs::remove_dir_all(&root);
        let a = run_in(config(1, 1e-2, 1.0), &root.join("a"), None).unwrap();
        run_in(config(2, 1e-2, 1.0), &root.join("b"), None).unwrap();
        // Transient, then 4.5 blocks of 0.1 strain each.
        let steps = ((0.2 + 0.45) * STEPS_PER_STRAIN).round() as u64;
        let stopped = run_in(config(1, 1e-2, 1.0), &root.join("a-stopped"), Some(steps));
        assert!(
            matches!(stopped, Err(RunError::Stopped { .. })),
            "{stopped:?}"
        );
        (root, a)
    })
}

fn dir(name: &str) -> PathBuf {
    runs().0.join(name)
}

fn checkpoint(name: &str) -> Checkpoint {
    Checkpoint::load(&dir(name).join("checkpoint.json")).unwrap()
}

fn csv(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    let mut out = Vec::new();
    write(&mut out).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn a_stopped_runs_complete_blocks_are_the_finished_runs_first_blocks() {
    let finished = checkpoint("a");
    let full = BlockSet::load(&dir("a-stopped"), BlockFilter::Full).unwrap();
    let filled = BlockSet::load(&dir("a-stopped"), BlockFilter::Filled).unwrap();
    // 4.5 blocks: 4 complete, the fifth half filled.
    assert_eq!(full.line_blocks.len(), 4);
    assert_eq!(filled.line_blocks.len(), 5);
    assert_eq!(full.line_blocks[..], finished.line_blocks[..4]);
    assert_eq!(full.window_blocks[..], finished.window_blocks[..4]);
    assert_eq!(filled.line_blocks[..4], finished.line_blocks[..4]);
    let (part, whole) = (
        filled.line_blocks[4].frames(),
        finished.line_blocks[4].frames(),
    );
    assert!(part > 0 && part < whole, "{part} of {whole}");
    assert_eq!(full.frames(), 40);
    assert!((full.strain_sampled() - 0.4).abs() < 1e-12);
    assert!(
        full.sources[0].contains("4 of 10 blocks"),
        "{:?}",
        full.sources
    );
}

/// A finished run whose last block is short (frames left out for a grid
/// collision are not counted: the last block misses them) gives all its
/// blocks; the same checkpoint before its last step does not.
#[test]
fn a_finished_run_with_left_out_frames_gives_every_block() {
    let mut ck = checkpoint("a");
    let partial = BlockSet::load(&dir("a-stopped"), BlockFilter::Filled).unwrap();
    ck.line_blocks[9] = partial.line_blocks[4].clone();
    ck.corr_frames = 95;
    ck.corr_skipped = 5;
    let set = BlockSet::of_checkpoint(&ck, "a", BlockFilter::Full).unwrap();
    assert_eq!(set.line_blocks.len(), 10);
    ck.step -= 1;
    let set = BlockSet::of_checkpoint(&ck, "a", BlockFilter::Full).unwrap();
    assert_eq!(set.line_blocks.len(), 9);
}

#[test]
fn all_blocks_of_a_finished_run_give_its_own_tables_and_fit() {
    let summary = &runs().1;
    let set = BlockSet::load(&dir("a"), BlockFilter::Full).unwrap();
    assert_eq!(set.line_blocks.len(), 10);
    let line = set.line_table().unwrap();
    let windows = set.window_table().unwrap();
    let read = |f: &str| fs::read_to_string(dir("a").join(f)).unwrap();
    assert_eq!(csv(|w| line.to_csv(w)), read("corr.csv"));
    assert_eq!(csv(|w| windows.to_csv(w)), read("windows.csv"));
    let fit = set.fit(&Protocol::PAPER).unwrap();
    let value = |v| serde_json::to_value(v).unwrap();
    assert_eq!(value(&fit.summary), value(&summary.fit));
}

#[test]
fn two_runs_pooled_give_the_merges_tables() {
    let mut set = BlockSet::load(&dir("a"), BlockFilter::Full).unwrap();
    set.pool(BlockSet::load(&dir("b"), BlockFilter::Full).unwrap())
        .unwrap();
    assert_eq!(set.line_blocks.len(), 20);
    assert_eq!(set.window_blocks.len(), 20);
    assert_eq!(set.sources.len(), 2);
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("merged");
    merge(&[dir("a"), dir("b")], &out).unwrap();
    // The merge sums each replica's blocks first: the same sums in another
    // order, so equal to rounding.
    let read = |f: &str| fs::read_to_string(out.join(f)).unwrap();
    assert_tables_close(
        &csv(|w| set.line_table().unwrap().to_csv(w)),
        &read("corr.csv"),
        1e-12,
    );
    assert_tables_close(
        &csv(|w| set.window_table().unwrap().to_csv(w)),
        &read("windows.csv"),
        1e-12,
    );
    // The jackknife runs over all 20 blocks, not over the 2 runs.
    let fit = set.fit(&Protocol::PAPER).unwrap();
    assert_eq!(fit.summary.jackknife_blocks, Some(20));
}

#[test]
fn a_blocks_file_reads_back_as_the_set_it_was_written_from() {
    let mut set = BlockSet::load(&dir("a-stopped"), BlockFilter::Full).unwrap();
    set.pool(BlockSet::load(&dir("b"), BlockFilter::Full).unwrap())
        .unwrap();
    assert_eq!(set.line_blocks.len(), 14);
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("blocks.json");
    set.save(&path).unwrap();
    let text = fs::read_to_string(&path).unwrap();
    assert_eq!(text.lines().count(), 1);
    assert!(text.contains(BLOCKS_FORMAT));
    // A file is taken whole, whatever the filter.
    let back = BlockSet::load(&path, BlockFilter::Filled).unwrap();
    assert_eq!(back, set);
    let value =
        |s: &BlockSet| serde_json::to_value(s.fit(&Protocol::PAPER).unwrap().summary).unwrap();
    assert_eq!(value(&back), value(&set));
}

/// A pool directory: its blocks files, one per run, pooled in the order of
/// their names (not of the directory listing), the same set as the runs
/// pooled by hand; a `blocks.json` there is read as the pool; refusals name
/// the file.
#[test]
fn a_pool_directory_is_its_blocks_files_pooled_in_name_order() {
    let tmp = tempfile::tempdir().unwrap();
    let pool = tmp.path().join("pool");
    fs::create_dir(&pool).unwrap();
    let e = BlockSet::load(&pool, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("no checkpoint.json, blocks.json or blocks-*.json"),
        "{e}"
    );

    let a = BlockSet::load(&dir("a"), BlockFilter::Full).unwrap();
    let b = BlockSet::load(&dir("b"), BlockFilter::Full).unwrap();
    let stopped = BlockSet::load(&dir("a-stopped"), BlockFilter::Full).unwrap();
    // Written in another order than their names', beside files it ignores.
    b.save(&pool.join("blocks-02-b.json")).unwrap();
    a.save(&pool.join("blocks-10-a.json")).unwrap();
    stopped
        .save(&pool.join("blocks-01-a-stopped.json"))
        .unwrap();
    fs::write(pool.join("corr.csv"), "x,g\n").unwrap();
    fs::write(pool.join("run.json"), "{}").unwrap();
    let mut by_hand = stopped.clone();
    by_hand.pool(b.clone()).unwrap();
    by_hand.pool(a.clone()).unwrap();
    let loaded = BlockSet::load(&pool, BlockFilter::Full).unwrap();
    assert_eq!(loaded, by_hand);
    assert_eq!(loaded.line_blocks.len(), 24);
    assert!(
        loaded.sources[0].contains("a-stopped"),
        "{:?}",
        loaded.sources
    );

    // A pool's blocks.json is the pool, whatever else the directory holds.
    a.save(&pool.join("blocks.json")).unwrap();
    assert_eq!(BlockSet::load(&pool, BlockFilter::Full).unwrap(), a);
    fs::remove_file(pool.join("blocks.json")).unwrap();

    // A file that does not pool is named.
    let mut other = a.clone();
    other.state_point.rate = 2e-2;
    other.save(&pool.join("blocks-03-other.json")).unwrap();
    let e = BlockSet::load(&pool, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("blocks-03-other.json") && e.contains("another state point: rate"),
        "{e}"
    );
}

#[test]
fn other_state_points_unequal_blocks_and_foreign_files_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let mut set = BlockSet::load(&dir("a"), BlockFilter::Full).unwrap();
    let before = set.clone();

    // Another rate.
    let mut other = set.clone();
    other.state_point.rate = 2e-2;
    let e = set.pool(other).unwrap_err().to_string();
    assert!(e.contains("another state point: rate"), "{e}");

    // Blocks of twice the frames: a run of twice the sampled strain.
    let mut long = set.clone();
    for b in &mut long.line_blocks {
        let copy: LineAccumulator = b.clone();
        b.merge(&copy).unwrap();
    }
    let e = set.pool(long).unwrap_err().to_string();
    assert!(
        e.contains("equal block lengths") && e.contains("20..20"),
        "{e}"
    );
    // A refused pool leaves the set as it was.
    assert_eq!(set, before);

    // 5 % is allowed (the one-frame differences of a run's own split), just:
    // one block of 100 frames beside one of 105.
    let merged = |blocks: &[LineAccumulator]| {
        let mut acc = LineAccumulator::new();
        for b in blocks {
            acc.merge(b).unwrap();
        }
        acc
    };
    let partial = BlockSet::load(&dir("a-stopped"), BlockFilter::Filled).unwrap();
    let (mut hundred, mut hundred_five) = (before.clone(), before.clone());
    hundred.line_blocks = vec![merged(&before.line_blocks)];
    let mut more = before.line_blocks.clone();
    more.push(partial.line_blocks[4].clone());
    assert_eq!(partial.line_blocks[4].frames(), 5);
    hundred_five.line_blocks = vec![merged(&more)];
    hundred.pool(hundred_five.clone()).unwrap();
    assert_eq!(hundred.frames(), 205);
    // 110 beside 100 is refused.
    let mut hundred_ten = hundred_five.clone();
    hundred_ten.line_blocks[0]
        .merge(&partial.line_blocks[4])
        .unwrap();
    assert_eq!(hundred_ten.line_blocks[0].frames(), 110);
    let mut hundred = before.clone();
    hundred.line_blocks = vec![merged(&before.line_blocks)];
    assert!(hundred.pool(hundred_ten).is_err());

    // Windows only where every pooled set has them.
    let mut no_windows = before.clone();
    no_windows.window_blocks.clear();
    let mut with_first = no_windows.clone();
    with_first.pool(before.clone()).unwrap();
    assert!(with_first.window_blocks.is_empty());
    assert!(with_first.window_table().is_err());
    let mut with_second = before.clone();
    with_second.pool(no_windows).unwrap();
    assert!(with_second.window_blocks.is_empty());

    // A run without a complete block yet.
    let early = tmp.path().join("early");
    let steps = ((0.2 + 0.05) * STEPS_PER_STRAIN).round() as u64;
    run_in(config(3, 1e-2, 1.0), &early, Some(steps)).unwrap_err();
    let e = BlockSet::load(&early, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(e.contains("no complete jackknife block"), "{e}");
    assert!(BlockSet::load(&early, BlockFilter::Filled).is_ok());

    // Files that are not blocks files.
    let foreign = tmp.path().join("foreign.json");
    fs::write(&foreign, "{\"x\": 1}").unwrap();
    let e = BlockSet::load(&foreign, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("foreign.json") && e.contains("not a valid jam file") && e.contains("format"),
        "{e}"
    );
    // Blocks without a format or a state point (docs/extract_blocks.py's).
    let mut older = serde_json::to_value(&before).unwrap();
    for key in ["format", "state_point", "length", "sources"] {
        older.as_object_mut().unwrap().remove(key);
    }
    fs::write(&foreign, older.to_string()).unwrap();
    let e = BlockSet::load(&foreign, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("without a format") && e.contains("jackknife_tables"),
        "{e}"
    );
    let mut wrong = serde_json::to_value(&before).unwrap();
    wrong["format"] = "jam-blocks-0".into();
    fs::write(&foreign, wrong.to_string()).unwrap();
    let e = BlockSet::load(&foreign, BlockFilter::Full)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("jam-blocks-0") && e.contains(BLOCKS_FORMAT),
        "{e}"
    );
}

/// The sampled strain counts the frame interval in whole steps, as the run
/// took it: 0.01 at 1e-2 and dt = 0.2 is 5 steps exactly, at 3e-3 it is
/// 16.67 steps, taken as 17 (0.0102 strain a frame); at zero rate the
/// frames are counted in time.
#[test]
fn the_sampled_strain_is_the_frames_in_whole_steps() {
    let mut set = BlockSet::load(&dir("b"), BlockFilter::Full).unwrap();
    assert_eq!(set.frames(), 100);
    assert!((set.strain_sampled() - 1.0).abs() < 1e-12);
    set.state_point.rate = 3e-3;
    assert!((set.strain_sampled() - 100.0 * 17.0 * 3e-3 * 0.2).abs() < 1e-12);
    // At zero rate the interval is time: 0.01 is one step of dt = 0.2.
    set.state_point.rate = 0.0;
    assert!((set.strain_sampled() - 100.0 * 0.2).abs() < 1e-12);
}
