//! Refit a run's `g(x)` from its checkpoint with the current protocol
//! (docs/analysis.md, "The fit range and its systematic error"), with the
//! jackknife over the checkpoint's blocks of frames, and print the `fit`
//! entry that `summary.json` would hold: for runs made before a protocol
//! change, without rerunning them, and for runs still going.
//!
//!     cargo run --release --example refit_run -- INPUT [INPUT...] [--full-blocks] [--corr FILE] [--windows FILE] [--save-blocks FILE] [--xi-multiple C]
//!
//! An INPUT is a run directory (its `checkpoint.json` is read), a blocks
//! file that `--save-blocks` wrote, or a pool directory of such files
//! (`blocks-*.json`, pooled in name order: docs/pool_runs.sh's).
//!
//! A run still going has filled only its first jackknife blocks (they are
//! fixed fractions of the whole run's frames): blocks without frames are left
//! out, since a leave-one-out of an empty block is the pooled table and
//! would shrink the jackknife error. With `--full-blocks` the last, partly
//! filled block is left out too, so that every block has the same number of
//! frames, as the jackknife assumes. With several inputs (runs of one state
//! point: independent runs, or segments of one trajectory), the blocks of
//! all of them are pooled and the jackknife runs over all those blocks;
//! inputs of another state point (`jam_run::StatePoint`, as `jam merge`
//! checks it: `N`, box, `phi`, rate, time step, stepper, pair law, frame
//! intervals, grid) are refused, and so are blocks whose frame counts differ
//! by more than 5 % between inputs (`jam_run::blocks::BlockSet::pool`: the
//! leave-one-out jackknife weighs every block alike, so give the runs equal
//! block lengths, a tenth of each run's sampled strain). The blocks used go to stderr. With `--corr FILE` (`--windows
//! FILE`) the pooled line (window) table of those blocks is written to FILE
//! in corr.csv's (windows.csv's) format, for `jam fit` with other ranges or
//! models. With `--save-blocks FILE` the blocks used, with their state point,
//! are written to FILE (`jam_run::blocks`, about 50 KB a block at N =
//! 65536): the measurement of runs whose checkpoints will not outlive their
//! machine, to pool with later runs (docs/cluster.md, "Blocks files"). With `--xi-multiple
//! C` the exp2 start rule is `C xi <= x_s` instead of the protocol's `3 xi
//! <= x_s` (the shift for the systematic stays ±50 %).

use std::path::Path;

use jam::fit::{DEFAULT_X_MIN, Protocol, StartRule};
use jam::run::blocks::{BlockFilter, BlockSet};

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("refit_run: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: refit_run INPUT [INPUT...] [--full-blocks] [--corr FILE] [--windows FILE] [--save-blocks FILE] [--xi-multiple C]";
    let mut args = std::env::args().skip(1);
    let (mut inputs, mut filter, mut protocol) = (Vec::new(), BlockFilter::Filled, Protocol::PAPER);
    let (mut corr_out, mut windows_out, mut save_out) = (None, None, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--full-blocks" => filter = BlockFilter::Full,
            "--corr" => corr_out = Some(args.next().ok_or(usage)?),
            "--windows" => windows_out = Some(args.next().ok_or(usage)?),
            "--save-blocks" => save_out = Some(args.next().ok_or(usage)?),
            "--xi-multiple" => {
                let factor: f64 = args.next().ok_or(usage)?.parse()?;
                protocol.start = StartRule::MultipleOfXi {
                    factor,
                    floor: DEFAULT_X_MIN,
                };
            }
            other if other.starts_with("--") => {
                return Err(format!("unknown argument {other}; {usage}").into());
            }
            input => inputs.push(input.to_string()),
        }
    }
    let mut pool: Option<BlockSet> = None;
    for input in &inputs {
        let next = BlockSet::load(Path::new(input), filter)?;
        for line in &next.sources {
            eprintln!("{line}");
        }
        match pool.as_mut() {
            Some(p) => p.pool(next).map_err(|e| format!("{input}: {e}"))?,
            None => pool = Some(next),
        }
    }
    let pool = pool.ok_or(usage)?;
    if let Some(path) = corr_out {
        pool.line_table()?
            .to_csv(std::io::BufWriter::new(std::fs::File::create(path)?))?;
    }
    if let Some(path) = windows_out {
        pool.window_table()?
            .to_csv(std::io::BufWriter::new(std::fs::File::create(path)?))?;
    }
    if let Some(path) = save_out {
        pool.save(Path::new(&path))?;
    }
    let fit = pool.fit(&protocol)?;
    println!("{}", serde_json::to_string_pretty(&fit.summary)?);
    Ok(())
}
