//! A campaign: the state points of a study in one TOML file, run as the
//! independent tasks of a Slurm job array, then merged and tabulated
//! (docs/cluster.md).
//!
//! The file names the output root, the base run settings, the chains of
//! rates per `phi` (each rate starting from the previous rate's final
//! `checkpoint.xyz`, as in [`sweep()`](crate::sweep())), the strain and transient of
//! every rate, the number of independent replicas `R` and the Slurm
//! settings. One **task** is one chain of one `phi` for one replica (its
//! own seed): the chains of a replica run in order, different tasks are
//! independent. [`plan`](crate::campaign::plan) lists the tasks,
//! [`run_task`](crate::campaign::run_task) runs or resumes one,
//! [`status`](crate::campaign::status) tells where each run stands and
//! [`collect`](crate::campaign::collect) merges the `R` replicas of every
//! rate ([`merge::merge`](crate::merge::merge)) and fits the power laws
//! against the rate with the sweep's protocol.
//!
//! ```toml
//! out = "campaign"          # relative to this file's directory
//! replicas = 4              # replica r (0..R) has the seed  seed + r
//!
//! [run]                     # every key optional: RunConfig's defaults
//! n = 4096
//! seed = 1
//! corr_every = 0.01
//!
//! [[chains]]
//! phi = 0.8433
//! rates = [
//!     { rate = 1e-3, strain = 6.0, transient = 2.0 },
//!     { rate = 1e-4, strain = 10.0, transient = 4.0 },
//! ]
//!
//! [slurm]
//! time = "24:00:00"
//! cpus_per_task = 2
//! signal_lead = 120         # seconds before the limit: checkpoint, requeue
//! ```

use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};
use std::time::{Duration, SystemTime};

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::RunError;
use crate::config::{DEFAULT_WINDOW_EVERY, RunConfig};
use crate::files::{read_json, write_atomic, write_json};
use crate::merge;
use crate::run::RunOptions;
use crate::sweep::{self, Link};

/// Why a campaign file was refused or a campaign step failed, in one line.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum CampaignError {
    /// The campaign file cannot be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The campaign file.
        path: String,
        /// The operating system's reason.
        message: String,
    },
    /// The file is not valid TOML or has an unknown or mistyped key.
    #[error("{path}: line {line}: {message}")]
    Syntax {
        /// The campaign file.
        path: String,
        /// Line of the error (1-based).
        line: usize,
        /// What is wrong (the TOML parser's message, one line).
        message: String,
    },
    /// A value is out of range (a non-finite or non-positive strain, an
    /// empty chain, a rate given twice, ...).
    #[error("{path}: {message}")]
    Invalid {
        /// The campaign file.
        path: String,
        /// The key and the accepted values.
        message: String,
    },
    /// A task index beyond the plan.
    #[error("task {index} does not exist: the campaign has {count} tasks, 0 to {}", count.saturating_sub(1))]
    NoSuchTask {
        /// The index asked for.
        index: usize,
        /// Number of tasks.
        count: usize,
    },
    /// `collect` before every run has finished.
    #[error("{dir} is {state}: collect needs every run finished (see `jam campaign status`)")]
    Unfinished {
        /// The run directory.
        dir: String,
        /// Where it stands.
        state: RunState,
    },
    /// A run, a merge or a file write failed.
    #[error("{0}")]
    Run(#[from] RunError),
}

impl From<String> for CampaignError {
    fn from(message: String) -> Self {
        CampaignError::Run(RunError::Failed(message))
    }
}

/// The base run settings of every run of the campaign (the `[run]` table):
/// [`RunConfig`]'s fields and defaults, less those the campaign sets per
/// run (`phi`, `rate`, `strain`, `transient`, `from`), plus `threads`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct BaseSettings {
    /// Number of particles.
    pub n: usize,
    /// Big-to-small diameter ratio.
    pub ratio: f64,
    /// Time step (units of `t0`).
    pub dt: f64,
    /// The stepper, one of [`jam_integrate::STEPPER_NAMES`].
    pub integrator: String,
    /// Seed of replica 0; replica `r` has `seed + r`.
    pub seed: u64,
    /// Strain between samples of the statics.
    pub sample_every: f64,
    /// Strain between line-correlation frames.
    pub corr_every: f64,
    /// Strain between window frames.
    pub window_every: f64,
    /// Strain between written frames (0: none).
    pub frames_every: f64,
    /// Strain between checkpoints (what a task loses at most when killed
    /// without warning).
    pub checkpoint_every: f64,
    /// Largest grid box side `h_max` of the line correlations.
    pub grid_h: f64,
    /// Window centres per side.
    pub centres: usize,
    /// Neighbour-list skin.
    pub skin: f64,
    /// Worker threads of a task (default: Slurm's `cpus_per_task` in the
    /// generated script, all cores elsewhere). The results do not depend on it.
    pub threads: Option<usize>,
}

impl Default for BaseSettings {
    fn default() -> Self {
        let c = RunConfig::default();
        Self {
            n: c.n,
            ratio: c.ratio,
            dt: c.dt,
            integrator: c.integrator,
            seed: c.seed,
            sample_every: c.sample_every,
            corr_every: c.corr_every,
            window_every: c.window_every.unwrap_or(DEFAULT_WINDOW_EVERY),
            frames_every: c.frames_every,
            checkpoint_every: c.checkpoint_every,
            grid_h: c.grid_h,
            centres: c.centres,
            skin: c.skin,
            threads: None,
        }
    }
}

/// One rate of a chain with the strain of its run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RateRun {
    /// Shear rate (units of `1/t0`).
    pub rate: f64,
    /// Total strain of the run, transient included.
    pub strain: f64,
    /// Transient before sampling (strain units).
    pub transient: f64,
}

/// The chain of one packing fraction: its rates, run from the largest to
/// the smallest, each from the previous one's final configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Chain {
    /// Packing fraction.
    pub phi: f64,
    /// The rates (any order in the file; run in decreasing |rate|).
    pub rates: Vec<RateRun>,
    /// Start the chain from the last frame of this extended-XYZ file
    /// (relative to the campaign file) instead of a random start. Every
    /// replica would start from the same frame: allowed only with
    /// `replicas = 1`.
    #[serde(default)]
    pub from: Option<PathBuf>,
}

/// The Slurm settings of the generated array script (`[slurm]`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SlurmSettings {
    /// Wall-clock limit of one task, as `sbatch --time` takes it
    /// (`MM`, `HH:MM:SS`, `D-HH:MM:SS`).
    pub time: String,
    /// CPUs per task (also the task's threads unless `[run] threads` is set).
    #[serde(default = "one")]
    pub cpus_per_task: usize,
    /// Partition (`sbatch --partition`), if any.
    #[serde(default)]
    pub partition: Option<String>,
    /// Seconds before the limit at which Slurm sends SIGTERM to the batch
    /// script, which makes jam checkpoint and requeues the task. Give a
    /// checkpoint write and Slurm's signal timing (it may signal up to a
    /// minute early or late) room: 120 or more on a real cluster.
    #[serde(default = "default_lead")]
    pub signal_lead: u64,
    /// Job name.
    #[serde(default)]
    pub job_name: Option<String>,
}

fn one() -> usize {
    1
}

fn default_lead() -> u64 {
    120
}

/// The campaign file as written.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CampaignFile {
    out: PathBuf,
    #[serde(default = "one")]
    replicas: usize,
    #[serde(default)]
    run: BaseSettings,
    chains: Vec<Chain>,
    slurm: Option<SlurmSettings>,
}

/// A campaign as loaded: the file's settings with the output root resolved.
#[derive(Clone, Debug, PartialEq)]
pub struct Campaign {
    /// The campaign file (absolute).
    pub file: PathBuf,
    /// The output root (absolute): `out` of the file, relative to its directory.
    pub out: PathBuf,
    /// Replicas `R` of every chain (independent seeds).
    pub replicas: usize,
    /// The base run settings.
    pub run: BaseSettings,
    /// The chains, one per packing fraction, in file order.
    pub chains: Vec<Chain>,
    /// The Slurm settings (needed only by [`sbatch_script`]).
    pub slurm: Option<SlurmSettings>,
}

/// One task of the plan: one chain for one replica.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Task {
    /// Index in the plan (`$SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// Packing fraction of the chain.
    pub phi: f64,
    /// Replica number `r` (0 to `R - 1`).
    pub replica: usize,
    /// Its seed, `seed + r`.
    pub seed: u64,
    /// The task's root, `OUT/seed-SEED`; the runs are in
    /// `OUT/seed-SEED/phi-PHI/rate-RATE` ([`sweep::run_dir`]).
    pub root: PathBuf,
    /// The run directories in running order (decreasing |rate|).
    pub dirs: Vec<PathBuf>,
}

impl Campaign {
    /// Read and check a campaign file.
    ///
    /// # Errors
    /// [`CampaignError::Read`], [`CampaignError::Syntax`] (bad TOML, an
    /// unknown key, a value of the wrong type), [`CampaignError::Invalid`]
    /// (a value out of range, no chains, an empty chain, a rate or `phi`
    /// given twice, replicas of one starting file).
    pub fn load(path: &Path) -> Result<Self, CampaignError> {
        let name = path.display().to_string();
        let text = fs::read_to_string(path).map_err(|e| CampaignError::Read {
            path: name.clone(),
            message: e.to_string(),
        })?;
        let file: CampaignFile = toml::from_str(&text).map_err(|e| CampaignError::Syntax {
            path: name.clone(),
            line: e.span().map_or(1, |s| {
                text[..s.start.min(text.len())].lines().count().max(1)
            }),
            message: e.message().lines().next().unwrap_or("invalid").to_string(),
        })?;
        let file_abs = std::path::absolute(path).map_err(|e| CampaignError::Read {
            path: name.clone(),
            message: e.to_string(),
        })?;
        let base = file_abs.parent().unwrap_or(Path::new("/")).to_path_buf();
        let campaign = Campaign {
            out: base.join(&file.out),
            file: file_abs,
            replicas: file.replicas,
            run: file.run,
            chains: file
                .chains
                .into_iter()
                .map(|c| Chain {
                    from: c.from.map(|f| base.join(f)),
                    ..c
                })
                .collect(),
            slurm: file.slurm,
        };
        campaign.check().map_err(|message| CampaignError::Invalid {
            path: name,
            message,
        })?;
        Ok(campaign)
    }

    /// Every value in range, naming the first bad key.
    fn check(&self) -> Result<(), String> {
        let pos = |key: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(format!("{key} must be a finite number > 0, got {v}"))
            }
        };
        if self.replicas == 0 {
            return Err("replicas must be at least 1".into());
        }
        if self.chains.is_empty() {
            return Err("no [[chains]]: name at least one phi with its rates".into());
        }
        let r = &self.run;
        for (key, v) in [
            ("[run] ratio", r.ratio),
            ("[run] dt", r.dt),
            ("[run] sample_every", r.sample_every),
            ("[run] corr_every", r.corr_every),
            ("[run] window_every", r.window_every),
            ("[run] checkpoint_every", r.checkpoint_every),
            ("[run] grid_h", r.grid_h),
        ] {
            pos(key, v)?;
        }
        if !(r.frames_every.is_finite() && r.frames_every >= 0.0) {
            return Err(format!(
                "[run] frames_every must be a finite number >= 0, got {}",
                r.frames_every
            ));
        }
        if r.threads == Some(0) {
            return Err("[run] threads must be at least 1".into());
        }
        let mut phis = Vec::new();
        for (i, chain) in self.chains.iter().enumerate() {
            let at = format!("chains[{i}]");
            pos(&format!("{at} phi"), chain.phi)?;
            if phis.contains(&chain.phi) {
                return Err(format!(
                    "{at}: phi {} has two chains: give each phi once",
                    chain.phi
                ));
            }
            phis.push(chain.phi);
            if chain.rates.is_empty() {
                return Err(format!("{at} (phi {}): rates is empty", chain.phi));
            }
            if chain.from.is_some() && self.replicas > 1 {
                return Err(format!(
                    "{at} (phi {}): every replica would start from the same `from` file and follow one trajectory; use replicas = 1 or random starts",
                    chain.phi
                ));
            }
            let mut dirs = Vec::new();
            for (j, rr) in chain.rates.iter().enumerate() {
                let at = format!("{at}.rates[{j}]");
                if !(rr.rate.is_finite() && rr.rate != 0.0) {
                    return Err(format!(
                        "{at} rate must be a finite, non-zero number, got {}",
                        rr.rate
                    ));
                }
                pos(&format!("{at} strain"), rr.strain)?;
                if !(rr.transient.is_finite() && rr.transient >= 0.0) {
                    return Err(format!(
                        "{at} transient must be a finite number >= 0, got {}",
                        rr.transient
                    ));
                }
                let dir = sweep::run_dir(Path::new(""), chain.phi, rr.rate);
                if dirs.contains(&dir) {
                    return Err(format!(
                        "{at}: rate {} is given twice for phi {}",
                        rr.rate, chain.phi
                    ));
                }
                dirs.push(dir);
                // The run's own checks (integrator, transient below strain, ...).
                let config = self.config(chain, rr, 0);
                config
                    .validate()
                    .map_err(|e| format!("{at} (phi {}, rate {}): {e}", chain.phi, rr.rate))?;
            }
        }
        if let Some(s) = &self.slurm {
            if parse_slurm_time(&s.time).is_none() {
                return Err(format!(
                    "[slurm] time must be MM, MM:SS, HH:MM:SS, D-HH or D-HH:MM:SS, got {:?}",
                    s.time
                ));
            }
            if s.cpus_per_task == 0 {
                return Err("[slurm] cpus_per_task must be at least 1".into());
            }
        }
        Ok(())
    }

    /// The run configuration of rate `rr` of `chain` for `replica` (its
    /// `from` is the chain's; [`sweep::chain`] sets the later links').
    fn config(&self, chain: &Chain, rr: &RateRun, replica: usize) -> RunConfig {
        let r = &self.run;
        RunConfig {
            n: r.n,
            phi: chain.phi,
            ratio: r.ratio,
            rate: rr.rate,
            dt: r.dt,
            integrator: r.integrator.clone(),
            seed: r.seed + replica as u64,
            transient: rr.transient,
            strain: rr.strain,
            sample_every: r.sample_every,
            corr_every: r.corr_every,
            window_every: Some(r.window_every),
            frames_every: r.frames_every,
            checkpoint_every: r.checkpoint_every,
            grid_h: r.grid_h,
            centres: r.centres,
            skin: r.skin,
            from: chain.from.as_ref().map(|f| f.display().to_string()),
        }
    }

    fn links(chain: &Chain) -> Vec<Link> {
        chain
            .rates
            .iter()
            .map(|rr| Link {
                rate: rr.rate,
                strain: rr.strain,
                transient: rr.transient,
            })
            .collect()
    }

    /// Directory of the merged replicas of one rate: `OUT/merged/phi-PHI/rate-RATE`.
    pub fn merged_dir(&self, phi: f64, rate: f64) -> PathBuf {
        sweep::run_dir(&self.out.join("merged"), phi, rate)
    }
}

/// The tasks of the campaign: for every chain (in file order), every
/// replica; task `index = chain * R + replica`.
pub fn plan(campaign: &Campaign) -> Vec<Task> {
    let mut tasks = Vec::new();
    for chain in &campaign.chains {
        for replica in 0..campaign.replicas {
            let seed = campaign.run.seed + replica as u64;
            let root = campaign.out.join(format!("seed-{seed}"));
            let dirs = sweep::chain_order(&Campaign::links(chain))
                .iter()
                .map(|l| sweep::run_dir(&root, chain.phi, l.rate))
                .collect();
            tasks.push(Task {
                index: tasks.len(),
                phi: chain.phi,
                replica,
                seed,
                root,
                dirs,
            });
        }
    }
    tasks
}

/// The file in a run directory where [`run_task`] records why the run failed.
pub const ERROR_FILE: &str = "error.txt";

/// Run (or resume) task `index`: its chain's runs in order, skipping
/// finished ones and resuming an interrupted one ([`sweep::chain`]), with
/// `opts`' stop flag and progress (`opts.out` is not used). A failure
/// other than a stop is recorded in the failed run's [`ERROR_FILE`] for
/// [`status`]. Returns each rate's summary.
///
/// # Errors
/// [`CampaignError::NoSuchTask`]; [`RunError::Stopped`] (as
/// [`CampaignError::Run`]) when stopped with a checkpoint: run the task
/// again to continue; any run's failure.
pub fn run_task(
    campaign: &Campaign,
    index: usize,
    opts: &RunOptions,
) -> Result<Vec<(f64, Value)>, CampaignError> {
    let tasks = plan(campaign);
    let task = tasks.get(index).ok_or(CampaignError::NoSuchTask {
        index,
        count: tasks.len(),
    })?;
    let chain = campaign
        .chains
        .iter()
        .find(|c| c.phi == task.phi)
        .ok_or_else(|| format!("no chain of phi {}", task.phi))?;
    let base = campaign.config(chain, &chain.rates[0], task.replica);
    for dir in &task.dirs {
        let _ = fs::remove_file(dir.join(ERROR_FILE));
    }
    match sweep::chain(&base, chain.phi, &Campaign::links(chain), &task.root, opts) {
        Ok(rows) => Ok(rows),
        Err(e) => {
            if let RunError::Failed(message) = &e
                && let Some(dir) = task.dirs.iter().find(|d| !d.join("summary.json").exists())
                && dir.is_dir()
            {
                let _ = write_atomic(&dir.join(ERROR_FILE), |w| writeln!(w, "{message}"));
            }
            Err(e.into())
        }
    }
}

/// Where one run of the campaign stands.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum RunState {
    /// Finished: `summary.json` is there.
    Done,
    /// A live process holds the directory's lock and wrote a checkpoint
    /// within the stall time.
    Running {
        /// Steps at the last checkpoint (0 before the first).
        step: u64,
        /// Steps of the whole run.
        total: u64,
        /// The holder as the lock file names it (`host pid start boot`).
        holder: String,
    },
    /// Started, not finished, and not progressing: no process holds the
    /// lock (killed, timed out, waiting for a requeue: a task run resumes
    /// it), or one holds it without a checkpoint for longer than the stall
    /// time (hung, or a lost node whose lock the file server still keeps).
    Stalled {
        /// Steps at the last checkpoint.
        step: u64,
        /// Steps of the whole run.
        total: u64,
        /// Whether a process still holds the lock.
        locked: bool,
        /// Seconds since the last checkpoint (or `run.json`) was written.
        idle_seconds: u64,
    },
    /// The last task run recorded an error here ([`ERROR_FILE`]).
    Failed {
        /// The recorded message.
        message: String,
    },
    /// Nothing there yet.
    NotStarted,
}

impl fmt::Display for RunState {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RunState::Done => write!(f, "done"),
            RunState::Running {
                step,
                total,
                holder,
            } => write!(f, "running (step {step} of {total}, {holder})"),
            RunState::Stalled {
                step,
                total,
                locked,
                idle_seconds,
            } => write!(
                f,
                "stalled (step {step} of {total}, {}, no checkpoint for {idle_seconds} s)",
                if *locked { "locked" } else { "not locked" }
            ),
            RunState::Failed { message } => write!(f, "failed ({message})"),
            RunState::NotStarted => write!(f, "not started"),
        }
    }
}

/// One run's place in [`status`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunStatus {
    /// The task it belongs to.
    pub task: usize,
    /// Packing fraction.
    pub phi: f64,
    /// Shear rate.
    pub rate: f64,
    /// Seed of its replica.
    pub seed: u64,
    /// The run directory.
    pub dir: PathBuf,
    /// Where it stands.
    pub state: RunState,
}

/// What a checkpoint says of progress.
#[derive(Deserialize)]
struct Progress {
    step: u64,
    config: RunConfig,
}

/// Whether a process holds the directory's lock, and who (as the lock
/// file names it). A shared `flock` probe, released at once: it never
/// creates the lock file, and it conflicts with a starting run's exclusive
/// lock only for the microseconds it is held.
fn lock_holder(dir: &Path) -> Option<String> {
    let path = dir.join(".lock");
    let file = fs::File::open(&path).ok()?;
    match file.try_lock_shared() {
        Ok(()) => {
            let _ = file.unlock();
            None
        }
        Err(fs::TryLockError::WouldBlock) => Some(
            fs::read_to_string(&path)
                .map(|s| s.trim().to_string())
                .unwrap_or_default(),
        ),
        Err(fs::TryLockError::Error(_)) => None,
    }
}

/// Where the run in `dir` stands; `stall` is the time without a new
/// checkpoint after which a locked run counts as stalled.
pub fn run_state(dir: &Path, stall: Duration) -> RunState {
    if dir.join("summary.json").exists() {
        return RunState::Done;
    }
    let holder = lock_holder(dir);
    let ck = dir.join("checkpoint.json");
    let run = dir.join("run.json");
    let (step, total) = read_json::<Progress>(&ck)
        .ok()
        .map(|p| {
            let total = crate::Schedule::new(&p.config).map_or(0, |s| s.total);
            (p.step, total)
        })
        .or_else(|| {
            let v: Value = read_json(&run).ok()?;
            let config: RunConfig = serde_json::from_value(v["config"].clone()).ok()?;
            Some((0, crate::Schedule::new(&config).map_or(0, |s| s.total)))
        })
        .unwrap_or((0, 0));
    let modified = [&ck, &run]
        .iter()
        .filter_map(|p| fs::metadata(p).and_then(|m| m.modified()).ok())
        .max();
    let idle = modified
        .and_then(|m| SystemTime::now().duration_since(m).ok())
        .unwrap_or_default();
    match holder {
        Some(holder) if modified.is_none() || idle <= stall => RunState::Running {
            step,
            total,
            holder,
        },
        Some(_) => RunState::Stalled {
            step,
            total,
            locked: true,
            idle_seconds: idle.as_secs(),
        },
        None => {
            if let Ok(message) = fs::read_to_string(dir.join(ERROR_FILE)) {
                return RunState::Failed {
                    message: message.trim().to_string(),
                };
            }
            if modified.is_none() {
                RunState::NotStarted
            } else {
                RunState::Stalled {
                    step,
                    total,
                    locked: false,
                    idle_seconds: idle.as_secs(),
                }
            }
        }
    }
}

/// Every run of the campaign with its [`RunState`], task by task in plan
/// order, each task's runs in running order.
pub fn status(campaign: &Campaign, stall: Duration) -> Vec<RunStatus> {
    let mut rows = Vec::new();
    for task in plan(campaign) {
        let chain = campaign.chains.iter().find(|c| c.phi == task.phi);
        let rates = chain
            .map(|c| sweep::chain_order(&Campaign::links(c)))
            .unwrap_or_default();
        for (dir, link) in task.dirs.iter().zip(rates) {
            rows.push(RunStatus {
                task: task.index,
                phi: task.phi,
                rate: link.rate,
                seed: task.seed,
                dir: dir.clone(),
                state: run_state(dir, stall),
            });
        }
    }
    rows
}

/// Path relative to the output root, for the tables (so that a moved
/// campaign tabulates the same).
fn relative(campaign: &Campaign, p: &Path) -> String {
    p.strip_prefix(&campaign.out)
        .unwrap_or(p)
        .display()
        .to_string()
}

/// Collect a finished campaign: for every rate of every chain, [`merge::merge`]
/// its `R` replicas into [`Campaign::merged_dir`] (`R >= 2`) or read the
/// single run's `summary.json` (`R = 1`); then `campaign.csv` (one row per
/// rate, the columns of `sweep.csv`), the power laws against the rate per
/// `phi` with their plots (the sweep's), and `campaign.json` (every rate's
/// summary and the power laws) in the output root. Returns `campaign.json`.
///
/// The result does not depend on the order in which the tasks ran nor on
/// their thread counts: every run's bits are independent of both, and the
/// merge pools replicas in seed order.
///
/// # Errors
/// [`CampaignError::Unfinished`] naming the first run that is not done; a
/// failed merge or write.
pub fn collect(campaign: &Campaign) -> Result<Value, CampaignError> {
    let tasks = plan(campaign);
    for task in &tasks {
        for dir in &task.dirs {
            let state = run_state(dir, Duration::from_secs(u64::MAX / 4));
            if state != RunState::Done {
                return Err(CampaignError::Unfinished {
                    dir: dir.display().to_string(),
                    state,
                });
            }
        }
    }
    let mut rows = Vec::new();
    let mut runs = Vec::new();
    for chain in &campaign.chains {
        for link in sweep::chain_order(&Campaign::links(chain)) {
            let dirs: Vec<PathBuf> = tasks
                .iter()
                .filter(|t| t.phi == chain.phi)
                .map(|t| sweep::run_dir(&t.root, chain.phi, link.rate))
                .collect();
            let (summary, merged) = if dirs.len() >= 2 {
                let out = campaign.merged_dir(chain.phi, link.rate);
                let merged = merge::merge(&dirs, &out)?;
                let value = serde_json::to_value(&merged).map_err(|e| e.to_string())?;
                (value, Some(relative(campaign, &out)))
            } else {
                (read_json::<Value>(&dirs[0].join("summary.json"))?, None)
            };
            runs.push(json!({
                "phi": chain.phi,
                "rate": link.rate,
                "strain": link.strain,
                "transient": link.transient,
                "replicas": dirs.len(),
                "dirs": dirs.iter().map(|d| relative(campaign, d)).collect::<Vec<_>>(),
                "merged": merged,
                "summary": summary,
            }));
            rows.push((chain.phi, link.rate, summary));
        }
    }
    sweep::write_table(&campaign.out.join("campaign.csv"), &rows)?;
    let fits = sweep::power_laws(&campaign.out, &rows)?;
    let result = json!({ "replicas": campaign.replicas, "runs": runs, "power_laws": fits });
    write_json(&campaign.out.join("campaign.json"), &result)?;
    Ok(result)
}

/// Seconds in a Slurm time limit (`MM`, `MM:SS`, `HH:MM:SS`, `D-HH`,
/// `D-HH:MM`, `D-HH:MM:SS`), or `None` when it is not one.
pub fn parse_slurm_time(t: &str) -> Option<u64> {
    let num = |s: &str| -> Option<u64> {
        (!s.is_empty() && s.bytes().all(|b| b.is_ascii_digit()))
            .then(|| s.parse().ok())
            .flatten()
    };
    let (days, rest) = match t.split_once('-') {
        Some((d, rest)) => (Some(num(d)?), rest),
        None => (None, t),
    };
    let parts: Vec<u64> = rest.split(':').map(num).collect::<Option<_>>()?;
    let secs = match (days, parts.as_slice()) {
        (None, [m]) => m * 60,
        (None, [m, s]) => m * 60 + s,
        (None, [h, m, s]) => h * 3600 + m * 60 + s,
        (Some(d), [h]) => d * 86400 + h * 3600,
        (Some(d), [h, m]) => d * 86400 + h * 3600 + m * 60,
        (Some(d), [h, m, s]) => d * 86400 + h * 3600 + m * 60 + s,
        _ => return None,
    };
    (secs > 0).then_some(secs)
}

/// The Slurm array script of the campaign (`campaign.sbatch`): one array
/// task per [`plan`] task, the time limit, SIGTERM `signal_lead` seconds
/// before it to the batch shell, which forwards it to `jam campaign task`
/// (a checkpoint, then exit) and requeues its own array task with
/// `scontrol requeue`; `--requeue` also lets Slurm requeue a task lost
/// with its node. A task killed at its time limit is *not* requeued by
/// Slurm (`--requeue` covers node failures and pre-emption, not
/// TIMEOUT): the trap is what carries a chain over the limit. Logs go to
/// `OUT/slurm/task-INDEX.log` (appended on every requeue).
///
/// `jam` is the program the script runs (an absolute path, normally the
/// planning binary).
///
/// # Errors
/// The campaign has no `[slurm]` table.
pub fn sbatch_script(campaign: &Campaign, jam: &Path) -> Result<String, CampaignError> {
    let slurm = campaign
        .slurm
        .as_ref()
        .ok_or_else(|| CampaignError::Invalid {
            path: campaign.file.display().to_string(),
            message: "no [slurm] table: give at least time = \"HH:MM:SS\"".into(),
        })?;
    let tasks = plan(campaign).len();
    let q = |p: &Path| shell_quote(&p.display().to_string());
    let logs = campaign.out.join("slurm");
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!(
        "# Generated by `jam campaign plan {}`: one array task per chain and replica.\n",
        campaign.file.display()
    ));
    let name = slurm.job_name.as_deref().unwrap_or("jam-campaign");
    s.push_str(&format!("#SBATCH --job-name={name}\n"));
    s.push_str(&format!("#SBATCH --array=0-{}\n", tasks - 1));
    s.push_str(&format!("#SBATCH --time={}\n", slurm.time));
    s.push_str(&format!(
        "#SBATCH --cpus-per-task={}\n",
        slurm.cpus_per_task
    ));
    if let Some(p) = &slurm.partition {
        s.push_str(&format!("#SBATCH --partition={p}\n"));
    }
    s.push_str("#SBATCH --requeue\n");
    s.push_str(&format!("#SBATCH --signal=B:TERM@{}\n", slurm.signal_lead));
    s.push_str("#SBATCH --open-mode=append\n");
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        logs.join("task-%a.log").display()
    ));
    let threads = campaign
        .run
        .threads
        .map_or("${SLURM_CPUS_PER_TASK:-1}".to_string(), |t| t.to_string());
    s.push_str(&format!(
        r#"
jam={jam}
campaign={file}
task="$SLURM_ARRAY_TASK_ID"
echo "task $task: start $(date -u +%FT%TZ) on $(hostname), job ${{SLURM_ARRAY_JOB_ID}}_${{task}}, restart ${{SLURM_RESTART_COUNT:-0}}"
# SIGTERM before the time limit (--signal=B:TERM): jam checkpoints and
# exits, then this array task requeues itself (Slurm does not requeue a
# task killed at its limit). Requeue ARRAYID_TASK, not SLURM_JOB_ID: one
# task's SLURM_JOB_ID is the array's own id, which names every task.
stopped=0
trap 'stopped=1; kill -TERM "$pid" 2>/dev/null' TERM
"$jam" campaign task "$campaign" "$task" --threads {threads} &
pid=$!
wait "$pid"
rc=$?
if [ "$stopped" = 1 ]; then
    wait "$pid"
    rc=$?
    echo "task $task: stopped with a checkpoint (exit $rc) at $(date -u +%FT%TZ); requeueing"
    scontrol requeue "${{SLURM_ARRAY_JOB_ID}}_${{task}}"
    exit 0
fi
echo "task $task: exit $rc at $(date -u +%FT%TZ)"
exit "$rc"
"#,
        jam = q(jam),
        file = q(&campaign.file),
    ));
    Ok(s)
}

/// `'text'` with every `'` escaped, for a shell word.
fn shell_quote(text: &str) -> String {
    format!("'{}'", text.replace('\'', r"'\''"))
}

/// Write [`sbatch_script`] to `OUT/campaign.sbatch` (creating `OUT` and
/// `OUT/slurm` for the logs) and return its path.
///
/// # Errors
/// As [`sbatch_script`]; a directory or the file cannot be written.
pub fn write_sbatch(campaign: &Campaign, jam: &Path) -> Result<PathBuf, CampaignError> {
    let script = sbatch_script(campaign, jam)?;
    let logs = campaign.out.join("slurm");
    fs::create_dir_all(&logs).map_err(|e| format!("cannot create {}: {e}", logs.display()))?;
    let path = campaign.out.join("campaign.sbatch");
    write_atomic(&path, |w| w.write_all(script.as_bytes()))?;
    Ok(path)
}
