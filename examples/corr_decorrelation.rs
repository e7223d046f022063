//! How many independent correlation frames a strain unit holds: the
//! integrated autocorrelation time, in strain, of per-frame estimates of
//! `g(x)` (averaged over several ranges of `x`) and of `C_rot`, `C_div` at
//! large `r` (docs/analysis.md, "Correlation frames: how often").
//!
//! The rates run as a chain from the largest down, each from the previous
//! rate's last configuration, with a transient before its frames are taken.
//! Line-correlation frames are taken every `line_every` strain and window
//! frames every `window_every` strain; for each series the output gives
//! `tau_int` in frames (Sokal's window, `jam_fit::integrated_autocorrelation_time`),
//! the strain per independent frame `2 tau_int d_gamma`, and the same for the
//! series thinned to coarser intervals (every 2nd, 5th, ... frame), so that
//! the gain of a shorter interval is read off one trajectory.
//!
//! ```text
//! cargo run --release --example corr_decorrelation -- \
//!     N RATES TRANSIENT STRAINS LINE_EVERY WINDOW_EVERY [INTEGRATOR DT]
//! cargo run --release --example corr_decorrelation -- \
//!     4096 1e-3,1e-4,1e-5 2,1,0.5 20,5,2 0.002,0.001,0.0005 0.01,0.005,0.0025
//! ```
//! (one value per rate in each list; the CSV goes to stdout.)

use jam::core::{Bidisperse, DVec2, Harmonic, Request, VerletList};
use jam::corr::{Centres, GridSpec, LineCorrelator, WindowCorrelator, WindowSpec};
use jam::fit::integrated_autocorrelation_time;
use jam::integrate::{
    Frame, NoObserver, Observer, ObserverError, ShearDriver, ShearParams, relax_overlaps,
    stepper_by_name,
};

/// The ranges of `x` over which one frame's `g(x)` is averaged.
const X_RANGES: [(f64, f64); 4] = [(0.5, 2.0), (2.0, 5.0), (5.0, 10.0), (10.0, 20.0)];
/// Thinning factors: the series read every k-th frame.
const THIN: [usize; 6] = [1, 2, 5, 10, 20, 50];

/// Per-frame series of the line correlations and of the windows.
struct Series {
    line: LineCorrelator,
    windows: WindowCorrelator,
    /// One vector per x range.
    g: Vec<Vec<f64>>,
    /// `C_rot` and `C_div` averaged over annuli with `r >= L/4`.
    rot: Vec<f64>,
    div: Vec<f64>,
    line_due: bool,
    window_due: bool,
}

impl Observer for Series {
    fn request(&self) -> Request {
        Request::FORCES
    }

    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let dv: Vec<DVec2> = f.forces.iter().map(|&x| x / f.k_d).collect();
        if self.line_due {
            let lc = self.line.frame(f.positions, &dv, &f.bx)?.result()?;
            for (k, &(lo, hi)) in X_RANGES.iter().enumerate() {
                let vals: Vec<f64> =
                    lc.x.iter()
                        .zip(&lc.g)
                        .filter(|(x, g)| **x >= lo && **x < hi && g.is_finite())
                        .map(|(_, g)| *g)
                        .collect();
                if !vals.is_empty() {
                    self.g[k].push(vals.iter().sum::<f64>() / vals.len() as f64);
                }
            }
        }
        if self.window_due {
            let w = self.windows.frame(f.positions, &dv, &f.bx)?.result()?;
            let quarter = 0.25 * f.bx.length;
            let large: Vec<usize> = (0..w.r.len()).filter(|&k| w.r[k] >= quarter).collect();
            let mean = |v: &[f64]| large.iter().map(|&k| v[k]).sum::<f64>() / large.len() as f64;
            self.rot.push(mean(&w.c_rot));
            self.div.push(mean(&w.c_div));
        }
        Ok(())
    }
}

/// One CSV row per thinning: strain per independent frame and frames per strain.
fn report(rate: f64, n: usize, name: &str, series: &[f64], d_gamma: f64) {
    for &k in &THIN {
        let thinned: Vec<f64> = series.iter().step_by(k).copied().collect();
        let Some((tau, m)) = integrated_autocorrelation_time(&thinned) else {
            continue;
        };
        let len = thinned.len() as f64;
        // Sokal's variance of the estimate: var(tau) ~ 2 (2M + 1) tau^2 / n.
        let tau_err = tau * (2.0 * (2.0 * m as f64 + 1.0) / len).sqrt();
        let interval = d_gamma * k as f64;
        let per_independent = 2.0 * tau * interval;
        println!(
            "{rate:e},{n},{name},{interval},{},{tau:.4},{tau_err:.4},{m},{per_independent:.6},{:.3}",
            thinned.len(),
            1.0 / per_independent
        );
    }
}

fn list(arg: Option<String>, what: &str) -> Result<Vec<f64>, Box<dyn std::error::Error>> {
    let text = arg.ok_or_else(|| format!("missing {what} (see the doc comment for the usage)"))?;
    Ok(text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| format!("{what}: {e}"))?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().ok_or("missing N")?.parse()?;
    let rates = list(args.next(), "RATES")?;
    let transients = list(args.next(), "TRANSIENT")?;
    let strains = list(args.next(), "STRAINS")?;
    let line_every = list(args.next(), "LINE_EVERY")?;
    let window_every = list(args.next(), "WINDOW_EVERY")?;
    let integrator = args.next().unwrap_or_else(|| "heun".into());
    let dt: f64 = args.next().map_or(Ok(0.2), |s| s.parse())?;
    for v in [&transients, &strains, &line_every, &window_every] {
        if v.len() != rates.len() {
            return Err("every list needs one value per rate".into());
        }
    }

    let (particles, bx) = Bidisperse::new(n, 0.8433).seed(1).build()?;
    let (particles, _) = relax_overlaps(
        particles,
        bx,
        Box::new(VerletList::new(Harmonic::default(), 0.3)?),
        dt,
        0.1,
        20_000,
    )?;
    let mut driver = ShearDriver::new(
        particles,
        bx,
        ShearParams::new(rates[0]).dt(dt),
        Box::new(VerletList::new(Harmonic::default(), 0.3)?),
        stepper_by_name(&integrator).ok_or("integrator: euler or heun")?,
    )?;
    println!(
        "rate,n,series,interval,frames,tau_int_frames,tau_int_error,window,strain_per_independent,independent_per_strain"
    );
    for (i, &rate) in rates.iter().enumerate() {
        driver.set_shear_rate(rate)?;
        let start = driver.strain();
        driver.run_to_strain(start + transients[i], 0, &mut NoObserver)?;
        let per_step = rate * dt;
        let k_line = (line_every[i] / per_step).round().max(1.0) as u64;
        let k_window = (window_every[i] / per_step).round().max(1.0) as u64;
        let mut series = Series {
            line: LineCorrelator::new(GridSpec::with_h_max(0.5)),
            windows: WindowCorrelator::new(WindowSpec {
                dr: 1.0,
                centres: Centres::Grid(16),
            })?,
            g: vec![Vec::new(); X_RANGES.len()],
            rot: Vec::new(),
            div: Vec::new(),
            line_due: false,
            window_due: false,
        };
        let steps = driver.steps_to_strain(driver.strain() + strains[i])?;
        let clock = std::time::Instant::now();
        for _ in 0..steps {
            driver.step_once()?;
            series.line_due = driver.step.is_multiple_of(k_line);
            series.window_due = driver.step.is_multiple_of(k_window);
            if series.line_due || series.window_due {
                driver.observe(&mut series)?;
            }
        }
        eprintln!(
            "rate {rate:e}: {steps} steps, {} line and {} window frames in {:.0} s",
            series.g[0].len(),
            series.rot.len(),
            clock.elapsed().as_secs_f64()
        );
        let d_line = k_line as f64 * per_step;
        let d_window = k_window as f64 * per_step;
        for (k, &(lo, hi)) in X_RANGES.iter().enumerate() {
            report(rate, n, &format!("g[{lo}-{hi})"), &series.g[k], d_line);
        }
        report(rate, n, "C_rot(r>=L/4)", &series.rot, d_window);
        report(rate, n, "C_div(r>=L/4)", &series.div, d_window);
    }
    Ok(())
}
