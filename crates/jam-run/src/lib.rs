//! The run as a library: what makes a sheared simulation a measurement.
//!
//! A [`RunConfig`] names the physics and the measurement intervals; [`start`]
//! runs it in a directory, writing the time series, checkpoints (bit-exact
//! resume from any of them with [`resume`]), the pooled correlation tables,
//! the fit of `g(x)` with jackknife and start-shift errors, and
//! `summary.json`; [`sweep()`] chains runs from the largest rate to the
//! smallest with power-law fits. The files and their keys are described in
//! `docs/cli.md`, the fit protocol in `docs/analysis.md`.
//!
//! ```no_run
//! use jam_run::{RunConfig, RunOptions};
//! let config = RunConfig { strain: 2.0, transient: 0.5, ..RunConfig::default() };
//! let opts = RunOptions { out: "runs/lib".into(), quiet: true, ..RunOptions::default() };
//! let summary = jam_run::start(config, &opts)?;
//! println!("xi = {}", summary["fit"]["xi"]);
//! # Ok::<(), jam_run::RunError>(())
//! ```

pub mod files;
pub mod fitting;
pub mod plots;
pub mod run;
pub mod sweep;

pub use run::{Checkpoint, RunConfig, RunOptions, SampleRow, resume, start};
pub use sweep::sweep;

/// Why a run, a resume or a sweep did not finish.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The run stopped on request (SIGINT, SIGTERM or
    /// [`RunOptions::stop_after`]) after writing a checkpoint: continue it
    /// with [`resume`] on the same directory.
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
