//! Every parameter of a run: [`RunConfig`], saved in `run.json` and in
//! every checkpoint, so that a resume continues with the same physics.

use jam_integrate::stepper_by_name;
use serde::{Deserialize, Serialize};

/// Every parameter of a run (saved in `run.json` and in checkpoints).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct RunConfig {
    /// Number of particles.
    pub n: usize,
    /// Packing fraction.
    pub phi: f64,
    /// Diameter ratio.
    pub ratio: f64,
    /// Shear rate.
    pub rate: f64,
    /// Time step.
    pub dt: f64,
    /// The stepper, one of [`jam_integrate::STEPPER_NAMES`].
    pub integrator: String,
    /// Seed of the random start.
    pub seed: u64,
    /// Transient (strain units; time units at zero rate).
    pub transient: f64,
    /// Total strain of the run, transient included.
    pub strain: f64,
    /// Strain between samples of the statics.
    pub sample_every: f64,
    /// Strain between line-correlation frames (`g_x`, `g_y`, `g`).
    pub corr_every: f64,
    /// Strain between window frames (`C_rot`, `C_div`); `None` (the runs
    /// of jam before this setting existed): at every line-correlation frame.
    /// A window frame costs ~85 Heun steps at N = 4096 against ~3 for a
    /// line frame (docs/analysis.md, "Correlation frames: how often").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window_every: Option<f64>,
    /// Strain between written frames (0: none).
    pub frames_every: f64,
    /// Strain between checkpoints.
    pub checkpoint_every: f64,
    /// Largest grid box side `h_max` of the line correlations.
    pub grid_h: f64,
    /// Window centres per side `m`.
    pub centres: usize,
    /// Neighbour-list skin.
    pub skin: f64,
    /// Starting configuration (extended XYZ, last frame), if any.
    pub from: Option<String>,
}

/// Default strain between window frames: a window frame costs ~85 Heun
/// steps at N = 4096, 17 % of a run at 1e-3 at this interval (docs/analysis.md,
/// "Correlation frames: how often").
pub const DEFAULT_WINDOW_EVERY: f64 = 0.1;

impl Default for RunConfig {
    /// The main job's run: N = 4096 at phi_J = 0.8433 and gammadot = 1e-3,
    /// Heun at dt = 0.2, 1 strain unit of transient, sampling to strain 10,
    /// intervals as docs/analysis.md ("Correlation frames: how often").
    fn default() -> Self {
        Self {
            n: 4096,
            phi: 0.8433,
            ratio: 1.4,
            rate: 1e-3,
            dt: 0.2,
            integrator: "heun".into(),
            seed: 1,
            transient: 1.0,
            strain: 10.0,
            sample_every: 0.01,
            corr_every: 0.01,
            window_every: Some(DEFAULT_WINDOW_EVERY),
            frames_every: 0.0,
            checkpoint_every: 0.5,
            grid_h: 0.5,
            centres: 16,
            skin: 0.3,
            from: None,
        }
    }
}

impl RunConfig {
    /// Check every value, naming the first bad one (as the `jam` flag).
    ///
    /// # Errors
    /// One line that names the setting and the accepted values.
    pub fn validate(&self) -> Result<(), String> {
        let pos = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("--{name} must be a finite number > 0, got {v}"))
            }
        };
        let non_neg = |name: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(format!("--{name} must be a finite number >= 0, got {v}"))
            }
        };
        if self.n < 2 {
            return Err(format!("--n must be at least 2, got {}", self.n));
        }
        pos("phi", self.phi)?;
        pos("ratio", self.ratio)?;
        if !self.rate.is_finite() {
            return Err(format!("--rate must be finite, got {}", self.rate));
        }
        pos("dt", self.dt)?;
        if stepper_by_name(&self.integrator).is_none() {
            return Err(format!(
                "--integrator must be one of {}, got {}",
                jam_integrate::STEPPER_NAMES.join(", "),
                self.integrator
            ));
        }
        non_neg("transient", self.transient)?;
        pos("strain", self.strain)?;
        if self.transient >= self.strain {
            return Err(format!(
                "--transient ({}) must be below --strain ({}), the total strain",
                self.transient, self.strain
            ));
        }
        pos("sample-every", self.sample_every)?;
        pos("corr-every", self.corr_every)?;
        if let Some(w) = self.window_every {
            pos("window-every", w)?;
        }
        non_neg("frames-every", self.frames_every)?;
        pos("checkpoint-every", self.checkpoint_every)?;
        pos("grid-h", self.grid_h)?;
        if self.centres == 0 {
            return Err("--centres must be at least 1".into());
        }
        non_neg("skin", self.skin)?;
        Ok(())
    }

    /// The neighbour-list skin must leave the cell search local: a skin
    /// beyond `L/4` makes every cell a neighbour of every other and the
    /// search quadratic (`--skin 1e9` once ran 447 steps in 30 s). Checked
    /// as soon as `L` is known, before any step.
    pub fn check_skin(&self, length: f64) -> Result<(), String> {
        if self.skin > 0.25 * length {
            return Err(format!(
                "--skin {} is beyond L/4 = {} for this box (N = {}, L = {length}): the neighbour search would cover the whole box; use a skin of order 0.1-1",
                self.skin,
                0.25 * length,
                self.n
            ));
        }
        Ok(())
    }
}
