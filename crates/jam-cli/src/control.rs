//! What the binary adds to a library run: SIGINT/SIGTERM set the run's stop
//! flag (a checkpoint, then exit), and a progress bar on a terminal.

use std::io::IsTerminal;
use std::sync::atomic::AtomicBool;
use std::sync::{Arc, Mutex};

use jam_run::{Progress, RunOptions};

/// Options for a run in `out`: the stop flag raised by SIGINT and SIGTERM,
/// and unless `quiet` (or stderr is not a terminal) a progress bar.
pub fn run_options(
    out: std::path::PathBuf,
    quiet: bool,
    stop_after: Option<u64>,
) -> Result<RunOptions, String> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| format!("cannot install signal handler: {e}"))?;
    }
    let progress = (!quiet && std::io::stderr().is_terminal()).then(|| {
        let bar: Mutex<Option<indicatif::ProgressBar>> = Mutex::new(None);
        let draw = move |p: &Progress| {
            let Ok(mut bar) = bar.lock() else { return };
            let bar = bar.get_or_insert_with(|| new_bar(p.total));
            bar.set_position(p.step);
            bar.set_message(format!(
                "strain {:.4}  {:.2e} particle-steps/s",
                p.strain, p.particle_steps_per_s
            ));
            if p.step >= p.total {
                bar.finish_and_clear();
            }
        };
        Arc::new(draw) as jam_run::ProgressFn
    });
    Ok(RunOptions {
        out,
        stop_after,
        stop: Some(stop),
        progress,
    })
}

fn new_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(total),
        indicatif::ProgressDrawTarget::stderr(),
    );
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:30} {pos}/{len} steps  {msg}  ETA {eta}")
    {
        bar.set_style(style);
    }
    bar
}
