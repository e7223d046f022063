//! A research code's run, in under 30 lines of code: a custom pair law
//! (Hertzian contacts), a custom observable (the mean nonaffine speed
//! `<|F_i|>/k_d`, docs/model.md "Observables") sampled beside the statics,
//! checkpoints, a stop and a bit-exact resume, and the typed summary.
//!
//!     cargo run --release --example library_run

use jam::core::PairLaw;
use jam::integrate::{Frame, ObserverError};
use jam::run::{Observable, Run, RunConfig, RunError};

#[derive(Clone)]
struct Hertz;
impl PairLaw for Hertz {
    fn cutoff(&self, d: f64) -> f64 {
        d
    }
    fn force(&self, r: f64, d: f64) -> f64 {
        (1.0 - r / d).powf(1.5) / d
    }
    fn energy(&self, r: f64, d: f64) -> f64 {
        0.4 * (1.0 - r / d).powf(2.5)
    }
}

struct MeanNonaffineSpeed;
impl Observable for MeanNonaffineSpeed {
    fn name(&self) -> &str {
        "mean_nonaffine_speed"
    }
    fn measure(&mut self, f: &Frame<'_>) -> Result<f64, ObserverError> {
        Ok(f.forces.iter().map(|x| x.length()).sum::<f64>() / (f.k_d * f.forces.len() as f64))
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("jam-library-run-{}", std::process::id()));
    let config = RunConfig {
        n: 1024,
        strain: 1.5,
        transient: 0.5,
        ..RunConfig::default()
    };
    let run = || {
        Run::new(config.clone(), &dir)
            .with_law(Hertz)
            .observe(MeanNonaffineSpeed)
    };
    let mut first = run();
    first.options.stop_after = Some(2000); // as a SIGTERM would: a checkpoint, then stop
    match first.start_or_resume() {
        Err(RunError::Stopped { step, .. }) => println!("stopped at step {step}"),
        other => return Err(format!("expected a stop, got {other:?}").into()),
    }
    let summary = run().start_or_resume()?; // bit for bit the uninterrupted run
    println!("p = {:?} +- {:?}", summary.p.mean, summary.p.error);
    println!(
        "<|dv|> = {:?}",
        summary.observables["mean_nonaffine_speed"].mean
    );
    println!(
        "xi = {:?} +- {:?} ({:?})",
        summary.fit.xi, summary.fit.xi_error, summary.fit.model
    );
    Ok(std::fs::remove_dir_all(&dir)?)
}
