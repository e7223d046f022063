//! The jackknife blocks of runs of one state point, pooled across runs and
//! kept in a small file: the measurement of a run whose checkpoint will not
//! outlive its machine, to refit and to pool with later runs
//! (docs/cluster.md, "Blocks files").
//!
//! A run splits its correlation frames in order into equal blocks (fixed
//! fractions of the whole run's frames, [`crate::schedule::block_of`]), and
//! its fit's errors are a jackknife over those blocks. A [`BlockSet`] holds
//! such blocks, taken from a run's `checkpoint.json` (a run still going has
//! filled only its first ones) or read from a blocks file, with the state
//! point they share. [`BlockSet::pool`] adds the blocks of another run of
//! the same state point (an independent run, or the next segment of one
//! trajectory) so that one jackknife runs over all of them. A pool kept as
//! one blocks file per run in a directory ([`POOL_FILES`]) loads as one set:
//! adding a run adds a file.
//!
//! ```no_run
//! use std::path::Path;
//! use jam_run::blocks::{BlockFilter, BlockSet};
//! let mut set = BlockSet::load(Path::new("runs/rate-5e-5-b"), BlockFilter::Full)?;
//! set.pool(BlockSet::load(Path::new("runs/rate-5e-5-c"), BlockFilter::Full)?)?;
//! set.save(Path::new("docs/data/rate-5e-5-blocks.json"))?;
//! let fit = set.fit(&jam_fit::Protocol::PAPER)?;
//! println!("ell = {:?} +- {:?} over {} blocks", fit.summary.ell, fit.summary.ell_error, set.line_blocks.len());
//! # Ok::<(), jam_run::RunError>(())
//! ```

use std::path::Path;

use jam_corr::{LineAccumulator, LineCorrelations, WindowAccumulator, WindowCorrelations};
use jam_fit::Protocol;
use serde::{Deserialize, Serialize};

use crate::RunError;
use crate::checkpoint::Checkpoint;
use crate::files::{read_json, write_atomic};
use crate::fitting::{RunFit, fit_with_jackknife_using};
use crate::merge::{StatePoint, pooled};
use crate::schedule::Schedule;

/// The `format` of a blocks file.
pub const BLOCKS_FORMAT: &str = "jam-blocks-1";

/// How far the frame counts of pooled blocks may differ: the largest over
/// the smallest. The leave-one-out jackknife weighs every block alike, so
/// blocks of unequal length would weigh the short ones too much; the 5 %
/// leaves room for the one-frame differences of a run's own split.
pub const MAX_BLOCK_SPREAD: f64 = 1.05;

/// Which of a run's blocks a [`BlockSet`] takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BlockFilter {
    /// Every block with at least one frame (a leave-one-out of an empty
    /// block is the pooled table and would shrink the jackknife error).
    Filled,
    /// Only the complete blocks (the run's frame count has passed their
    /// end, or the run has finished): of a run still going, its last, partly filled block is left
    /// out, so that every block stands for the same strain, as the
    /// jackknife assumes.
    Full,
}

/// Jackknife blocks of one state point, with where they came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BlockSet {
    /// [`BLOCKS_FORMAT`], checked when a file is read.
    pub format: String,
    /// The physics and the measurement every block shares.
    pub state_point: StatePoint,
    /// Box side `L` (units of the small diameter).
    pub length: f64,
    /// One line per run the blocks came from: its name, the blocks taken of
    /// its blocks, and their frame counts.
    pub sources: Vec<String>,
    /// Line-correlation accumulators, one per block.
    pub line_blocks: Vec<LineAccumulator>,
    /// Window accumulators of the same blocks; empty when some run had none
    /// (then [`window_table`](Self::window_table) is an error).
    pub window_blocks: Vec<WindowAccumulator>,
}

impl BlockSet {
    /// The blocks of a run's checkpoint that `filter` takes; `name` names
    /// the run in [`sources`](Self::sources). Errors: a checkpoint whose
    /// configuration has no schedule.
    pub fn of_checkpoint(
        ck: &Checkpoint,
        name: &str,
        filter: BlockFilter,
    ) -> Result<Self, RunError> {
        let schedule = Schedule::new(&ck.config)?;
        let (total, nb) = (schedule.corr_frames, ck.line_blocks.len() as u64);
        let finished = ck.step >= schedule.total;
        // Block b holds the frames d with block_of(d) = b, those below
        // ceil((b + 1) total / nb): it is complete once the run's frame
        // count has passed that, and every block is once the run has
        // finished (frames left out for a grid collision are not counted,
        // so they leave the last block short of its share).
        let complete = |b: usize| finished || ck.corr_frames * nb >= (b as u64 + 1) * total;
        let keep: Vec<usize> = (0..ck.line_blocks.len())
            .filter(|&i| {
                ck.line_blocks[i].frames() > 0 && (filter == BlockFilter::Filled || complete(i))
            })
            .collect();
        let frames: Vec<u64> = keep.iter().map(|&i| ck.line_blocks[i].frames()).collect();
        let window_blocks = if ck.window_blocks.len() == ck.line_blocks.len() {
            keep.iter().map(|&i| ck.window_blocks[i].clone()).collect()
        } else {
            Vec::new()
        };
        Ok(Self {
            format: BLOCKS_FORMAT.to_string(),
            state_point: StatePoint::of(ck),
            length: ck.length,
            sources: vec![format!(
                "{name}: {} of {} blocks, frames {frames:?}",
                keep.len(),
                ck.line_blocks.len()
            )],
            line_blocks: keep.iter().map(|&i| ck.line_blocks[i].clone()).collect(),
            window_blocks,
        })
    }

    /// The blocks at `path`: a run directory (its `checkpoint.json`, with
    /// `filter`), a blocks file that [`save`](Self::save) wrote (all its
    /// blocks), or a pool directory without a checkpoint: its `blocks.json`,
    /// or else its blocks files `blocks-*.json` pooled in the order of their
    /// names ([`POOL_FILES`]: one file per run, so that adding a run to a
    /// pool adds a file rather than rewriting one). Errors: an unreadable
    /// file, a file of another format or one of blocks without a format
    /// (docs/extract_blocks.py's older kind, which has no state point to
    /// check a pool against), a directory with none of those files, files
    /// that [`pool`](Self::pool) refuses, no filled block.
    pub fn load(path: &Path, filter: BlockFilter) -> Result<Self, RunError> {
        let name = path.display().to_string();
        let set = if path.join("checkpoint.json").is_file() {
            let ck = Checkpoint::load(&path.join("checkpoint.json"))?;
            Self::of_checkpoint(&ck, &name, filter)?
        } else if path.join("blocks.json").is_file() {
            Self::load(&path.join("blocks.json"), filter)?
        } else if path.is_dir() {
            let files = pool_files(path)?;
            let mut files = files.iter();
            let Some(first) = files.next() else {
                return Err(RunError::Failed(format!(
                    "{name} has no checkpoint.json, blocks.json or {POOL_FILES} file"
                )));
            };
            let mut set = Self::load(first, filter)?;
            for file in files {
                set.pool(Self::load(file, filter)?)
                    .map_err(|e| RunError::Failed(format!("{}: {e}", file.display())))?;
            }
            set
        } else {
            let value: serde_json::Value = read_json(path)?;
            if value.get("format").is_none() && value.get("line_blocks").is_some() {
                // docs/extract_blocks.py's files: blocks without a state
                // point, which nothing could check a pool against.
                return Err(RunError::Failed(format!(
                    "{name} holds blocks without a format or a state point (an older \
                     kind, docs/extract_blocks.py's): jam.jackknife_tables reads it; \
                     a BlockSet needs a file that docs/pool_runs.sh or save wrote"
                )));
            }
            let set: Self = serde_json::from_value(value)
                .map_err(|e| RunError::Failed(format!("{name} is not a valid jam file: {e}")))?;
            if set.format != BLOCKS_FORMAT {
                return Err(RunError::Failed(format!(
                    "{name} is a blocks file of format {:?}; this build reads {BLOCKS_FORMAT:?}",
                    set.format
                )));
            }
            set
        };
        if set.line_blocks.is_empty() {
            let which = match filter {
                BlockFilter::Filled => "filled",
                BlockFilter::Full => "complete",
            };
            return Err(RunError::Failed(format!(
                "{name} has no {which} jackknife block yet"
            )));
        }
        Ok(set)
    }

    /// Write the set to `path` as one line of JSON (about 50 KB a block at
    /// N = 65536), atomically.
    pub fn save(&self, path: &Path) -> Result<(), RunError> {
        write_atomic(path, |w| {
            serde_json::to_writer(&mut *w, self).map_err(std::io::Error::other)?;
            writeln!(w)
        })
        .map_err(RunError::Failed)
    }

    /// Add the blocks of `other`. Refused, naming the difference: another
    /// state point (the rule of `jam merge`, [`StatePoint::first_difference`]),
    /// or blocks whose frame counts differ by more than [`MAX_BLOCK_SPREAD`]
    /// from this set's (give the runs equal block lengths: a run's blocks
    /// are a tenth of its sampled strain each).
    pub fn pool(&mut self, other: Self) -> Result<(), RunError> {
        if let Some(d) = self.state_point.first_difference(&other.state_point) {
            return Err(RunError::Failed(format!("another state point: {d}")));
        }
        let (lo, hi) = frame_range(&self.line_blocks);
        let (lo_other, hi_other) = frame_range(&other.line_blocks);
        let (lo_all, hi_all) = (lo.min(lo_other), hi.max(hi_other));
        if hi_all as f64 > MAX_BLOCK_SPREAD * lo_all as f64 {
            return Err(RunError::Failed(format!(
                "blocks of {lo_other}..{hi_other} frames beside blocks of {lo}..{hi}: \
                 the jackknife weighs every block alike, so pool runs with equal block lengths"
            )));
        }
        if self.window_blocks.is_empty() || other.window_blocks.is_empty() {
            self.window_blocks.clear();
        } else {
            self.window_blocks.extend(other.window_blocks);
        }
        self.line_blocks.extend(other.line_blocks);
        self.sources.extend(other.sources);
        Ok(())
    }

    /// Frames in all the blocks.
    pub fn frames(&self) -> u64 {
        self.line_blocks.iter().map(|b| b.frames()).sum()
    }

    /// Strain sampled by the blocks: frames times the strain between two
    /// frames, which is `corr_every` in whole steps
    /// ([`jam_integrate::steps_for_interval`], as the run's
    /// [`Schedule`] takes it). Where `corr_every` is not a whole number of
    /// steps the two differ: at rate 3e-4 and dt = 0.2 a frame every 0.01
    /// is every 167 steps, 0.01002 strain, so 3992 frames are 40.0 units,
    /// not 39.92.
    pub fn strain_sampled(&self) -> f64 {
        let sp = &self.state_point;
        let steps = jam_integrate::steps_for_interval(sp.corr_every, sp.rate, sp.dt);
        self.frames() as f64 * steps as f64 * jam_integrate::strain_per_step(sp.rate, sp.dt)
    }

    /// The pooled line correlations of all the blocks (corr.csv's table).
    pub fn line_table(&self) -> Result<LineCorrelations, RunError> {
        pooled(
            &self.line_blocks,
            "the pooled blocks",
            LineAccumulator::merge,
        )?
        .result()
        .map_err(failed)
    }

    /// The pooled window correlations of all the blocks (windows.csv's
    /// table); an error when some pooled run had no window blocks.
    pub fn window_table(&self) -> Result<WindowCorrelations, RunError> {
        if self.window_blocks.is_empty() {
            return Err(RunError::Failed(
                "some pooled run has no window blocks".to_string(),
            ));
        }
        pooled(
            &self.window_blocks,
            "the pooled blocks",
            WindowAccumulator::merge,
        )?
        .result()
        .map_err(failed)
    }

    /// The fit of the pooled `g(x)` with `protocol`, errors from the
    /// jackknife over all the blocks ([`fit_with_jackknife_using`]).
    pub fn fit(&self, protocol: &Protocol) -> Result<RunFit, RunError> {
        Ok(fit_with_jackknife_using(
            &self.line_table()?,
            &self.line_blocks,
            self.length,
            protocol,
        ))
    }
}

/// The blocks files of a pool directory that [`BlockSet::load`] pools
/// (`blocks-` … `.json`, one per run), in the order of their names:
/// docs/pool_runs.sh numbers them in the order the runs were given.
pub const POOL_FILES: &str = "blocks-*.json";

/// The [`POOL_FILES`] of directory `dir`, sorted by name.
fn pool_files(dir: &Path) -> Result<Vec<std::path::PathBuf>, RunError> {
    let entries =
        std::fs::read_dir(dir).map_err(|e| RunError::Failed(format!("{}: {e}", dir.display())))?;
    let mut files = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|e| RunError::Failed(format!("{}: {e}", dir.display())))?
            .path();
        let file = path.file_name().and_then(|f| f.to_str()).unwrap_or("");
        if file.starts_with("blocks-") && file.ends_with(".json") && path.is_file() {
            files.push(path);
        }
    }
    files.sort();
    Ok(files)
}

/// The smallest and largest frame count of `blocks` (`(0, 0)` for none).
fn frame_range(blocks: &[LineAccumulator]) -> (u64, u64) {
    let frames = blocks.iter().map(|b| b.frames());
    (frames.clone().min().unwrap_or(0), frames.max().unwrap_or(0))
}

fn failed(e: jam_corr::CorrError) -> RunError {
    RunError::Failed(e.to_string())
}
