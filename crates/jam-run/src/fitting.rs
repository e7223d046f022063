//! Fits of g(x) for runs and sweeps, with jackknife errors over blocks of frames.

use jam_corr::{LineAccumulator, LineCorrelations};
use jam_fit::{
    Exp1Params, Exp2Params, FitReport, MAX_RELATIVE_ERROR, ModelChoice, Protocol, ProtocolOutcome,
    exp1_model, exp2_model, fit_exp1, fit_exp2, fit_protocol_with, jackknife_error,
    shifted_fit_counts, start_systematic,
};
use serde_json::{Value, json};

/// The fit of one run: JSON for `fit.json` and the summary entries.
pub struct RunFit {
    /// Everything, for `fit.json`.
    pub json: Value,
    /// The entries of `summary.json`'s `fit`.
    pub summary: Value,
}

/// The fitted curve at `x` from a run summary's `fit` entry (exp2 or exp1),
/// for plotting; `None` without a fit.
pub fn curve(fit: &Value, x: &[f64], l: f64) -> Option<Vec<(f64, f64)>> {
    let g = |k: &str| fit.get(k).and_then(Value::as_f64);
    match fit.get("model").and_then(Value::as_str)? {
        "exp2" => {
            let p = Exp2Params {
                a: g("A")?,
                xi: g("xi")?,
                b: g("B")?,
                ell: g("ell")?,
            };
            Some(x.iter().map(|&x| (x, exp2_model(x, &p, l))).collect())
        }
        "exp1" => {
            let p = Exp1Params {
                a: g("A")?,
                xi: g("xi")?,
                b_bar: g("Bbar")?,
            };
            Some(x.iter().map(|&x| (x, exp1_model(x, &p, l))).collect())
        }
        _ => None,
    }
}

/// The points of g usable for a fit: finite values at `x > 0`.
pub fn fit_points(line: &LineCorrelations) -> (Vec<f64>, Vec<f64>) {
    line.x
        .iter()
        .zip(&line.g)
        .filter(|(x, g)| **x > 0.0 && g.is_finite())
        .map(|(x, g)| (*x, *g))
        .unzip()
}

fn report_json<P: jam_fit::FitParams>(r: &FitReport<P>) -> Value {
    let names = P::NAMES;
    let params: serde_json::Map<String, Value> = names
        .iter()
        .zip(r.params.to_vec())
        .map(|(k, v)| (k.to_string(), json!(v)))
        .collect();
    let stderr: serde_json::Map<String, Value> = names
        .iter()
        .zip(r.stderr.to_vec())
        .map(|(k, v)| {
            (
                k.to_string(),
                json!(if v.is_finite() { Some(v) } else { None }),
            )
        })
        .collect();
    json!({
        "params": params,
        "stderr": stderr,
        "status": status_json(&r.status),
        "chi2_per_dof": r.chi2_per_dof,
        "dof": r.dof,
        "n_points": r.n_points,
        "range": [r.range.0, r.range.1],
        "iterations": r.iterations,
        "converged": r.converged,
        "error_source": format!("{:?}", r.error_source),
        "residual_autocorrelation_time": r.residual_autocorrelation_time,
    })
}

/// `"ok"` or the reasons the fit is ill-determined.
pub fn status_json(s: &jam_fit::FitStatus) -> Value {
    if s.is_ok() {
        json!("ok")
    } else {
        json!(
            s.reasons()
                .iter()
                .map(|r| format!("{r:?}"))
                .collect::<Vec<_>>()
                .join("; ")
        )
    }
}

/// JSON of a protocol outcome (for `jam fit --model auto` and runs).
pub fn outcome_json(o: &ProtocolOutcome) -> Value {
    let (model, why) = match &o.choice {
        ModelChoice::Exp2 => ("exp2", Value::Null),
        ModelChoice::Exp1 { reasons, cutoff } => (
            "exp1",
            json!({
                "exp2_rejected_because": reasons.iter().map(|r| format!("{r:?}")).collect::<Vec<_>>(),
                "exp1_range": format!("{cutoff:?}"),
            }),
        ),
    };
    json!({
        "model": model,
        "why": why,
        "start": o.start.start,
        "start_iterations": o.start.iterations,
        "start_converged": o.start.converged,
        "non_quadratic": o.non_quadratic,
        "exp2": report_json(&o.exp2),
        "exp1": o.exp1.as_ref().map(report_json),
        "exp2_shifted": o.exp2_shifted.iter().map(|r| r.as_ref().map(report_json)).collect::<Vec<_>>(),
        "exp1_shifted": o.exp1_shifted.iter().map(|r| r.as_ref().map(report_json)).collect::<Vec<_>>(),
    })
}

/// A quantity of each shifted fit, `None` where the fit failed, does not
/// [count](shifted_fit_counts) or gives a non-finite value.
fn shifted_values<P>(fits: &[Option<FitReport<P>>], q: fn(&P) -> f64) -> Vec<Option<f64>> {
    fits.iter()
        .map(|f| {
            f.as_ref()
                .filter(|f| shifted_fit_counts(f))
                .map(|f| q(&f.params))
                .filter(|v| v.is_finite())
        })
        .collect()
}

enum Chosen {
    Exp2(FitReport<Exp2Params>),
    Exp1(FitReport<Exp1Params>),
}

/// Fit the pooled g with the paper's protocol ([`Protocol::PAPER`]:
/// docs/analysis.md, "The fit range and its systematic error") and estimate
/// the errors of the fitted quantities by a jackknife over the blocks of
/// frames; the start shift gives the systematic error beside them, and
/// exp1's `xi` (the paper's comparison) comes with its own jackknife error.
pub fn fit_with_jackknife(line: &LineCorrelations, blocks: &[LineAccumulator], l: f64) -> RunFit {
    let (x, g) = fit_points(line);
    let outcome = match fit_protocol_with(&x, &g, None, l, &Protocol::PAPER) {
        Ok(o) => o,
        Err(e) => {
            let msg = e.to_string();
            return RunFit {
                json: json!({ "error_message": msg }),
                summary: json!({ "model": Value::Null, "error_message": msg }),
            };
        }
    };
    let mut chosen = match (&outcome.choice, &outcome.exp1) {
        (ModelChoice::Exp1 { .. }, Some(r)) => Chosen::Exp1(r.clone()),
        _ => Chosen::Exp2(outcome.exp2.clone()),
    };
    // Jackknife: refit each leave-one-block-out g with the chosen model and range.
    let loo = LineAccumulator::leave_one_out(blocks).unwrap_or_default();
    let loo_points: Vec<(Vec<f64>, Vec<f64>)> = loo
        .iter()
        .filter_map(|acc| acc.result().ok().map(|res| fit_points(&res)))
        .collect();
    let samples_of = |chosen: &Chosen| -> Vec<Vec<f64>> {
        loo_points
            .iter()
            .filter_map(|(xj, gj)| match chosen {
                Chosen::Exp2(r) => fit_exp2(xj, gj, None, l, Some(r.range)).ok().map(|f| {
                    vec![
                        f.params.a,
                        f.params.xi,
                        f.params.b,
                        f.params.ell,
                        f.params.b / f.params.a,
                    ]
                }),
                Chosen::Exp1(r) => fit_exp1(xj, gj, None, l, Some(r.range))
                    .ok()
                    .map(|f| vec![f.params.a, f.params.xi, f.params.b_bar]),
            })
            .collect()
    };
    let jk_of = |samples: &[Vec<f64>], k: usize| -> Option<f64> {
        if samples.len() < 2 || samples.len() != loo.len() {
            return None;
        }
        let col: Vec<f64> = samples.iter().map(|s| s[k]).collect();
        jackknife_error(&col).ok().filter(|e| e.is_finite())
    };
    let mut samples = samples_of(&chosen);
    // An exp2 kept although its chi^2 is not quadratic is judged by its
    // jackknife interval instead of the covariance: the relative error of
    // ell must pass the same 50 % test (docs/analysis.md, "The fit range and
    // its systematic error"), else the protocol's exp1 is the result.
    let mut rejected_by_jackknife: Option<Value> = None;
    if let (Chosen::Exp2(r), Some(exp1), true) = (&chosen, &outcome.exp1, outcome.non_quadratic) {
        let relative = jk_of(&samples, 3).map(|e| e / r.params.ell);
        if !relative.is_some_and(|q| q <= MAX_RELATIVE_ERROR) {
            rejected_by_jackknife = Some(json!({
                "ell_jackknife_relative_error": relative,
                "limit": MAX_RELATIVE_ERROR,
            }));
            chosen = Chosen::Exp1(exp1.clone());
            samples = samples_of(&chosen);
        }
    }
    let comparison = match (&chosen, &outcome.exp1) {
        (Chosen::Exp2(_), Some(r)) => Some(r.clone()),
        _ => None,
    };
    let comparison_xi: Vec<f64> = match &comparison {
        Some(c) => loo_points
            .iter()
            .filter_map(|(xj, gj)| fit_exp1(xj, gj, None, l, Some(c.range)).ok())
            .map(|f| f.params.xi)
            .collect(),
        None => Vec::new(),
    };
    let exp1_shifted = &outcome.exp1_shifted;
    let jk = |k: usize| jk_of(&samples, k);
    let summary = match &chosen {
        Chosen::Exp2(r) => {
            let p = r.params;
            let sys = |q: fn(&Exp2Params) -> f64| start_systematic(r, &outcome.exp2_shifted, q);
            // The values from the low and the high start, for power laws
            // that shift every rate's start together (jam sweep).
            let shifted = |q: fn(&Exp2Params) -> f64| shifted_values(&outcome.exp2_shifted, q);
            let comparison_error = (comparison_xi.len() == loo.len() && loo.len() >= 2)
                .then(|| jackknife_error(&comparison_xi).ok())
                .flatten();
            let s = json!({
                "model": "exp2",
                "status": status_json(&r.status),
                "non_quadratic": outcome.non_quadratic,
                "A": p.a, "A_error": jk(0),
                "xi": p.xi, "xi_error": jk(1), "xi_systematic": sys(|p| p.xi),
                "B": p.b, "B_error": jk(2),
                "ell": p.ell, "ell_error": jk(3), "ell_systematic": sys(|p| p.ell),
                "B_over_A": p.b / p.a, "B_over_A_error": jk(4),
                "B_over_A_systematic": sys(|p| p.b / p.a),
                "xi_shifted": shifted(|p| p.xi),
                "ell_shifted": shifted(|p| p.ell),
                "B_over_A_shifted": shifted(|p| p.b / p.a),
                "error_source": "jackknife over blocks of frames",
                "systematic_source": "largest change with the fit start moved by -50 % and +50 %",
                "jackknife_blocks": loo.len(),
                "range": [r.range.0, r.range.1],
                "start_converged": outcome.start.converged,
                "xi_exp1": comparison.as_ref().map(|c| c.params.xi),
                "xi_exp1_error": comparison_error,
                "exp1_range": comparison.as_ref().map(|c| [c.range.0, c.range.1]),
            });
            s
        }
        Chosen::Exp1(r) => {
            let p = r.params;
            let s = json!({
                "model": "exp1",
                "status": status_json(&r.status),
                "exp2_status": status_json(&outcome.exp2.status),
                "A": p.a, "A_error": jk(0),
                "xi": p.xi, "xi_error": jk(1),
                "xi_systematic": start_systematic(r, exp1_shifted, |p| p.xi),
                "xi_shifted": shifted_values(exp1_shifted, |p| p.xi),
                "exp2_rejected_by_jackknife": rejected_by_jackknife,
                "Bbar": p.b_bar, "Bbar_error": jk(2),
                "ell": Value::Null, "B": Value::Null, "B_over_A": Value::Null,
                "error_source": "jackknife over blocks of frames",
                "jackknife_blocks": loo.len(),
                "range": [r.range.0, r.range.1],
            });
            s
        }
    };
    let mut full = outcome_json(&outcome);
    full["jackknife"] = summary.clone();
    RunFit {
        json: full,
        summary,
    }
}
