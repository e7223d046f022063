//! Refit a run's `g(x)` from its checkpoint with the current protocol
//! (docs/analysis.md, "The fit range and its systematic error"), with the
//! jackknife over the checkpoint's blocks of frames, and print the `fit`
//! entry that `summary.json` would hold: for runs made before a protocol
//! change, without rerunning them.
//!
//!     cargo run --release --example refit_run -- RUN_DIR

use jam::corr::LineAccumulator;
use jam::run::{Checkpoint, fitting::fit_with_jackknife};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args().nth(1).ok_or("usage: refit_run RUN_DIR")?;
    let text = std::fs::read_to_string(std::path::Path::new(&dir).join("checkpoint.json"))?;
    let ck: Checkpoint = serde_json::from_str(&text)?;
    let mut pooled = LineAccumulator::new();
    for block in &ck.line_blocks {
        pooled.merge(block)?;
    }
    let fit = fit_with_jackknife(&pooled.result()?, &ck.line_blocks, ck.length);
    println!("{}", serde_json::to_string_pretty(&fit.summary)?);
    Ok(())
}
