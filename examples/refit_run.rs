//! Refit a run's `g(x)` from its checkpoint with the current protocol
//! (docs/analysis.md, "The fit range and its systematic error"), with the
//! jackknife over the checkpoint's blocks of frames, and print the `fit`
//! entry that `summary.json` would hold: for runs made before a protocol
//! change, without rerunning them, and for runs still going.
//!
//!     cargo run --release --example refit_run -- RUN_DIR [RUN_DIR...] [--full-blocks] [--corr FILE] [--xi-multiple C]
//!
//! A run still going has filled only its first jackknife blocks (they are
//! fixed fractions of the whole run's frames): blocks without frames are left
//! out, since a leave-one-out of an empty block is the pooled table and
//! would shrink the jackknife error. With `--full-blocks` the last, partly
//! filled block is left out too, so that every block has the same number of
//! frames, as the jackknife assumes. With several run directories (runs of
//! one state point: independent runs, or segments of one trajectory), the
//! blocks of all of them are pooled and the jackknife runs over all those
//! blocks; runs of another state point (`jam_run::StatePoint`, as `jam merge`
//! checks it: `N`, box, `phi`, rate, time step, stepper, pair law, frame
//! intervals, grid) are refused. The blocks
//! used go to stderr. With
//! `--corr FILE` the pooled table of those blocks is written to FILE in
//! corr.csv's format (for `jam fit` with other ranges or models). With
//! `--xi-multiple C` the exp2 start rule is `C xi <= x_s` instead of the
//! protocol's `3 xi <= x_s` (the shift for the systematic stays ±50 %).

use jam::corr::LineAccumulator;
use jam::fit::{DEFAULT_X_MIN, Protocol, StartRule};
use jam::run::{Checkpoint, StatePoint, fitting::fit_with_jackknife_using};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage =
        "usage: refit_run RUN_DIR [RUN_DIR...] [--full-blocks] [--corr FILE] [--xi-multiple C]";
    let mut args = std::env::args().skip(1);
    let (mut dirs, mut full_only, mut corr_out, mut protocol) =
        (Vec::new(), false, None, Protocol::PAPER);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--full-blocks" => full_only = true,
            "--corr" => corr_out = Some(args.next().ok_or(usage)?),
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
            dir => dirs.push(dir.to_string()),
        }
    }
    if dirs.is_empty() {
        return Err(usage.into());
    }
    let mut blocks: Vec<LineAccumulator> = Vec::new();
    let mut first: Option<Checkpoint> = None;
    for dir in &dirs {
        let text = std::fs::read_to_string(std::path::Path::new(dir).join("checkpoint.json"))?;
        let ck: Checkpoint = serde_json::from_str(&text)?;
        if let Some(f) = &first {
            // The merge's rule (docs/cluster.md): one physics, one measurement.
            if let Some(d) = StatePoint::of(f).first_difference(&StatePoint::of(&ck)) {
                return Err(format!("{dir}: another state point than {}: {d}", dirs[0]).into());
            }
        }
        let most = ck.line_blocks.iter().map(|b| b.frames()).max().unwrap_or(0);
        let used: Vec<LineAccumulator> = ck
            .line_blocks
            .iter()
            .filter(|b| b.frames() > 0 && (!full_only || b.frames() == most))
            .cloned()
            .collect();
        let frames: Vec<u64> = used.iter().map(|b| b.frames()).collect();
        eprintln!(
            "{dir}: {} of {} blocks, frames {frames:?}",
            used.len(),
            ck.line_blocks.len()
        );
        blocks.extend(used);
        first.get_or_insert(ck);
    }
    let length = first.map(|c| c.length).ok_or(usage)?;
    let mut pooled = LineAccumulator::new();
    for block in &blocks {
        pooled.merge(block)?;
    }
    if let Some(path) = corr_out {
        let table = pooled.result()?;
        table.to_csv(std::io::BufWriter::new(std::fs::File::create(path)?))?;
    }
    let fit = fit_with_jackknife_using(&pooled.result()?, &blocks, length, &protocol);
    println!("{}", serde_json::to_string_pretty(&fit.summary)?);
    Ok(())
}
