//! One sheared run with sampling, correlations, fits and checkpoints: the
//! [`Run`] builder (any pair law, any registered observables) and the
//! harmonic model's [`start`] and [`resume`], which `jam run` calls.

use std::fmt;
use std::fs::{self, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use jam_core::{Bidisperse, Harmonic, LeesEdwardsBox, PairLaw, Particles, VerletList, read_frames};
use jam_corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator,
    WindowSpec,
};
use jam_integrate::{ShearDriver, ShearParams, relax_overlaps, stepper_by_name};
use serde_json::{Value, json};

use crate::RunError;
use crate::checkpoint::Checkpoint;
use crate::config::RunConfig;
use crate::files::{DirLock, read_json, write_json};
use crate::hooks;
use crate::sampling::{Accumulated, Observable, ObservableSeries, Outputs, Sampler};
use crate::schedule::Schedule;
use crate::summary::{Summary, summarise};

/// Where a run stands, for a progress display (every 64 steps and at the end).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Progress {
    /// Steps taken.
    pub step: u64,
    /// Steps of the whole run.
    pub total: u64,
    /// Strain reached.
    pub strain: f64,
    /// Particle-steps per wall second in this session.
    pub particle_steps_per_s: f64,
}

/// A progress callback.
pub type ProgressFn = Arc<dyn Fn(&Progress) + Send + Sync>;

/// Options that are not part of the physics: where, when to stop, and how
/// to report progress. A library run installs no signal handler and draws
/// nothing: the caller owns both (the `jam` binary sets [`stop`](Self::stop)
/// from SIGINT/SIGTERM and draws a bar from [`progress`](Self::progress)).
#[derive(Clone, Default)]
pub struct RunOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Stop (with a checkpoint, as on SIGTERM) after this many steps of
    /// this session.
    pub stop_after: Option<u64>,
    /// When set to `true` (by a signal handler, another thread), the run
    /// writes a checkpoint after the current step and returns
    /// [`RunError::Stopped`].
    pub stop: Option<Arc<AtomicBool>>,
    /// Called every 64 steps and at the end.
    pub progress: Option<ProgressFn>,
}

impl fmt::Debug for RunOptions {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("RunOptions")
            .field("out", &self.out)
            .field("stop_after", &self.stop_after)
            .field("stop", &self.stop)
            .field("progress", &self.progress.as_ref().map(|_| "callback"))
            .finish()
    }
}

impl RunOptions {
    /// Options that write to `out`, with no stop and no progress.
    pub fn new(out: impl Into<PathBuf>) -> Self {
        Self {
            out: out.into(),
            ..Self::default()
        }
    }
}

/// A run as a research code sets it up: the [`RunConfig`], the
/// [`RunOptions`], the pair law `P` and any [`Observable`]s, then
/// [`start`](Self::start), [`resume`](Self::resume) or
/// [`start_or_resume`](Self::start_or_resume).
///
/// A resume must be given the same pair law and the same observables (by
/// name, in order); either difference is refused in one line.
///
/// ```no_run
/// use jam_run::{Run, RunConfig};
/// let config = RunConfig { strain: 2.0, transient: 0.5, ..RunConfig::default() };
/// let summary = Run::new(config, "runs/lib").start_or_resume()?;
/// println!("xi = {:?} +- {:?}", summary.fit.xi, summary.fit.xi_error);
/// # Ok::<(), jam_run::RunError>(())
/// ```
pub struct Run<P = Harmonic> {
    /// The physics and measurement intervals.
    pub config: RunConfig,
    /// Directory, stop and progress.
    pub options: RunOptions,
    /// The pair law.
    pub law: P,
    observables: Vec<Box<dyn Observable>>,
}

impl Run<Harmonic> {
    /// A run of the harmonic model in directory `out`.
    pub fn new(config: RunConfig, out: impl Into<PathBuf>) -> Self {
        Self {
            config,
            options: RunOptions::new(out),
            law: Harmonic::default(),
            observables: Vec::new(),
        }
    }
}

impl<P: PairLaw + Clone + 'static> Run<P> {
    /// The same run with another pair law.
    pub fn with_law<Q: PairLaw + Clone + 'static>(self, law: Q) -> Run<Q> {
        Run {
            config: self.config,
            options: self.options,
            law,
            observables: self.observables,
        }
    }

    /// Register an observable, sampled with the statics.
    pub fn observe(mut self, observable: impl Observable + 'static) -> Self {
        self.observables.push(Box::new(observable));
        self
    }

    /// The same run with `options`.
    pub fn options(mut self, options: RunOptions) -> Self {
        self.options = options;
        self
    }

    /// Start a new run in the directory (which must not hold another run).
    ///
    /// # Errors
    /// [`RunError::Stopped`] when stopped (a checkpoint is written), else
    /// [`RunError::Failed`] with the reason.
    pub fn start(self) -> Result<Summary, RunError> {
        self.config.validate()?;
        let dir = &self.options.out;
        if dir.join("run.json").exists() || dir.join("checkpoint.json").exists() {
            return Err(RunError::Failed(format!(
                "{} holds another run (run.json); use `jam run --resume {}` or another --out",
                dir.display(),
                dir.display()
            )));
        }
        fs::create_dir_all(dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
        let lock = DirLock::acquire(dir)?;
        self.begin(lock)
    }

    /// Continue the run in the directory from its checkpoint, with the
    /// parameters saved there (`self.config` is not used).
    ///
    /// # Errors
    /// As [`start`](Self::start); also when the directory holds no run, a
    /// checkpoint of another format version, or a run of another pair law
    /// or other observables.
    pub fn resume(mut self) -> Result<Summary, RunError> {
        let dir = self.options.out.clone();
        let path = dir.join("checkpoint.json");
        if !path.exists() {
            // Killed before the first checkpoint: start over with the saved parameters.
            let run = dir.join("run.json");
            if run.exists() {
                let lock = DirLock::acquire(&dir)?;
                self.config = saved_config(&run)?;
                self.config.validate()?;
                return self.begin(lock);
            }
            return Err(RunError::Failed(format!(
                "{} has no checkpoint.json to resume from",
                dir.display()
            )));
        }
        let _lock = DirLock::acquire(&dir)?;
        let ck = Checkpoint::load(&path)?;
        self.config = ck.config.clone();
        self.config.validate()?;
        let law = self.law.name();
        // Runs from before other laws could be run are harmonic.
        let saved_law = ck
            .pair_law
            .clone()
            .unwrap_or_else(|| Harmonic::default().name());
        if saved_law != law {
            return Err(RunError::Failed(format!(
                "{} was run with the pair law {saved_law}; resume it with that law, not {law}",
                dir.display()
            )));
        }
        let names: Vec<&str> = self.observables.iter().map(|o| o.name()).collect();
        let saved: Vec<&str> = ck.observables.iter().map(|s| s.name.as_str()).collect();
        if names != saved {
            return Err(RunError::Failed(format!(
                "{} was sampled with the observables [{}]; resume it with the same ones, not [{}]",
                dir.display(),
                saved.join(", "),
                names.join(", ")
            )));
        }
        let bx = LeesEdwardsBox::new(ck.length, ck.strain_origin);
        let mut driver = self.driver(ck.particles(), bx)?;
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
        let acc = ck.accumulated();
        self.execute(driver, acc, ck.elapsed_seconds)
    }

    /// [`resume`](Self::resume) when the directory holds a run with this
    /// [`config`](Self::config), [`start`](Self::start) when it holds none.
    ///
    /// # Errors
    /// As those two; also when the directory holds a run with other parameters.
    pub fn start_or_resume(self) -> Result<Summary, RunError> {
        let run = self.options.out.join("run.json");
        if !run.exists() && !self.options.out.join("checkpoint.json").exists() {
            return self.start();
        }
        if run.exists() {
            let saved = saved_config(&run)?;
            // A run `from` a file records the file's particle count as `n`.
            let asked = RunConfig {
                n: if self.config.from.is_some() {
                    saved.n
                } else {
                    self.config.n
                },
                ..self.config.clone()
            };
            if saved != asked {
                return Err(RunError::Failed(format!(
                    "{} holds a run with other parameters; choose another directory",
                    self.options.out.display()
                )));
            }
        }
        self.resume()
    }

    /// A fresh run in a locked directory (also a resume of a run killed
    /// before its first checkpoint: the same parameters give the same bits).
    fn begin(mut self, _lock: DirLock) -> Result<Summary, RunError> {
        let _ = fs::remove_file(self.options.out.join("frames.xyz"));
        let (particles, bx) = self.initial_configuration()?;
        // A start `from` a file has the file's particles, whatever `n` said:
        // record that count (run.json, checkpoints, summary.json).
        self.config.n = particles.len();
        let dir = &self.options.out;
        let acc = Accumulated {
            line_blocks: vec![LineAccumulator::new()],
            window_blocks: vec![WindowAccumulator::new()],
            observables: self
                .observables
                .iter()
                .map(|o| ObservableSeries {
                    name: o.name().to_string(),
                    values: Vec::new(),
                })
                .collect(),
            ..Accumulated::default()
        };
        let driver = self.driver(particles, bx)?;
        write_json(
            &dir.join("run.json"),
            &run_json(&self.config, &self.law.name(), bx.length, None),
        )?;
        self.execute(driver, acc, 0.0)
    }

    fn initial_configuration(&self) -> Result<(Particles, LeesEdwardsBox), String> {
        let config = &self.config;
        if let Some(path) = &config.from {
            let file = fs::File::open(path).map_err(|e| format!("cannot open {path}: {e}"))?;
            let mut frames =
                read_frames(std::io::BufReader::new(file)).map_err(|e| format!("{path}: {e}"))?;
            let frame = frames
                .pop()
                .ok_or_else(|| format!("{path} holds no frame"))?;
            let mut p = frame.particles;
            p.sort_by_id();
            return Ok((p, LeesEdwardsBox::new(frame.length, frame.strain)));
        }
        let (p, bx) = Bidisperse::new(config.n, config.phi)
            .ratio(config.ratio)
            .seed(config.seed)
            .build()
            .map_err(|e| e.to_string())?;
        config.check_skin(bx.length)?;
        // Soft start: relax the near-coincident pairs of the random
        // packing so the first sheared steps are far inside the bound.
        let field = VerletList::new(self.law.clone(), config.skin).map_err(|e| e.to_string())?;
        let (p, _) = relax_overlaps(p, bx, Box::new(field), config.dt, 0.1, 20_000)
            .map_err(|e| format!("relaxing the random start: {e}"))?;
        Ok((p, bx))
    }

    fn driver(&self, particles: Particles, bx: LeesEdwardsBox) -> Result<ShearDriver, String> {
        let config = &self.config;
        config.check_skin(bx.length)?;
        let mut field =
            VerletList::new(self.law.clone(), config.skin).map_err(|e| e.to_string())?;
        // One simulation per process, owning its threads: poll between steps.
        field.spin_pool = true;
        let stepper = stepper_by_name(&config.integrator)
            .ok_or_else(|| format!("unknown integrator {}", config.integrator))?;
        let mut params = ShearParams::new(config.rate);
        params.dt = config.dt;
        ShearDriver::new(particles, bx, params, Box::new(field), stepper).map_err(|e| e.to_string())
    }

    /// The step loop: observe what is due, checkpoint, report, stop.
    fn execute(
        mut self,
        mut driver: ShearDriver,
        mut acc: Accumulated,
        elapsed_before: f64,
    ) -> Result<Summary, RunError> {
        let config = &self.config;
        let opts = &self.options;
        let dir = &opts.out;
        let started = Instant::now();
        let schedule = Schedule::new(config)?;
        let (mut line, mut windows) = correlators(config, &schedule, &mut acc)?;
        // The time series is rewritten from what the checkpoint holds, then appended.
        let mut out = Outputs::open(dir, &acc)?;
        let law = self.law.name();
        let n = driver.particles.len() as f64;
        let steps_at_start = driver.step;
        let report = |driver: &ShearDriver| {
            if let Some(progress) = &opts.progress {
                let secs = started.elapsed().as_secs_f64().max(1e-9);
                progress(&Progress {
                    step: driver.step,
                    total: schedule.total,
                    strain: driver.strain(),
                    particle_steps_per_s: n * (driver.step - steps_at_start) as f64 / secs,
                });
            }
        };
        let mut interrupted = false;
        while driver.step < schedule.total {
            driver.step_once().map_err(|e| e.to_string())?;
            let s = driver.step;
            let due = schedule.due(s);
            if due.observes() {
                let mut sampler = Sampler {
                    due,
                    schedule: &schedule,
                    acc: &mut acc,
                    line: &mut line,
                    windows: &mut windows,
                    observables: &mut self.observables,
                    out: &mut out,
                    phi: config.phi,
                };
                driver.observe(&mut sampler).map_err(|e| e.to_string())?;
            }
            hooks::step(s, opts.stop.as_deref());
            let stop_now = opts
                .stop
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
                || opts.stop_after.is_some_and(|k| s - steps_at_start >= k);
            if due.checkpoint || stop_now {
                let elapsed = elapsed_before + started.elapsed().as_secs_f64();
                let ck = Checkpoint::of(config, &law, &driver, &acc, elapsed);
                ck.save(dir, config.rate, driver.time(), driver.strain())?;
                if ck.restart.is_none() {
                    // Without the build state in the checkpoint, a restart
                    // builds afresh: rebuild here too, so that it follows the bits.
                    driver.rebuild_barrier();
                }
            }
            if s.is_multiple_of(64) || s == schedule.total {
                report(&driver);
            }
            if stop_now {
                interrupted = true;
                break;
            }
        }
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
            &run_json(config, &law, driver.length, Some(timing)),
        )?;
        if interrupted {
            return Err(RunError::Stopped {
                step: driver.step,
                total: schedule.total,
                strain: driver.strain(),
                dir: dir.display().to_string(),
            });
        }
        Ok(summarise(dir, config, driver.length, &acc)?)
    }
}

/// The correlators of the run, and the accumulators sized to the
/// schedule's jackknife blocks (fixed for the whole run; a fresh run starts
/// with one block of each).
fn correlators(
    config: &RunConfig,
    schedule: &Schedule,
    acc: &mut Accumulated,
) -> Result<(LineCorrelator, WindowCorrelator), String> {
    let (n_blocks, n_window_blocks) = schedule.jackknife_blocks();
    if acc.line_blocks.len() != n_blocks {
        acc.line_blocks = vec![LineAccumulator::new(); n_blocks];
    }
    if acc.window_blocks.len() != n_window_blocks {
        acc.window_blocks = vec![WindowAccumulator::new(); n_window_blocks];
    }
    let line = LineCorrelator::new(GridSpec::with_h_max(config.grid_h));
    let windows = WindowCorrelator::new(WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(config.centres),
    })
    .map_err(|e| e.to_string())?;
    Ok((line, windows))
}

/// The parameters saved in a `run.json`.
fn saved_config(run: &Path) -> Result<RunConfig, String> {
    let saved: Value = read_json(run)?;
    serde_json::from_value(saved["config"].clone())
        .map_err(|e| format!("{} is not a valid jam run.json: {e}", run.display()))
}

/// `run.json`: the parameters, the box side `L` (what `jam fit` needs to
/// refit the tables), the pair law and, at the end of a session, its timing.
fn run_json(config: &RunConfig, law: &str, length: f64, timing: Option<Value>) -> Value {
    json!({
        "program": "jam",
        "version": env!("CARGO_PKG_VERSION"),
        "config": config,
        "L": length,
        "pair_law": law,
        "threads": rayon::current_num_threads(),
        "timing": timing,
    })
}

/// Start a new run of the harmonic model in `opts.out` (which must not
/// hold another run): [`Run::start`].
///
/// # Errors
/// [`RunError::Stopped`] when stopped by [`RunOptions::stop`] or
/// [`RunOptions::stop_after`] (a checkpoint is written), else
/// [`RunError::Failed`] with the reason.
pub fn start(config: RunConfig, opts: &RunOptions) -> Result<Summary, RunError> {
    Run::new(config, &opts.out).options(opts.clone()).start()
}

/// Continue the harmonic run in `opts.out` from its checkpoint: [`Run::resume`].
///
/// # Errors
/// As [`start`]; also when the directory holds no run, or a checkpoint of
/// another format version.
pub fn resume(opts: &RunOptions) -> Result<Summary, RunError> {
    Run::new(RunConfig::default(), &opts.out)
        .options(opts.clone())
        .resume()
}
