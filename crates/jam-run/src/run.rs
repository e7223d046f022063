//! `jam run`: one sheared run with sampling, correlations, fits, checkpoints.

use std::fs::{self, OpenOptions};
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use glam::DVec2;
use jam_core::{
    Bidisperse, BuildState, Harmonic, LeesEdwardsBox, Particles, Species, VerletList, XyzFrame,
    read_frames, write_frame,
};
use jam_corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator,
    WindowSpec,
};
use jam_integrate::{
    Frame, Observer, ObserverError, RestartState, ShearDriver, ShearParams, relax_overlaps,
    stepper_by_name,
};
use jam_observables::{STATICS_REQUEST, Statics, block_average, transport_coefficient};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::RunError;
use crate::files::{DirLock, read_json, write_atomic, write_json};
use crate::{fitting, plots};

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
    /// Check every value, naming the first bad one.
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

    /// Steps for an interval (at least 1 when the interval is positive, 0
    /// for none): [`jam_integrate::steps_for_interval`].
    fn steps(&self, interval: f64) -> u64 {
        jam_integrate::steps_for_interval(interval, self.rate, self.dt)
    }
}

/// Options that are not part of the physics.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Hide the progress bar.
    pub quiet: bool,
    /// Stop (with a checkpoint, as on SIGTERM) after this many steps: for tests.
    pub stop_after: Option<u64>,
}

/// One sampled row of the time series.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct SampleRow {
    /// Step since the run's origin.
    pub step: u64,
    /// Strain.
    pub strain: f64,
    /// Time.
    pub time: f64,
    /// Energy per particle.
    pub energy: f64,
    /// Pressure.
    pub pressure: f64,
    /// `P_xx`.
    pub p_xx: f64,
    /// `P_yy`.
    pub p_yy: f64,
    /// `P_xy`.
    pub p_xy: f64,
    /// Shear stress.
    pub sigma: f64,
    /// Contact number.
    pub z: f64,
    /// Rattler-free contact number.
    pub z_nr: f64,
    /// Rattlers.
    pub rattlers: usize,
}

impl SampleRow {
    fn new(step: u64, strain: f64, time: f64, s: &Statics) -> Self {
        Self {
            step,
            strain,
            time,
            energy: s.energy,
            pressure: s.pressure,
            p_xx: s.pressure_tensor[0][0],
            p_yy: s.pressure_tensor[1][1],
            p_xy: s.pressure_tensor[0][1],
            sigma: s.shear_stress,
            z: s.z,
            z_nr: s.z_nr,
            rattlers: s.rattlers,
        }
    }

    /// CSV header of [`csv`](Self::csv).
    pub const HEADER: &'static str = "step,strain,time,E,p,P_xx,P_yy,P_xy,sigma,z,z_nr,rattlers";

    /// One CSV line.
    pub fn csv(&self) -> String {
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{}",
            self.step,
            self.strain,
            self.time,
            self.energy,
            self.pressure,
            self.p_xx,
            self.p_yy,
            self.p_xy,
            self.sigma,
            self.z,
            self.z_nr,
            self.rattlers
        )
    }
}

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

    fn state(&self) -> RestartState {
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

const CHECKPOINT_VERSION: u32 = 1;

impl Checkpoint {
    fn particles(&self) -> Particles {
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

/// Accumulates what the observers see; saved in checkpoints.
struct Accumulated {
    samples: Vec<SampleRow>,
    line_blocks: Vec<LineAccumulator>,
    window_blocks: Vec<WindowAccumulator>,
    corr_frames: u64,
    window_frames: u64,
    corr_skipped: u64,
    frames_bytes: u64,
}

/// The observer of one observation step: which measurements are due.
struct Due<'a> {
    sample: bool,
    corr: bool,
    window: bool,
    frame: bool,
    n_corr_total: u64,
    n_window_total: u64,
    acc: &'a mut Accumulated,
    line: &'a mut LineCorrelator,
    windows: &'a mut WindowCorrelator,
    timeseries: &'a mut fs::File,
    frames: &'a Path,
    phi: f64,
}

impl Observer for Due<'_> {
    fn request(&self) -> jam_core::Request {
        STATICS_REQUEST
    }

    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        if self.sample {
            let s = Statics::from_sums(f.sums, f.particles.len(), f.bx.area())?;
            let row = SampleRow::new(f.step, f.strain, f.time, &s);
            writeln!(self.timeseries, "{}", row.csv())?;
            self.timeseries.flush()?;
            self.acc.samples.push(row);
        }
        if self.corr || self.window {
            let dv: Vec<DVec2> = f.forces.iter().map(|&x| x / f.k_d).collect();
            // Jackknife block of this frame: frames split in order into
            // equal runs, for each kind of frame by its own count.
            let block = |done: u64, total: u64, nb: usize| -> usize {
                let nb = nb as u64;
                ((done * nb) / total.max(1)).min(nb - 1) as usize
            };
            let mut window = self.window;
            if self.corr {
                let b = block(
                    self.acc.corr_frames,
                    self.n_corr_total,
                    self.acc.line_blocks.len(),
                );
                // Two centres in one grid box (a strong overlap) cannot be binned
                // on the run's grid: that frame is left out of both correlations
                // and counted, not silently dropped and not fatal to a long run.
                match self
                    .line
                    .add_frame(&mut self.acc.line_blocks[b], f.positions, &dv, &f.bx)
                {
                    Ok(()) => self.acc.corr_frames += 1,
                    Err(jam_corr::CorrError::Collision { .. }) => {
                        self.acc.corr_skipped += 1;
                        window = false;
                    }
                    Err(e) => return Err(e.into()),
                }
            }
            if window {
                let b = block(
                    self.acc.window_frames,
                    self.n_window_total,
                    self.acc.window_blocks.len(),
                );
                self.windows
                    .add_frame(&mut self.acc.window_blocks[b], f.positions, &dv, &f.bx)?;
                self.acc.window_frames += 1;
            }
        }
        if self.frame {
            let order = f.particles.index_of_ids();
            let particles = Particles {
                pos: order.iter().map(|&k| f.positions[k]).collect(),
                diameter: order.iter().map(|&k| f.particles.diameter[k]).collect(),
                species: order.iter().map(|&k| f.particles.species[k]).collect(),
                id: order.iter().map(|&k| f.particles.id[k]).collect(),
            };
            let velocity = order.iter().map(|&k| f.velocity(k)).collect();
            let mut frame = XyzFrame::new(particles, f.bx.length, f.strain);
            frame.shear_rate = f.shear_rate;
            frame.time = f.time;
            frame.step = f.step;
            frame.phi = self.phi;
            frame.velocity = Some(velocity);
            let mut buf = Vec::new();
            write_frame(&mut buf, &frame)?;
            let mut file = OpenOptions::new()
                .append(true)
                .create(true)
                .open(self.frames)?;
            file.write_all(&buf)?;
            file.flush()?;
            self.acc.frames_bytes += buf.len() as u64;
        }
        Ok(())
    }
}

/// Start a new run in `opts.out` (which must not hold another run).
///
/// # Errors
/// [`RunError::Stopped`] when stopped by a signal or `stop_after` (a
/// checkpoint is written), else [`RunError::Failed`] with the reason.
pub fn start(config: RunConfig, opts: &RunOptions) -> Result<Value, RunError> {
    config.validate()?;
    let dir = &opts.out;
    if dir.join("run.json").exists() || dir.join("checkpoint.json").exists() {
        return Err(RunError::Failed(format!(
            "{} holds another run (run.json); use `jam run --resume {}` or another --out",
            dir.display(),
            dir.display()
        )));
    }
    fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let lock = DirLock::acquire(dir)?;
    begin(config, opts, lock)
}

/// A fresh run in a locked directory (also a resume of a run killed before
/// its first checkpoint: the same parameters give the same bits).
fn begin(config: RunConfig, opts: &RunOptions, _lock: DirLock) -> Result<Value, RunError> {
    let dir = &opts.out;
    let _ = fs::remove_file(dir.join("frames.xyz"));
    let (particles, bx) = initial_configuration(&config)?;
    let n_blocks = 1;
    let acc = Accumulated {
        samples: Vec::new(),
        line_blocks: vec![LineAccumulator::new(); n_blocks],
        window_blocks: vec![WindowAccumulator::new(); n_blocks],
        corr_frames: 0,
        window_frames: 0,
        corr_skipped: 0,
        frames_bytes: 0,
    };
    let driver = make_driver(&config, particles, bx)?;
    write_json(&dir.join("run.json"), &run_json(&config, bx.length, None))?;
    execute(config, driver, acc, 0.0, opts)
}

/// Continue the run in `opts.out` from its checkpoint.
///
/// # Errors
/// As [`start`]; also when the directory holds no run, or a checkpoint of
/// another format version.
pub fn resume(opts: &RunOptions) -> Result<Value, RunError> {
    let dir = &opts.out;
    let path = dir.join("checkpoint.json");
    if !path.exists() {
        // Killed before the first checkpoint: start over with the saved parameters.
        let run = dir.join("run.json");
        if run.exists() {
            let lock = DirLock::acquire(dir)?;
            let saved: Value = read_json(&run)?;
            let config: RunConfig = serde_json::from_value(saved["config"].clone())
                .map_err(|e| format!("{} is not a valid jam run.json: {e}", run.display()))?;
            config.validate()?;
            return begin(config, opts, lock);
        }
        return Err(RunError::Failed(format!(
            "{} has no checkpoint.json to resume from",
            dir.display()
        )));
    }
    let _lock = DirLock::acquire(dir)?;
    let ck: Checkpoint = read_json(&path)?;
    if ck.version != CHECKPOINT_VERSION {
        return Err(RunError::Failed(format!(
            "{} was written by an incompatible jam (checkpoint version {})",
            path.display(),
            ck.version
        )));
    }
    let config = ck.config.clone();
    config.validate()?;
    let particles = ck.particles();
    let bx = LeesEdwardsBox::new(ck.length, ck.strain_origin);
    let mut driver = make_driver(&config, particles, bx)?;
    driver.step = ck.step;
    driver.time_origin = ck.time_origin;
    driver.set_last_displacement(ck.last_displacement);
    if let Some(restart) = &ck.restart {
        driver
            .restore(&restart.state())
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    // frames.xyz may hold frames written after the checkpoint: drop them.
    let frames = dir.join("frames.xyz");
    if frames.exists() {
        let f = OpenOptions::new()
            .write(true)
            .open(&frames)
            .map_err(|e| format!("cannot open {}: {e}", frames.display()))?;
        f.set_len(ck.frames_bytes)
            .map_err(|e| format!("cannot truncate {}: {e}", frames.display()))?;
    }
    let acc = Accumulated {
        samples: ck.samples,
        line_blocks: ck.line_blocks,
        window_blocks: ck.window_blocks,
        corr_frames: ck.corr_frames,
        window_frames: ck.window_frames.unwrap_or(ck.corr_frames),
        corr_skipped: ck.corr_skipped,
        frames_bytes: ck.frames_bytes,
    };
    execute(config, driver, acc, ck.elapsed_seconds, opts)
}

fn initial_configuration(config: &RunConfig) -> Result<(Particles, LeesEdwardsBox), String> {
    match &config.from {
        Some(path) => {
            let file = fs::File::open(path).map_err(|e| format!("cannot open {path}: {e}"))?;
            let mut frames =
                read_frames(std::io::BufReader::new(file)).map_err(|e| format!("{path}: {e}"))?;
            let frame = frames
                .pop()
                .ok_or_else(|| format!("{path} holds no frame"))?;
            let mut p = frame.particles;
            p.sort_by_id();
            Ok((p, LeesEdwardsBox::new(frame.length, frame.strain)))
        }
        None => {
            let (p, bx) = Bidisperse::new(config.n, config.phi)
                .ratio(config.ratio)
                .seed(config.seed)
                .build()
                .map_err(|e| e.to_string())?;
            check_skin(config, bx.length)?;
            // Soft start: relax the near-coincident pairs of the random
            // packing so the first sheared steps are far inside the bound.
            let field =
                VerletList::new(Harmonic::default(), config.skin).map_err(|e| e.to_string())?;
            let (p, _) = relax_overlaps(p, bx, Box::new(field), config.dt, 0.1, 20_000)
                .map_err(|e| format!("relaxing the random start: {e}"))?;
            Ok((p, bx))
        }
    }
}

/// The neighbour-list skin must leave the cell search local: a skin beyond
/// `L/4` makes every cell a neighbour of every other and the search
/// quadratic (`--skin 1e9` once ran 447 steps in 30 s). Checked as soon as
/// `L` is known, before any step.
fn check_skin(config: &RunConfig, length: f64) -> Result<(), String> {
    if config.skin > 0.25 * length {
        return Err(format!(
            "--skin {} is beyond L/4 = {} for this box (N = {}, L = {length}): the neighbour search would cover the whole box; use a skin of order 0.1-1",
            config.skin,
            0.25 * length,
            config.n
        ));
    }
    Ok(())
}

fn make_driver(
    config: &RunConfig,
    particles: Particles,
    bx: LeesEdwardsBox,
) -> Result<ShearDriver, String> {
    check_skin(config, bx.length)?;
    let mut field = VerletList::new(Harmonic::default(), config.skin).map_err(|e| e.to_string())?;
    // One simulation per process, owning its threads: poll between steps.
    field.spin_pool = true;
    let stepper = stepper_by_name(&config.integrator)
        .ok_or_else(|| format!("unknown integrator {}", config.integrator))?;
    let mut params = ShearParams::new(config.rate);
    params.dt = config.dt;
    ShearDriver::new(particles, bx, params, Box::new(field), stepper).map_err(|e| e.to_string())
}

/// `run.json`: the parameters, the box side `L` (what `jam fit` needs to
/// refit the tables) and, at the end of a session, its timing.
fn run_json(config: &RunConfig, length: f64, timing: Option<Value>) -> Value {
    json!({
        "program": "jam",
        "version": env!("CARGO_PKG_VERSION"),
        "config": config,
        "L": length,
        "threads": rayon::current_num_threads(),
        "timing": timing,
    })
}

fn checkpoint(
    dir: &Path,
    config: &RunConfig,
    driver: &ShearDriver,
    acc: &Accumulated,
    elapsed: f64,
) -> Result<bool, String> {
    let snap = driver.snapshot();
    let ck = Checkpoint {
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
        elapsed_seconds: elapsed,
        restart: driver.restart_state().map(RestartCheckpoint::from_state),
    };
    let has_restart = ck.restart.is_some();
    let value = serde_json::to_value(&ck).map_err(|e| e.to_string())?;
    write_atomic(&dir.join("checkpoint.json"), |w| {
        serde_json::to_writer(&mut *w, &value).map_err(std::io::Error::other)
    })?;
    let mut frame = XyzFrame::new(snap, driver.length, driver.strain());
    frame.shear_rate = config.rate;
    frame.time = driver.time();
    frame.step = driver.step;
    frame.phi = frame.particles.packing_fraction(driver.length);
    write_atomic(&dir.join("checkpoint.xyz"), |mut w| {
        write_frame(&mut w, &frame).map_err(std::io::Error::other)
    })?;
    Ok(has_restart)
}

fn execute(
    config: RunConfig,
    mut driver: ShearDriver,
    mut acc: Accumulated,
    elapsed_before: f64,
    opts: &RunOptions,
) -> Result<Value, RunError> {
    let dir = &opts.out;
    let started = Instant::now();
    let total = config.steps(config.strain);
    let transient = config.steps(config.transient);
    let k_sample = config.steps(config.sample_every);
    let k_corr = config.steps(config.corr_every);
    let k_window = config.steps(config.window_every.unwrap_or(config.corr_every));
    let k_frames = config.steps(config.frames_every);
    let k_ckpt = config.steps(config.checkpoint_every);
    let n_corr_total = (total / k_corr).saturating_sub(transient / k_corr);
    if n_corr_total == 0 {
        return Err(RunError::Failed(format!(
            "no correlation frame falls after the transient: lower --corr-every ({}) or raise --strain",
            config.corr_every
        )));
    }
    let n_window_total = (total / k_window).saturating_sub(transient / k_window);
    if n_window_total == 0 {
        return Err(RunError::Failed(format!(
            "no window frame falls after the transient: lower --window-every ({}) or raise --strain",
            config.window_every.unwrap_or(config.corr_every)
        )));
    }
    // Jackknife blocks of correlation frames (fixed for the whole run).
    let n_blocks = n_corr_total.min(10) as usize;
    if acc.line_blocks.len() != n_blocks {
        acc.line_blocks = vec![LineAccumulator::new(); n_blocks];
    }
    let n_window_blocks = n_window_total.min(10) as usize;
    if acc.window_blocks.len() != n_window_blocks {
        acc.window_blocks = vec![WindowAccumulator::new(); n_window_blocks];
    }
    let mut line = LineCorrelator::new(GridSpec::with_h_max(config.grid_h));
    let mut windows = WindowCorrelator::new(WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(config.centres),
    })
    .map_err(|e| e.to_string())?;
    // The time series is rewritten from what the checkpoint holds, then appended.
    let ts_path = dir.join("timeseries.csv");
    {
        let mut text = String::from(SampleRow::HEADER);
        text.push('\n');
        for r in &acc.samples {
            text.push_str(&r.csv());
            text.push('\n');
        }
        write_atomic(&ts_path, |w| w.write_all(text.as_bytes()))?;
    }
    let mut timeseries = OpenOptions::new()
        .append(true)
        .open(&ts_path)
        .map_err(|e| format!("cannot open {}: {e}", ts_path.display()))?;
    let frames_path = dir.join("frames.xyz");

    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| format!("cannot install signal handler: {e}"))?;
    }
    let bar = progress_bar(opts.quiet, total, driver.step);
    let n = driver.particles.len() as f64;
    let steps_at_start = driver.step;
    let mut interrupted = false;
    while driver.step < total {
        driver.step_once().map_err(|e| e.to_string())?;
        let s = driver.step;
        let after = s > transient;
        let due = Due {
            sample: after && s.is_multiple_of(k_sample),
            corr: after && s.is_multiple_of(k_corr),
            window: after && s.is_multiple_of(k_window),
            frame: k_frames > 0 && s.is_multiple_of(k_frames),
            n_corr_total,
            n_window_total,
            acc: &mut acc,
            line: &mut line,
            windows: &mut windows,
            timeseries: &mut timeseries,
            frames: &frames_path,
            phi: config.phi,
        };
        if due.sample || due.corr || due.window || due.frame {
            let mut due = due;
            driver.observe(&mut due).map_err(|e| e.to_string())?;
        }
        let stop_now = stop.load(Ordering::Relaxed)
            || opts.stop_after.is_some_and(|k| s - steps_at_start >= k);
        if s.is_multiple_of(k_ckpt) || s == total || stop_now {
            let elapsed = elapsed_before + started.elapsed().as_secs_f64();
            if !checkpoint(dir, &config, &driver, &acc, elapsed)? {
                // Without the build state in the checkpoint, a restart
                // builds afresh: rebuild here too, so that it follows the bits.
                driver.rebuild_barrier();
            }
        }
        if s.is_multiple_of(64) || s == total {
            let secs = started.elapsed().as_secs_f64().max(1e-9);
            bar.set_position(s);
            bar.set_message(format!(
                "strain {:.4}  {:.2e} particle-steps/s",
                driver.strain(),
                n * (s - steps_at_start) as f64 / secs
            ));
        }
        if stop_now {
            interrupted = true;
            break;
        }
    }
    bar.finish_and_clear();
    let secs = started.elapsed().as_secs_f64();
    let steps_done = driver.step - steps_at_start;
    let timing = json!({
        "seconds_this_session": secs,
        "seconds_total": elapsed_before + secs,
        "steps_this_session": steps_done,
        "particle_steps_per_s": n * steps_done as f64 / secs.max(1e-9),
        "neighbour_rebuilds_this_session": driver.rebuilds(),
    });
    write_json(
        &dir.join("run.json"),
        &run_json(&config, driver.length, Some(timing)),
    )?;
    if interrupted {
        return Err(RunError::Stopped {
            step: driver.step,
            total,
            strain: driver.strain(),
            dir: dir.display().to_string(),
        });
    }
    Ok(finish(dir, &config, driver.length, &acc)?)
}

fn progress_bar(quiet: bool, total: u64, at: u64) -> indicatif::ProgressBar {
    if quiet || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(total),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {msg}  ETA {eta}")
    {
        bar.set_style(style);
    }
    bar.set_position(at);
    bar
}

fn measurement(series: &[f64]) -> Value {
    match block_average(series) {
        Ok(b) => json!({
            "mean": b.mean,
            "error": b.std_error,
            "tau_int_samples": b.tau_int,
            "independent_blocks": b.independent_blocks,
            "samples": b.n_samples,
            "plateau": b.plateau,
            "warning": b.warning(),
        }),
        Err(e) => json!({ "error_message": e.to_string() }),
    }
}

/// Write the summary, the correlation tables, the fit and the plots.
fn finish(dir: &Path, config: &RunConfig, length: f64, acc: &Accumulated) -> Result<Value, String> {
    let col = |f: fn(&SampleRow) -> f64| acc.samples.iter().map(f).collect::<Vec<f64>>();
    let (p, sigma) = (col(|r| r.pressure), col(|r| r.sigma));
    let transport = |series: &[f64]| -> Value {
        match block_average(series) {
            Ok(b) => match transport_coefficient(b.measurement(), config.rate) {
                Ok(m) => json!({ "mean": m.value, "error": m.error }),
                Err(e) => json!({ "error_message": e.to_string() }),
            },
            Err(e) => json!({ "error_message": e.to_string() }),
        }
    };
    let mut pooled_line = LineAccumulator::new();
    for b in &acc.line_blocks {
        pooled_line.merge(b).map_err(|e| e.to_string())?;
    }
    let mut pooled_windows = WindowAccumulator::new();
    for b in &acc.window_blocks {
        pooled_windows.merge(b).map_err(|e| e.to_string())?;
    }
    // Without any correlation frame (every one collided on the grid) the
    // statics are still summarised; the correlation outputs say why they are missing.
    let corr = pooled_line
        .result()
        .and_then(|l| pooled_windows.result().map(|w| (l, w)))
        .map_err(|e| e.to_string());
    let fit = match &corr {
        Ok((line, windows)) => {
            write_atomic(&dir.join("corr.csv"), |w| line.to_csv(w))?;
            write_atomic(&dir.join("windows.csv"), |w| windows.to_csv(w))?;
            let fit = fitting::fit_with_jackknife(line, &acc.line_blocks, length);
            write_json(&dir.join("fit.json"), &fit.json)?;
            fit.summary
        }
        Err(e) => json!({ "model": Value::Null, "error_message": format!("no correlations: {e}") }),
    };
    let summary = json!({
        "n": config.n,
        "L": length,
        "phi": config.phi,
        "rate": config.rate,
        "samples": acc.samples.len(),
        "corr_frames": acc.corr_frames,
        "window_frames": acc.window_frames,
        "corr_frames_skipped": acc.corr_skipped,
        "corr_warning": (acc.corr_skipped > 0).then(|| format!(
            "{} correlation frames were left out: two particle centres shared a grid box; use a smaller --grid-h",
            acc.corr_skipped
        )),
        "E": measurement(&col(|r| r.energy)),
        "p": measurement(&p),
        "sigma": measurement(&sigma),
        "z": measurement(&col(|r| r.z)),
        "z_nr": measurement(&col(|r| r.z_nr)),
        "p_over_rate": transport(&p),
        "sigma_over_rate": transport(&sigma),
        "fit": fit,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    plots::timeseries_plots(dir, &acc.samples)?;
    if let Ok((line, windows)) = &corr {
        let (x, _) = fitting::fit_points(line);
        let curve = fitting::curve(&summary["fit"], &x, length);
        plots::corr_plots(dir, line, windows, curve, length)?;
    }
    Ok(summary)
}
