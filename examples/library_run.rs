//! A sampled, checkpointed, resumable run from the library (`jam::run`),
//! interrupted and resumed, then its summary read: what `jam run` does,
//! without the binary.
//!
//!     cargo run --release --example library_run

use jam::run::{RunConfig, RunError, RunOptions, resume, start};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("jam-library-run-{}", std::process::id()));
    let config = RunConfig {
        n: 1024,
        strain: 1.5,
        transient: 0.5,
        ..RunConfig::default()
    };
    let mut opts = RunOptions {
        out: dir.clone(),
        quiet: true,
        stop_after: Some(2000), // as a SIGTERM would: a checkpoint, then stop
    };
    match start(config, &opts) {
        Err(RunError::Stopped { step, .. }) => println!("stopped at step {step}"),
        other => return Err(format!("expected a stop, got {other:?}").into()),
    }
    opts.stop_after = None;
    let summary = resume(&opts)?; // bit for bit the uninterrupted run
    println!("p = {} +- {}", summary["p"]["mean"], summary["p"]["error"]);
    println!(
        "xi = {} +- {} ({})",
        summary["fit"]["xi"], summary["fit"]["xi_error"], summary["fit"]["model"]
    );
    std::fs::remove_dir_all(&dir)?;
    Ok(())
}
