//! The strain schedule of a run in steps: the one place where a run's
//! strains (the transient, the total, every sampling, correlation, frame
//! and checkpoint interval) become step counts, by
//! [`jam_integrate::steps_for_interval`] (docs/model.md, "Integrators":
//! strain `gamma = gamma_0 + rate * dt * step`, from the integer count).

use crate::RunError;
use crate::config::RunConfig;

/// Jackknife blocks per kind of correlation frame (fewer when the run has
/// fewer frames).
pub const JACKKNIFE_BLOCKS: u64 = 10;

/// A run's intervals in steps. Everything is due at multiples of its
/// interval, counted from the run's step 0; samples and correlation frames
/// only after the transient.
///
/// ```
/// use jam_run::{RunConfig, Schedule};
/// // 1e-3 at dt = 0.2: 5000 steps per strain unit.
/// let config = RunConfig { rate: 1e-3, transient: 1.0, strain: 3.0, ..RunConfig::default() };
/// let s = Schedule::new(&config)?;
/// assert_eq!((s.total, s.transient, s.sample), (15_000, 5_000, 50));
/// assert!(!s.due(5_000).sample && s.due(5_050).sample);
/// assert_eq!(s.corr_frames, 200); // every 0.01 strain over the 2 sampled units
/// # Ok::<(), jam_run::RunError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Schedule {
    /// Steps of the whole run (transient included).
    pub total: u64,
    /// Steps of the transient.
    pub transient: u64,
    /// Steps between samples of the statics (and of registered observables).
    pub sample: u64,
    /// Steps between line-correlation frames.
    pub corr: u64,
    /// Steps between window frames.
    pub window: u64,
    /// Steps between written frames (0: none).
    pub frames: u64,
    /// Steps between checkpoints.
    pub checkpoint: u64,
    /// Line-correlation frames the run will take.
    pub corr_frames: u64,
    /// Window frames the run will take.
    pub window_frames: u64,
}

/// What is due after one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Due {
    /// A sample of the statics and observables.
    pub sample: bool,
    /// A line-correlation frame.
    pub corr: bool,
    /// A window frame.
    pub window: bool,
    /// A frame written to `frames.xyz`.
    pub frame: bool,
    /// A checkpoint (also at the last step).
    pub checkpoint: bool,
}

impl Due {
    /// Whether the step needs an observation (a force evaluation with sums).
    pub fn observes(&self) -> bool {
        self.sample || self.corr || self.window || self.frame
    }
}

impl Schedule {
    /// The schedule of `config`.
    ///
    /// # Errors
    /// [`RunError::Failed`] when no line-correlation or no window frame
    /// falls after the transient.
    pub fn new(config: &RunConfig) -> Result<Self, RunError> {
        let steps = |interval: f64| -> u64 {
            jam_integrate::steps_for_interval(interval, config.rate, config.dt)
        };
        let window_every = config.window_every.unwrap_or(config.corr_every);
        let (total, transient) = (steps(config.strain), steps(config.transient));
        let (corr, window) = (steps(config.corr_every), steps(window_every));
        let after = |k: u64| (total / k).saturating_sub(transient / k);
        let s = Self {
            total,
            transient,
            sample: steps(config.sample_every),
            corr,
            window,
            frames: steps(config.frames_every),
            checkpoint: steps(config.checkpoint_every),
            corr_frames: after(corr),
            window_frames: after(window),
        };
        if s.corr_frames == 0 {
            return Err(RunError::Failed(format!(
                "no correlation frame falls after the transient: lower --corr-every ({}) or raise --strain",
                config.corr_every
            )));
        }
        if s.window_frames == 0 {
            return Err(RunError::Failed(format!(
                "no window frame falls after the transient: lower --window-every ({window_every}) or raise --strain"
            )));
        }
        Ok(s)
    }

    /// What is due after step `step`.
    pub fn due(&self, step: u64) -> Due {
        let after = step > self.transient;
        Due {
            sample: after && step.is_multiple_of(self.sample),
            corr: after && step.is_multiple_of(self.corr),
            window: after && step.is_multiple_of(self.window),
            frame: self.frames != 0 && step.is_multiple_of(self.frames),
            checkpoint: step.is_multiple_of(self.checkpoint) || step == self.total,
        }
    }

    /// Jackknife blocks of line-correlation and of window frames (fixed for
    /// the whole run).
    pub fn jackknife_blocks(&self) -> (usize, usize) {
        (
            self.corr_frames.min(JACKKNIFE_BLOCKS) as usize,
            self.window_frames.min(JACKKNIFE_BLOCKS) as usize,
        )
    }
}

/// The jackknife block of the frame that follows `done` frames of `total`
/// in `blocks` blocks: frames split in order into equal runs.
pub fn block_of(done: u64, total: u64, blocks: usize) -> usize {
    let nb = blocks as u64;
    ((done * nb) / total.max(1)).min(nb.saturating_sub(1)) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The due flags against a direct count over every step of a short
    /// run, and the frame counts against that count.
    #[test]
    fn due_steps_agree_with_a_direct_count() {
        let config = RunConfig {
            rate: 1e-2,
            transient: 0.3,
            strain: 1.0,
            sample_every: 0.02,
            corr_every: 0.05,
            window_every: Some(0.1),
            frames_every: 0.25,
            checkpoint_every: 0.2,
            ..RunConfig::default()
        };
        let s = Schedule::new(&config).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!((s.total, s.transient), (500, 150));
        let (mut corr, mut window, mut frames, mut ck) = (0, 0, 0, 0);
        for step in 1..=s.total {
            let d = s.due(step);
            let gamma = config.rate * config.dt * step as f64;
            // Each flag on the steps a strain count gives (to round-off).
            let on = |every: f64| ((gamma / every).round() - gamma / every).abs() < 1e-9;
            assert_eq!(d.corr, gamma > 0.3 + 1e-12 && on(0.05), "step {step}");
            corr += u64::from(d.corr);
            window += u64::from(d.window);
            frames += u64::from(d.frame);
            ck += u64::from(d.checkpoint);
        }
        assert_eq!(
            (corr, window, frames, ck),
            (s.corr_frames, s.window_frames, 4, 5)
        );
        assert_eq!((corr, window), (14, 7));
        assert_eq!(s.jackknife_blocks(), (10, 7));
    }

    /// Any one measurement due needs an observation; a checkpoint alone
    /// does not (it needs no force evaluation with sums).
    #[test]
    fn each_measurement_alone_needs_an_observation() {
        let none = Due::default();
        assert!(!none.observes());
        assert!(
            !Due {
                checkpoint: true,
                ..none
            }
            .observes()
        );
        for due in [
            Due {
                sample: true,
                ..none
            },
            Due { corr: true, ..none },
            Due {
                window: true,
                ..none
            },
            Due {
                frame: true,
                ..none
            },
        ] {
            assert!(due.observes(), "{due:?}");
        }
    }

    #[test]
    fn frames_fill_the_blocks_in_order() {
        let blocks: Vec<usize> = (0..7).map(|k| block_of(k, 7, 3)).collect();
        assert_eq!(blocks, [0, 0, 0, 1, 1, 2, 2]);
        assert_eq!(block_of(0, 1, 1), 0);
    }

    #[test]
    fn a_run_without_frames_after_its_transient_is_refused() {
        let config = RunConfig {
            // The only multiple of 0.6 below strain 1 lies in the transient.
            transient: 0.99,
            strain: 1.0,
            corr_every: 0.6,
            ..RunConfig::default()
        };
        let err = Schedule::new(&config).err().map(|e| e.to_string());
        assert!(err.is_some_and(|e| e.contains("--corr-every")));
    }
}
