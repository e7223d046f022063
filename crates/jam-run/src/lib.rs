//! The run as a library: what makes a sheared simulation a measurement.
//!
//! A [`RunConfig`] names the physics and the measurement intervals, and a
//! [`Schedule`] turns them into steps (the one place that converts). A
//! [`Run`] runs it in a directory with any pair law and any registered
//! [`Observable`]s, writing the time series, checkpoints (bit-exact resume
//! from any of them), the pooled correlation tables, the fit of `g(x)` with
//! jackknife and start-shift errors, and the typed [`Summary`] it returns
//! (also `summary.json`); [`sweep()`] chains runs from the largest rate to
//! the smallest with power-law fits. The files and their keys are described
//! in `docs/cli.md`, the fit protocol in `docs/analysis.md`.
//!
//! A library run installs no signal handler and draws no progress bar:
//! [`RunOptions::stop`] and [`RunOptions::progress`] hand both to the caller.
//!
//! ```no_run
//! use jam_run::{Run, RunConfig};
//! let config = RunConfig { strain: 2.0, transient: 0.5, ..RunConfig::default() };
//! let summary = Run::new(config, "runs/lib").start_or_resume()?;
//! println!("p = {:?} +- {:?}", summary.p.mean, summary.p.error);
//! println!("xi = {:?} ({:?})", summary.fit.xi, summary.fit.model);
//! # Ok::<(), jam_run::RunError>(())
//! ```

pub mod analysis;
pub mod blocks;
/// Campaigns: state points, chains of rates and replicas from one TOML
/// file, run as the tasks of a Slurm job array, then merged and tabulated.
pub mod campaign;
pub mod checkpoint;
pub mod config;
pub mod files;
pub mod fitting;
mod hooks;
pub mod merge;
pub mod plots;
pub mod run;
pub mod sampling;
pub mod schedule;
pub mod summary;
pub mod sweep;

pub use checkpoint::{CHECKPOINT_VERSION, Checkpoint, RestartCheckpoint};
pub use config::{DEFAULT_WINDOW_EVERY, RunConfig};
pub use fitting::{FitModel, FitSummary, JackknifeRejection};
pub use merge::{MergedMeasured, MergedSummary, Replica, StatePoint};
pub use run::{Progress, ProgressFn, Run, RunOptions, resume, start};
pub use sampling::{Observable, ObservableSeries, SampleRow};
pub use schedule::{Due, Schedule};
pub use summary::{Measured, Summary, Transport};
pub use sweep::sweep;

/// Why a run, a resume or a sweep did not finish.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The run stopped on request ([`RunOptions::stop`] or
    /// [`RunOptions::stop_after`]) after writing a checkpoint: continue it
    /// with [`Run::resume`] on the same directory.
    #[error(
        "stopped at step {step} of {total} (strain {strain:.6}); checkpoint written: continue with `jam run --resume {dir}`"
    )]
    Stopped {
        /// Steps taken.
        step: u64,
        /// Steps of the whole run.
        total: u64,
        /// Strain reached.
        strain: f64,
        /// The run directory.
        dir: String,
    },
    /// Anything else, in one line that names what went wrong (a bad
    /// parameter, a file that cannot be read or written, a failed step).
    #[error("{0}")]
    Failed(String),
}

impl From<String> for RunError {
    fn from(message: String) -> Self {
        RunError::Failed(message)
    }
}
