//! `jam bench`: time the step loop in a sheared steady state.
//!
//! The state is prepared at the bench `N` (a random packing at
//! `phi = 0.8433` sheared to strain 0.5 at `gammadot = 1e-2` with Heun, then
//! 500 steps at the bench rate), or read from an extended-XYZ file. After a
//! warm-up ([`DEFAULT_WARM_UP`] steps unless given: the LAMMPS peer
//! script's, so that the two are timed alike), `steps` steps are timed inside a
//! rayon pool of `threads` threads. Peak memory is the process's peak
//! resident set (`VmHWM` of `/proc/self/status`), so it includes whatever
//! the preparation needed.

use std::path::PathBuf;

use jam_core::{Bidisperse, Harmonic, LeesEdwardsBox, Particles, VerletList};
use jam_integrate::{NoObserver, ShearDriver, ShearParams, stepper_by_name};
use serde_json::json;

/// Packing fraction of the benchmark state.
pub const BENCH_PHI: f64 = 0.8433;
/// Shear rate of the preparation shear.
pub const PREPARE_RATE: f64 = 1e-2;
/// Strain reached by the preparation shear.
pub const PREPARE_STRAIN: f64 = 0.5;
/// Steps at the bench rate after the preparation shear.
pub const SETTLE_STEPS: u64 = 500;
/// Time step of the relaxation steps from the random start.
pub const RELAX_DT: f64 = 0.02;
/// Relaxation steps from the random start.
pub const RELAX_STEPS: u64 = 200;
/// Untimed steps before the timed ones, unless given: those of the LAMMPS
/// peer script (`../shared/peers/lammps/measure --warm`). With 10x fewer,
/// two-thread figures at N = 16384 came out up to 25% lower and spread
/// more (the second vCPU and the spinning pool coming up to speed).
pub const DEFAULT_WARM_UP: u64 = 2000;
/// Time step of every benchmark run.
pub const BENCH_DT: f64 = 0.2;

/// Arguments of `jam bench`.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchArgs {
    /// Number of particles (ignored when `from` is given: the file decides).
    pub n: usize,
    /// `euler` or `heun`.
    pub integrator: String,
    /// Rayon threads (>= 1).
    pub threads: usize,
    /// Timed steps (>= 1).
    pub steps: u64,
    /// Untimed steps before them (default [`DEFAULT_WARM_UP`]).
    pub warm_up: Option<u64>,
    /// Shear rate of the timed run (default 1e-4).
    pub rate: f64,
    /// Start from the last frame of this extended-XYZ file instead of preparing.
    pub from: Option<PathBuf>,
    /// Neighbour-list skin (default 0.3).
    pub skin: f64,
    /// Write the prepared sheared state to this extended-XYZ file (for `from`).
    pub save: Option<PathBuf>,
}

impl Default for BenchArgs {
    fn default() -> Self {
        Self {
            n: 65_536,
            integrator: "euler".into(),
            threads: 1,
            steps: 2000,
            warm_up: None,
            rate: 1e-4,
            from: None,
            skin: 0.3,
            save: None,
        }
    }
}

fn driver_for(
    particles: Particles,
    bx: LeesEdwardsBox,
    rate: f64,
    skin: f64,
    integrator: &str,
    dt: f64,
) -> Result<ShearDriver, String> {
    let stepper = stepper_by_name(integrator)
        .ok_or_else(|| format!("unknown integrator {integrator:?}: use euler or heun"))?;
    let mut field = VerletList::new(Harmonic::default(), skin).map_err(|e| e.to_string())?;
    // As `jam run`: one simulation owning its threads polls between steps.
    field.spin_pool = true;
    ShearDriver::new(
        particles,
        bx,
        ShearParams::new(rate).dt(dt),
        Box::new(field),
        stepper,
    )
    .map_err(|e| e.to_string())
}

/// A sheared state at `n`: random packing (seed 1) at `phi = 0.8433`,
/// 200 Heun steps at `dt = 0.02` (the random start's deep overlaps are
/// unstable at `dt = 0.2`), Heun at `dt = 0.2` to strain 0.5 at
/// `gammadot = 1e-2`, then 500 steps at `rate`.
/// Returns the particles (memory order, possibly unwrapped) and the box.
///
/// # Errors
/// A message for bad parameters or an unstable run.
pub fn sheared_state(
    n: usize,
    rate: f64,
    skin: f64,
) -> Result<(Particles, LeesEdwardsBox), String> {
    let (p, bx) = Bidisperse::new(n, BENCH_PHI)
        .seed(1)
        .build()
        .map_err(|e| e.to_string())?;
    let mut d = driver_for(p, bx, PREPARE_RATE, skin, "heun", RELAX_DT)?;
    d.run_steps(RELAX_STEPS, 0, &mut NoObserver)
        .map_err(|e| e.to_string())?;
    let bx = d.current_box();
    let mut d = driver_for(d.particles, bx, PREPARE_RATE, skin, "heun", BENCH_DT)?;
    d.run_to_strain(PREPARE_STRAIN, 0, &mut NoObserver)
        .map_err(|e| e.to_string())?;
    d.set_shear_rate(rate).map_err(|e| e.to_string())?;
    d.run_steps(SETTLE_STEPS, 0, &mut NoObserver)
        .map_err(|e| e.to_string())?;
    let bx = d.current_box();
    Ok((d.particles, bx))
}

fn load(path: &std::path::Path) -> Result<(Particles, LeesEdwardsBox), String> {
    let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut frames = jam_core::read_frames(std::io::BufReader::new(file))
        .map_err(|e| format!("{}: {e}", path.display()))?;
    let frame = frames
        .pop()
        .ok_or_else(|| format!("{}: no frame", path.display()))?;
    Ok((
        frame.particles,
        LeesEdwardsBox::new(frame.length, frame.strain),
    ))
}

/// Peak resident set size of this process in bytes (`VmHWM`), if known.
pub fn peak_rss_bytes() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

/// Run the benchmark described by `args` and return its figures as JSON:
/// `n`, `threads`, `integrator`, `steps`, `seconds`, `particle_steps_per_s`,
/// `neighbour_rebuilds`, `peak_rss_bytes_per_particle` (and a few more).
///
/// # Errors
/// A message for bad arguments, an unreadable file or a failed run.
pub fn run_bench(args: &BenchArgs) -> Result<serde_json::Value, String> {
    if args.threads == 0 {
        return Err("threads must be >= 1".into());
    }
    if args.steps == 0 {
        return Err("steps must be >= 1".into());
    }
    if !args.rate.is_finite() {
        return Err(format!("rate must be finite, got {}", args.rate));
    }
    if !(args.skin.is_finite() && args.skin >= 0.0) {
        return Err(format!("skin must be finite and >= 0, got {}", args.skin));
    }
    if stepper_by_name(&args.integrator).is_none() {
        return Err(format!(
            "unknown integrator {:?}: use euler or heun",
            args.integrator
        ));
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .map_err(|e| e.to_string())?;
    pool.install(|| {
        let (particles, bx) = match &args.from {
            Some(path) => load(path)?,
            None => sheared_state(args.n, args.rate, args.skin)?,
        };
        if let Some(path) = &args.save {
            let mut frame = jam_core::XyzFrame::new(particles.clone(), bx.length, bx.strain);
            frame.shear_rate = args.rate;
            jam_run::files::write_atomic(path, |mut w| {
                jam_core::write_frame(&mut w, &frame).map_err(std::io::Error::other)
            })?;
        }
        let n = particles.len();
        let mut driver = driver_for(
            particles,
            bx,
            args.rate,
            args.skin,
            &args.integrator,
            BENCH_DT,
        )?;
        let warm_up = args.warm_up.unwrap_or(DEFAULT_WARM_UP);
        driver
            .run_steps(warm_up, 0, &mut NoObserver)
            .map_err(|e| e.to_string())?;
        let summary = driver
            .run_steps(args.steps, 0, &mut NoObserver)
            .map_err(|e| e.to_string())?;
        let particle_steps = n as f64 * args.steps as f64;
        let peak = peak_rss_bytes();
        Ok(json!({
            "n": n,
            "threads": args.threads,
            "integrator": args.integrator,
            "steps": args.steps,
            "warm_up_steps": warm_up,
            "seconds": summary.seconds,
            "particle_steps_per_s": particle_steps / summary.seconds,
            "force_evaluations_per_s": n as f64 * summary.force_evaluations as f64 / summary.seconds,
            "neighbour_rebuilds": summary.rebuilds,
            "rebuilds_per_1000_steps": 1000.0 * summary.rebuilds as f64 / args.steps as f64,
            // The step split into its builds and the rest (docs/performance.md,
            // "Where the lead comes from"), timed in this run.
            "rebuild_seconds": summary.build_seconds,
            "peak_rss_bytes_per_particle": peak.map(|b| b as f64 / n as f64),
            "phi": BENCH_PHI,
            "rate": args.rate,
            "dt": BENCH_DT,
            "skin": args.skin,
            "strain": driver.strain(),
        }))
    })
}
