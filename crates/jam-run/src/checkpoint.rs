//! Checkpoints: everything needed to continue a run bit for bit, written
//! atomically (`checkpoint.json`, and `checkpoint.xyz` for other tools).

use std::path::Path;

use glam::DVec2;
use jam_core::{BuildState, Particles, Species, XyzFrame, write_frame};
use jam_corr::{LineAccumulator, WindowAccumulator};
use jam_integrate::{RestartState, ShearDriver};
use serde::{Deserialize, Serialize};

use crate::RunError;
use crate::config::RunConfig;
use crate::files::{read_json, write_atomic};
use crate::sampling::{Accumulated, ObservableSeries, SampleRow};

/// Everything needed to continue a run bit for bit.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Checkpoint {
    /// Format version.
    pub version: u32,
    /// The run's parameters.
    pub config: RunConfig,
    /// Steps taken.
    pub step: u64,
    /// Box side.
    pub length: f64,
    /// Strain at step 0.
    pub strain_origin: f64,
    /// Time at step 0.
    pub time_origin: f64,
    /// Last step's largest displacement (neighbour-list look-ahead).
    pub last_displacement: f64,
    /// Particle ids, in id order.
    pub id: Vec<u32>,
    /// Species (0 small, 1 big).
    pub species: Vec<u8>,
    /// Diameters.
    pub diameter: Vec<f64>,
    /// Wrapped x.
    pub x: Vec<f64>,
    /// Wrapped y.
    pub y: Vec<f64>,
    /// Samples so far.
    pub samples: Vec<SampleRow>,
    /// Line-correlation accumulators per jackknife block.
    pub line_blocks: Vec<LineAccumulator>,
    /// Window accumulators per jackknife block.
    pub window_blocks: Vec<WindowAccumulator>,
    /// Line-correlation frames so far.
    pub corr_frames: u64,
    /// Window frames so far (absent in checkpoints written before
    /// `window_every` existed, where it equals `corr_frames`).
    #[serde(default)]
    pub window_frames: Option<u64>,
    /// Correlation frames left out because two centres shared a grid box.
    #[serde(default)]
    pub corr_skipped: u64,
    /// Bytes of `frames.xyz` written so far.
    pub frames_bytes: u64,
    /// Wall seconds spent so far.
    pub elapsed_seconds: f64,
    /// The pair law's type ([`std::any::type_name`]); absent in runs made
    /// before laws other than the harmonic one could be run, which are
    /// harmonic.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pair_law: Option<String>,
    /// The series of registered [`Observable`](crate::Observable)s, one
    /// value per sample (absent when none was registered).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub observables: Vec<ObservableSeries>,
    /// The neighbour build and the unwrapped positions, for a restart with
    /// the uninterrupted run's bits from any step (absent in checkpoints of
    /// older versions, which then resume from `x`, `y` with a fresh build).
    #[serde(default)]
    pub restart: Option<RestartCheckpoint>,
}

/// [`RestartState`] in a checkpoint: every array indexed by particle id.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RestartCheckpoint {
    /// Strain at the last neighbour build.
    pub build_strain: f64,
    /// Skin of that build.
    pub build_skin: f64,
    /// x at that build (wrapped).
    pub build_x: Vec<f64>,
    /// y at that build (wrapped).
    pub build_y: Vec<f64>,
    /// Current x, unwrapped since that build.
    pub x: Vec<f64>,
    /// Current y, unwrapped since that build.
    pub y: Vec<f64>,
}

impl RestartCheckpoint {
    fn from_state(r: RestartState) -> Self {
        let split = |v: &[DVec2]| -> (Vec<f64>, Vec<f64>) {
            (
                v.iter().map(|p| p.x).collect(),
                v.iter().map(|p| p.y).collect(),
            )
        };
        let (build_x, build_y) = split(&r.build.positions);
        let (x, y) = split(&r.positions);
        Self {
            build_strain: r.build.strain,
            build_skin: r.build.skin,
            build_x,
            build_y,
            x,
            y,
        }
    }

    /// The driver's restart state.
    pub fn state(&self) -> RestartState {
        let join = |x: &[f64], y: &[f64]| -> Vec<DVec2> {
            x.iter().zip(y).map(|(&x, &y)| DVec2::new(x, y)).collect()
        };
        RestartState {
            build: BuildState {
                positions: join(&self.build_x, &self.build_y),
                strain: self.build_strain,
                skin: self.build_skin,
            },
            positions: join(&self.x, &self.y),
        }
    }
}

/// The checkpoint format this jam writes and reads.
pub const CHECKPOINT_VERSION: u32 = 1;

impl Checkpoint {
    /// The particles, in id order.
    pub fn particles(&self) -> Particles {
        Particles {
            pos: self
                .x
                .iter()
                .zip(&self.y)
                .map(|(&x, &y)| DVec2::new(x, y))
                .collect(),
            diameter: self.diameter.clone(),
            species: self
                .species
                .iter()
                .map(|&s| if s == 0 { Species::Small } else { Species::Big })
                .collect(),
            id: self.id.clone(),
        }
    }
}

impl Checkpoint {
    /// The checkpoint of `driver` with what `acc` holds.
    pub(crate) fn of(
        config: &RunConfig,
        pair_law: &str,
        driver: &ShearDriver,
        acc: &Accumulated,
        elapsed_seconds: f64,
    ) -> Self {
        let snap = driver.snapshot();
        Checkpoint {
            version: CHECKPOINT_VERSION,
            config: config.clone(),
            step: driver.step,
            length: driver.length,
            strain_origin: driver.strain_origin,
            time_origin: driver.time_origin,
            last_displacement: driver.last_displacement(),
            id: snap.id.clone(),
            species: snap.species.iter().map(|&s| s as u8).collect(),
            diameter: snap.diameter.clone(),
            x: snap.pos.iter().map(|p| p.x).collect(),
            y: snap.pos.iter().map(|p| p.y).collect(),
            samples: acc.samples.clone(),
            line_blocks: acc.line_blocks.clone(),
            window_blocks: acc.window_blocks.clone(),
            corr_frames: acc.corr_frames,
            window_frames: Some(acc.window_frames),
            corr_skipped: acc.corr_skipped,
            frames_bytes: acc.frames_bytes,
            elapsed_seconds,
            pair_law: Some(pair_law.to_string()),
            observables: acc.observables.clone(),
            restart: driver.restart_state().map(RestartCheckpoint::from_state),
        }
    }

    /// Write `checkpoint.json` and `checkpoint.xyz` in `dir`, each atomically.
    ///
    /// # Errors
    /// A file that cannot be written, in one line.
    pub fn save(&self, dir: &Path, shear_rate: f64, time: f64, strain: f64) -> Result<(), String> {
        let value = serde_json::to_value(self).map_err(|e| e.to_string())?;
        write_atomic(&dir.join("checkpoint.json"), |w| {
            serde_json::to_writer(&mut *w, &value).map_err(std::io::Error::other)
        })?;
        let mut frame = XyzFrame::new(self.particles(), self.length, strain);
        frame.shear_rate = shear_rate;
        frame.time = time;
        frame.step = self.step;
        frame.phi = frame.particles.packing_fraction(self.length);
        write_atomic(&dir.join("checkpoint.xyz"), |mut w| {
            write_frame(&mut w, &frame).map_err(std::io::Error::other)
        })
    }

    /// Read `path`, refusing another format version in one line.
    ///
    /// # Errors
    /// [`RunError::Failed`] for a file that cannot be read or parsed, or
    /// one of another version.
    pub fn load(path: &Path) -> Result<Self, RunError> {
        let ck: Checkpoint = read_json(path)?;
        if ck.version != CHECKPOINT_VERSION {
            return Err(RunError::Failed(format!(
                "{} was written by an incompatible jam (checkpoint version {}, this jam reads {CHECKPOINT_VERSION})",
                path.display(),
                ck.version
            )));
        }
        Ok(ck)
    }

    /// What the run had accumulated.
    pub(crate) fn accumulated(&self) -> Accumulated {
        Accumulated {
            samples: self.samples.clone(),
            line_blocks: self.line_blocks.clone(),
            window_blocks: self.window_blocks.clone(),
            corr_frames: self.corr_frames,
            window_frames: self.window_frames.unwrap_or(self.corr_frames),
            corr_skipped: self.corr_skipped,
            frames_bytes: self.frames_bytes,
            observables: self.observables.clone(),
        }
    }
}
