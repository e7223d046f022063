//! Is the start systematic resolved? The jackknife error of the change of
//! `xi`, `ell` and `B/A` when the exp2 fit start moves by -50 % and +50 %
//! (docs/analysis.md, "The fit range and its systematic error"), for pooled
//! blocks of one state point.
//!
//!     cargo run --release --example shift_jackknife -- INPUT [INPUT...] [--tables] [--starts X,X,...]
//!
//! INPUTs as for `refit_run` (run directories, blocks files, pool
//! directories). The pooled `g(x)` is fitted with the paper's protocol; its
//! exp2 range `[x_s, L/2]` and the shifted ranges `[(1 -+ 0.5) x_s, L/2]`
//! are then held fixed, and every leave-one-block-out table is fitted on all
//! three. The change `q(shifted) - q(x_s)` of each quantity is formed per
//! table, so that the noise the three fits share cancels, and its jackknife
//! error says whether the systematic is a resolved property of the data
//! (the model's misfit at short `x`) or partly noise, which more strain
//! would shrink. A change `counts` when the protocol takes it into the
//! systematic (`jam_fit::shifted_fit_counts`: the shifted fit's verdict is
//! `Ok` or only non-quadratic).
//!
//! Prints JSON: per quantity, the pooled value and its jackknife error, the
//! pooled changes and theirs (`null` where a fit fails or a value is not
//! finite in some leave-one-out table: the jackknife needs them all).
//!
//! - `--starts X,X,...`: the changes are to fits from those starts (end
//!   kept) instead of the shifted ones: the profile of a quantity against a
//!   fixed start, with the errors of the differences, which are much
//!   smaller than those of the values (docs/start_profile.py).
//! - `--tables`: each quantity also lists its values in every leave-one-out
//!   table on the ranges (`[central, -50 %, +50 %]`, or the central and the
//!   starts asked for), for a jackknife of statistics over several state
//!   points (docs/shift_significance.py: the start systematic of an
//!   exponent).

use std::path::Path;

use jam::corr::LineAccumulator;
use jam::fit::{Exp2Params, FitReport, Protocol, fit_exp2, jackknife_error, shifted_fit_counts};
use jam::run::blocks::{BlockFilter, BlockSet};
use jam::run::fitting::fit_points;
use serde_json::json;

fn main() -> std::process::ExitCode {
    match run() {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("shift_jackknife: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// A fitted quantity of exp2's parameters.
type Quantity = fn(&Exp2Params) -> f64;

/// The quantities whose start systematic is quoted, by name.
const QUANTITIES: [(&str, Quantity); 3] = [
    ("xi", |p| p.xi),
    ("ell", |p| p.ell),
    ("B_over_A", |p| p.b / p.a),
];

fn run() -> Result<(), Box<dyn std::error::Error>> {
    let usage = "usage: shift_jackknife INPUT [INPUT...] [--tables] [--starts X,X,...]";
    let (mut pool, mut with_tables): (Option<BlockSet>, bool) = (None, false);
    let mut starts: Option<Vec<f64>> = None;
    let mut args = std::env::args().skip(1);
    while let Some(input) = args.next() {
        if input == "--tables" {
            with_tables = true;
            continue;
        }
        if input == "--starts" {
            let list = args.next().ok_or(usage)?;
            let parsed: Result<Vec<f64>, _> = list.split(',').map(str::parse).collect();
            match parsed {
                Ok(v) if !v.is_empty() && v.iter().all(|x| x.is_finite() && *x > 0.0) => {
                    starts = Some(v);
                }
                _ => return Err(format!("--starts {list}: not a list of positive numbers").into()),
            }
            continue;
        }
        if input.starts_with("--") {
            return Err(format!("unknown argument {input}; {usage}").into());
        }
        let next = BlockSet::load(Path::new(&input), BlockFilter::Filled)?;
        match pool.as_mut() {
            Some(p) => p.pool(next).map_err(|e| format!("{input}: {e}"))?,
            None => pool = Some(next),
        }
    }
    let pool = pool.ok_or(usage)?;
    let protocol = Protocol::PAPER;
    let summary = pool.fit(&protocol)?.summary;
    let [start, end] = match (summary.model, summary.range) {
        (Some(jam::run::FitModel::Exp2), Some(range)) => range,
        _ => return Err("the pooled g(x) is not fitted with exp2: no start systematic".into()),
    };
    // The central range first, then the shifted ones, as the protocol forms
    // them (or the starts asked for).
    let shift = protocol.start_shift;
    let (labels, others): (Vec<&str>, Vec<f64>) = match &starts {
        None => (
            vec!["minus_50", "plus_50"],
            vec![(1.0 - shift) * start, (1.0 + shift) * start],
        ),
        Some(v) => (vec!["fixed"; v.len()], v.clone()),
    };
    let ranges: Vec<(f64, f64)> = std::iter::once(start)
        .chain(others)
        .map(|s| (s, end))
        .collect();
    let l = pool.length;
    // Each range's fit of one table; a fit that fails is `None`.
    let fit_all = |x: &[f64], g: &[f64]| -> Vec<Option<FitReport<Exp2Params>>> {
        ranges
            .iter()
            .map(|&r| fit_exp2(x, g, None, l, Some(r)).ok())
            .collect()
    };
    let (x, g) = fit_points(&pool.line_table()?);
    let pooled = fit_all(&x, &g);
    let central = pooled[0]
        .as_ref()
        .ok_or("the exp2 fit of the pooled g(x) on its own range failed")?
        .params;
    let mut samples: Vec<Vec<Option<Exp2Params>>> = Vec::new();
    for table in LineAccumulator::leave_one_out(&pool.line_blocks)? {
        let (xj, gj) = fit_points(&table.result()?);
        samples.push(
            fit_all(&xj, &gj)
                .into_iter()
                .map(|f| f.map(|f| f.params))
                .collect(),
        );
    }
    // The jackknife error of `f` over the tables, `None` unless every table
    // gives a finite value (a jackknife needs every block).
    let error_of = |f: &dyn Fn(&[Option<Exp2Params>]) -> Option<f64>| -> Option<f64> {
        let values: Option<Vec<f64>> = samples
            .iter()
            .map(|s| f(s).filter(|v| v.is_finite()))
            .collect();
        jackknife_error(&values?).ok()
    };
    let mut out = serde_json::Map::new();
    for (name, q) in QUANTITIES {
        let mut changes = Vec::new();
        for (k, label) in labels.iter().enumerate().map(|(i, l)| (i + 1, l)) {
            let change = pooled[k].as_ref().map(|r| q(&r.params) - q(&central));
            let error = error_of(&|s| Some(q(&s[k]?) - q(&s[0]?)));
            changes.push(json!({
                "shift": label,
                "start": ranges[k].0,
                "change": change,
                "change_error": error,
                "significance": change.zip(error).map(|(c, e)| c.abs() / e),
                "counts": pooled[k].as_ref().is_some_and(shifted_fit_counts),
            }));
        }
        let mut entry = json!({
            "value": q(&central),
            "error": error_of(&|s| s[0].map(|p| q(&p))),
            "changes": changes,
        });
        if with_tables {
            let tables: Vec<Vec<Option<f64>>> = samples
                .iter()
                .map(|s| s.iter().map(|p| p.map(|p| q(&p))).collect())
                .collect();
            entry["tables"] = json!(tables);
        }
        out.insert(name.into(), entry);
    }
    let report = json!({
        "blocks": pool.line_blocks.len(),
        "strain_sampled": pool.strain_sampled(),
        "range": [start, end],
        "quantities": out,
    });
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
