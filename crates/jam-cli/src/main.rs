//! `jam`: sheared runs, sweeps, analysis of frames, fits and benchmarks.
//!
//! Every error is one line on stderr and a non-zero exit (2 for bad usage,
//! 1 for everything else); see `docs/cli.md`.

mod analyze;
mod bench;
mod campaign;
mod control;
mod fitcmd;

use jam_run::{RunConfig, run, sweep};

use std::path::PathBuf;
use std::process::ExitCode;

use clap::builder::PossibleValuesParser;
use clap::{Args, Parser, Subcommand};
use jam_integrate::STEPPER_NAMES;

#[derive(Parser)]
#[command(
    name = "jam",
    version,
    about = "Athermal shear-driven jamming of frictionless disks in 2D"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One sheared run: statics, correlations, fits, plots, checkpoints.
    Run(RunArgs),
    /// A chain of runs from the largest rate to the smallest, then power-law fits.
    Sweep(SweepArgs),
    /// Statics (and correlations) of extended-XYZ frames.
    Analyze(AnalyzeCli),
    /// Fit a correlation function from a CSV file.
    Fit(FitCli),
    /// Time steps in a sheared steady state and print one JSON line.
    Bench(BenchCli),
    /// Merge finished replicas of one state point: pooled correlations, fit
    /// and statics with errors from the spread between replicas.
    Merge(MergeCli),
    /// A campaign from one TOML file, as a Slurm job array: plan, task,
    /// status, collect (docs/cluster.md).
    Campaign(campaign::CampaignCli),
}

/// The physics and measurement parameters shared by run and sweep.
#[derive(Args, Clone)]
struct Physics {
    /// Number of particles.
    #[arg(long, default_value_t = RunConfig::default().n)]
    n: usize,
    /// Big-to-small diameter ratio.
    #[arg(long, default_value_t = RunConfig::default().ratio)]
    ratio: f64,
    /// Time step (units of t0).
    #[arg(long, default_value_t = RunConfig::default().dt)]
    dt: f64,
    /// Integrator.
    #[arg(long, default_value_t = RunConfig::default().integrator,
          value_parser = PossibleValuesParser::new(STEPPER_NAMES))]
    integrator: String,
    /// Seed of the random start.
    #[arg(long, default_value_t = RunConfig::default().seed)]
    seed: u64,
    /// Transient before sampling (strain units; time units at zero rate).
    #[arg(long, default_value_t = RunConfig::default().transient)]
    transient: f64,
    /// Total strain of the run, transient included.
    #[arg(long, default_value_t = RunConfig::default().strain)]
    strain: f64,
    /// Strain between samples of the statics.
    #[arg(long, default_value_t = RunConfig::default().sample_every)]
    sample_every: f64,
    /// Strain between line-correlation frames (g_x, g_y, g). The default
    /// is below the measured decorrelation strain of g(x) at every rate
    /// measured (docs/analysis.md, "Correlation frames: how often").
    #[arg(long, default_value_t = RunConfig::default().corr_every)]
    corr_every: f64,
    /// Strain between window frames (C_rot, C_div); each costs ~85 Heun
    /// steps at N = 4096, so the default keeps that to ~17 % at 1e-3.
    #[arg(long, default_value_t = jam_run::DEFAULT_WINDOW_EVERY)]
    window_every: f64,
    /// Strain between frames written to frames.xyz (0: none).
    #[arg(long, default_value_t = RunConfig::default().frames_every)]
    frames_every: f64,
    /// Strain between checkpoints.
    #[arg(long, default_value_t = RunConfig::default().checkpoint_every)]
    checkpoint_every: f64,
    /// Largest box side of the correlation grid.
    #[arg(long, default_value_t = RunConfig::default().grid_h)]
    grid_h: f64,
    /// Window centres per side (m x m windows).
    #[arg(long, default_value_t = RunConfig::default().centres)]
    centres: usize,
    /// Neighbour-list skin.
    #[arg(long, default_value_t = RunConfig::default().skin)]
    skin: f64,
    /// Start from the last frame of this extended-XYZ file.
    #[arg(long)]
    from: Option<PathBuf>,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Args)]
struct RunArgs {
    #[command(flatten)]
    physics: Physics,
    /// Packing fraction.
    #[arg(long, default_value_t = RunConfig::default().phi)]
    phi: f64,
    /// Shear rate gammadot.
    #[arg(long, default_value_t = RunConfig::default().rate, allow_hyphen_values = true)]
    rate: f64,
    /// Output directory (default: `runs/run-<unix time>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the run in this directory from its checkpoint.
    #[arg(long, conflicts_with = "out")]
    resume: Option<PathBuf>,
    /// Stop with a checkpoint after this many steps (for tests of resuming).
    #[arg(long, hide = true)]
    stop_after: Option<u64>,
}

#[derive(Args)]
struct SweepArgs {
    #[command(flatten)]
    physics: Physics,
    /// Packing fractions, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "0.8433")]
    phis: Vec<f64>,
    /// Shear rates, comma separated (run from the largest to the smallest).
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_hyphen_values = true
    )]
    rates: Vec<f64>,
    /// Output directory of the sweep.
    #[arg(long, default_value = "sweep")]
    out: PathBuf,
}

#[derive(Args)]
struct AnalyzeCli {
    /// Extended-XYZ files, LAMMPS dumps or GSD files (every frame is
    /// analysed; the format is told from the content).
    #[arg(required = true)]
    files: Vec<PathBuf>,
    /// Print a JSON array instead of CSV.
    #[arg(long)]
    json: bool,
    /// Pooled line correlations of frames with velocities (corr.csv).
    #[arg(long)]
    corr: bool,
    /// Pooled window correlations of frames with velocities (windows.csv).
    #[arg(long)]
    windows: bool,
    /// Largest box side of the correlation grid.
    #[arg(long, default_value_t = 0.5)]
    grid_h: f64,
    /// Window centres per side.
    #[arg(long, default_value_t = 16)]
    centres: usize,
    /// Directory for corr.csv and windows.csv (default: current directory).
    #[arg(long)]
    out: Option<PathBuf>,
    /// LAMMPS dumps and GSD files: the strain at timestep 0. With
    /// --strain-per-step, each frame's strain is strain0 + strain-per-step *
    /// timestep (checked against the box tilt); without, offset / L.
    #[arg(long, requires = "strain_per_step")]
    strain0: Option<f64>,
    /// LAMMPS dumps and GSD files: the strain added per timestep (rate * dt).
    #[arg(long, requires = "strain0")]
    strain_per_step: Option<f64>,
    /// LAMMPS dumps and GSD files: the shear rate their velocities were
    /// taken at; the affine flow is subtracted from them for --corr and
    /// --windows (0: the velocities are the nonaffine ones).
    #[arg(long, default_value_t = 0.0)]
    rate: f64,
}

#[derive(Args)]
struct FitCli {
    /// CSV with a column x, the value column and optionally sigma.
    file: PathBuf,
    /// Value column.
    #[arg(long, default_value = "g")]
    column: String,
    /// Box side L (needed by exp2, exp1 and auto).
    #[arg(long = "L")]
    l: Option<f64>,
    /// exp2, exp1 or auto (the paper's protocol) for a correlation;
    /// power for `y = c x^a` (e.g. a length against the rate; x need not
    /// be sorted, sigma optional).
    #[arg(long, default_value = "auto")]
    model: String,
    /// Fit range LO:HI (default 2:L/2; for power, every point).
    #[arg(long)]
    range: Option<String>,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

#[derive(Args)]
struct BenchCli {
    /// Number of particles.
    #[arg(long, default_value_t = 65536)]
    n: usize,
    /// Integrator.
    #[arg(long, default_value = "euler", value_parser = PossibleValuesParser::new(STEPPER_NAMES))]
    integrator: String,
    /// Threads.
    #[arg(long, default_value_t = 1)]
    threads: usize,
    /// Timed steps.
    #[arg(long, default_value_t = 2000)]
    steps: u64,
    /// Untimed steps before the timed ones (the LAMMPS peer script's default).
    #[arg(long, default_value_t = bench::DEFAULT_WARM_UP)]
    warm_up: u64,
    /// Shear rate (negative: shear the other way).
    #[arg(long, default_value_t = 1e-4, allow_hyphen_values = true)]
    rate: f64,
    /// Neighbour-list skin.
    #[arg(long, default_value_t = 0.3)]
    skin: f64,
    /// Load the sheared state from this extended-XYZ file.
    #[arg(long)]
    from: Option<PathBuf>,
    /// Save the prepared sheared state to this extended-XYZ file.
    #[arg(long)]
    save: Option<PathBuf>,
}

#[derive(Args)]
struct MergeCli {
    /// Output directory of the merge (created; must not hold a run).
    out: PathBuf,
    /// Run directories of the replicas (finished runs of one state point, at least 2).
    #[arg(required = true, num_args = 1..)]
    dirs: Vec<PathBuf>,
}

fn config(p: &Physics, phi: f64, rate: f64) -> RunConfig {
    RunConfig {
        n: p.n,
        phi,
        ratio: p.ratio,
        rate,
        dt: p.dt,
        integrator: p.integrator.clone(),
        seed: p.seed,
        transient: p.transient,
        strain: p.strain,
        sample_every: p.sample_every,
        corr_every: p.corr_every,
        window_every: Some(p.window_every),
        frames_every: p.frames_every,
        checkpoint_every: p.checkpoint_every,
        grid_h: p.grid_h,
        centres: p.centres,
        skin: p.skin,
        from: p.from.as_ref().map(|f| f.display().to_string()),
    }
}

fn with_threads<T>(
    threads: Option<usize>,
    f: impl FnOnce() -> Result<T, String> + Send,
) -> Result<T, String>
where
    T: Send,
{
    match threads {
        Some(0) => Err("--threads must be at least 1".into()),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t)
            .build()
            .map_err(|e| format!("cannot start {t} threads: {e}"))?
            .install(f),
        // An explicit pool even by default: rayon loops called from outside
        // a pool allocate now and then, and the step loop must not.
        None => rayon::ThreadPoolBuilder::new()
            .build()
            .map_err(|e| format!("cannot start the thread pool: {e}"))?
            .install(f),
    }
}

fn pretty(v: &serde_json::Value) -> String {
    serde_json::to_string_pretty(v).unwrap_or_default()
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    let result: Result<String, String> = match cli.command {
        Command::Run(a) => {
            let out = a.resume.clone().or(a.out.clone()).unwrap_or_else(|| {
                let t = std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_secs())
                    .unwrap_or(0);
                PathBuf::from(format!("runs/run-{t}"))
            });
            let cfg = config(&a.physics, a.phi, a.rate);
            control::run_options(out.clone(), a.physics.quiet, a.stop_after).and_then(|opts| {
                with_threads(a.physics.threads, || {
                    if a.resume.is_some() {
                        run::resume(&opts)
                    } else {
                        run::start(cfg, &opts)
                    }
                    .map_err(|e| e.to_string())
                })
                .and_then(|s| serde_json::to_value(&s).map_err(|e| e.to_string()))
                .map(|s| format!("{}\nresults in {}", pretty(&s), out.display()))
            })
        }
        Command::Sweep(a) => {
            let cfg = config(&a.physics, a.phis[0], a.rates[0]);
            control::run_options(a.out.clone(), a.physics.quiet, None).and_then(|opts| {
                with_threads(a.physics.threads, || {
                    sweep::sweep(&cfg, &a.phis, &a.rates, &opts).map_err(|e| e.to_string())
                })
                .map(|s| format!("{}\nresults in {}", pretty(&s), a.out.display()))
            })
        }
        Command::Analyze(a) => analyze::analyze(&analyze::AnalyzeArgs {
            files: a.files,
            json: a.json,
            corr: a.corr,
            windows: a.windows,
            grid_h: a.grid_h,
            centres: a.centres,
            out: a.out,
            dump: jam_core::lammps::DumpOptions {
                strain: a
                    .strain0
                    .zip(a.strain_per_step)
                    .map(|(at_step_zero, per_step)| jam_core::lammps::DumpStrain {
                        at_step_zero,
                        per_step,
                    }),
                shear_rate: a.rate,
            },
        }),
        Command::Fit(a) => {
            let range = match a.range.as_deref().map(parse_range).transpose() {
                Ok(r) => r,
                Err(e) => return fail(&e),
            };
            fitcmd::fit_file(&a.file, &a.column, a.l, &a.model, range)
                .map(|v| if a.json { v.to_string() } else { pretty(&v) })
        }
        Command::Bench(a) => bench::run_bench(&bench::BenchArgs {
            n: a.n,
            integrator: a.integrator,
            threads: a.threads,
            steps: a.steps,
            warm_up: Some(a.warm_up),
            rate: a.rate,
            from: a.from,
            skin: a.skin,
            save: a.save,
        })
        .map(|v| v.to_string()),
        Command::Merge(a) => jam_run::merge::merge(&a.dirs, &a.out)
            .map_err(|e| e.to_string())
            .and_then(|s| serde_json::to_value(&s).map_err(|e| e.to_string()))
            .map(|s| format!("{}\nresults in {}", pretty(&s), a.out.display())),
        Command::Campaign(a) => campaign::campaign(a),
    };
    match result {
        Ok(text) => {
            println!("{text}");
            ExitCode::SUCCESS
        }
        Err(e) => fail(&e),
    }
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| format!("--range must be LO:HI, got {s}"))?;
    let p = |v: &str| {
        v.trim()
            .parse::<f64>()
            .map_err(|_| format!("--range must be LO:HI with numbers, got {s}"))
    };
    Ok((p(lo)?, p(hi)?))
}

fn fail(e: &str) -> ExitCode {
    eprintln!("jam: {}", e.lines().next().unwrap_or(e));
    ExitCode::FAILURE
}
