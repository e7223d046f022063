//! Fits of g(x) for runs and sweeps, with jackknife errors over blocks of frames.

use jam_corr::{LineAccumulator, LineCorrelations};
use jam_fit::{
    Exp1Params, Exp2Params, FitReport, FitStatus, MAX_RELATIVE_ERROR, ModelChoice, Protocol,
    ProtocolOutcome, exp1_model, exp2_model, fit_exp1, fit_exp2, fit_protocol_with,
    jackknife_error, shifted_fit_counts, start_systematic,
};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// The fit of one run: JSON for `fit.json` and the summary entries.
pub struct RunFit {
    /// Everything, for `fit.json`.
    pub json: Value,
    /// `summary.json`'s `fit`.
    pub summary: FitSummary,
}

/// The model a run's `g(x)` was fitted with (docs/analysis.md, "Fit models").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum FitModel {
    /// `A e^(-x/xi) - B e^(-x/ell)` with its periodic images.
    Exp2,
    /// `A e^(-x/xi) - Bbar` with its periodic image.
    Exp1,
}

/// Why an exp2 kept despite a non-quadratic chi^2 was replaced by exp1: the
/// jackknife relative error of `ell` against the limit.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JackknifeRejection {
    /// Jackknife error of `ell` over `ell` (`None`: not computable).
    pub ell_jackknife_relative_error: Option<f64>,
    /// [`MAX_RELATIVE_ERROR`].
    pub limit: f64,
}

/// `summary.json`'s `fit`: the protocol's result for the pooled `g(x)` with
/// jackknife errors over blocks of frames (`*_error`) and the systematic
/// error of the fit start (`*_systematic`: the largest change with the start
/// moved by -50 % and +50 %; docs/analysis.md, "The fit range and its
/// systematic error"). Lengths in units of the small diameter. A value that
/// does not apply to the model (or could not be computed) is `None`
/// (`null`); without a fit, `model` is `None` and `error_message` says why.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FitSummary {
    /// The model used.
    pub model: Option<FitModel>,
    /// The verdict on the fit used (a list of typed reasons, empty when ok).
    pub status: Option<FitStatus>,
    /// exp1 only: the verdict on the rejected exp2.
    #[serde(default)]
    pub exp2_status: Option<FitStatus>,
    /// exp2 only: kept although its chi^2 is not quadratic (use the jackknife errors).
    #[serde(default)]
    pub non_quadratic: Option<bool>,
    /// Amplitude `A`.
    #[serde(rename = "A")]
    pub a: Option<f64>,
    /// Its jackknife error.
    #[serde(rename = "A_error")]
    pub a_error: Option<f64>,
    /// Decay length `xi`.
    pub xi: Option<f64>,
    /// Its jackknife error.
    pub xi_error: Option<f64>,
    /// Its start systematic.
    pub xi_systematic: Option<f64>,
    /// exp2: amplitude `B` of the negative term.
    #[serde(rename = "B")]
    pub b: Option<f64>,
    /// Its jackknife error.
    #[serde(rename = "B_error", default)]
    pub b_error: Option<f64>,
    /// exp2: the second length `ell`.
    pub ell: Option<f64>,
    /// Its jackknife error.
    #[serde(default)]
    pub ell_error: Option<f64>,
    /// Its start systematic.
    #[serde(default)]
    pub ell_systematic: Option<f64>,
    /// exp2: `B/A`.
    #[serde(rename = "B_over_A")]
    pub b_over_a: Option<f64>,
    /// Its jackknife error.
    #[serde(rename = "B_over_A_error", default)]
    pub b_over_a_error: Option<f64>,
    /// Its start systematic.
    #[serde(rename = "B_over_A_systematic", default)]
    pub b_over_a_systematic: Option<f64>,
    /// exp1: the constant `Bbar`.
    #[serde(rename = "Bbar", default)]
    pub b_bar: Option<f64>,
    /// Its jackknife error.
    #[serde(rename = "Bbar_error", default)]
    pub b_bar_error: Option<f64>,
    /// `xi` from the low and the high start (for power laws that move
    /// every rate's start together).
    #[serde(default)]
    pub xi_shifted: Vec<Option<f64>>,
    /// exp2: `ell` from the low and the high start.
    #[serde(default)]
    pub ell_shifted: Vec<Option<f64>>,
    /// exp2: `B/A` from the low and the high start.
    #[serde(rename = "B_over_A_shifted", default)]
    pub b_over_a_shifted: Vec<Option<f64>>,
    /// exp1: set when exp2 was rejected by its jackknife error.
    #[serde(default)]
    pub exp2_rejected_by_jackknife: Option<JackknifeRejection>,
    /// Where `*_error` comes from.
    #[serde(default)]
    pub error_source: Option<String>,
    /// Where `*_systematic` comes from.
    #[serde(default)]
    pub systematic_source: Option<String>,
    /// Jackknife blocks used.
    #[serde(default)]
    pub jackknife_blocks: Option<usize>,
    /// The fitted range `[start, end]`.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// exp2: whether the start rule converged (else the fixed start).
    #[serde(default)]
    pub start_converged: Option<bool>,
    /// Beside an exp2: the paper's exp1 comparison `xi`.
    #[serde(default)]
    pub xi_exp1: Option<f64>,
    /// Its jackknife error.
    #[serde(default)]
    pub xi_exp1_error: Option<f64>,
    /// Its range.
    #[serde(default)]
    pub exp1_range: Option<[f64; 2]>,
    /// Why there is no fit.
    #[serde(default)]
    pub error_message: Option<String>,
}

/// The fitted curve at `x` from a run's fit (exp2 or exp1), for plotting;
/// `None` without a fit.
pub fn curve(fit: &FitSummary, x: &[f64], l: f64) -> Option<Vec<(f64, f64)>> {
    match fit.model? {
        FitModel::Exp2 => {
            let p = Exp2Params {
                a: fit.a?,
                xi: fit.xi?,
                b: fit.b?,
                ell: fit.ell?,
            };
            Some(x.iter().map(|&x| (x, exp2_model(x, &p, l))).collect())
        }
        FitModel::Exp1 => {
            let p = Exp1Params {
                a: fit.a?,
                xi: fit.xi?,
                b_bar: fit.b_bar?,
            };
            Some(x.iter().map(|&x| (x, exp1_model(x, &p, l))).collect())
        }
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

/// A fit report as fit.json holds it (its serde form: non-finite errors as `null`).
fn report_json<P: jam_fit::FitParams + serde::Serialize>(r: &FitReport<P>) -> Value {
    serde_json::to_value(r).unwrap_or(Value::Null)
}

/// The verdict as JSON: the list of its typed reasons (`[]`: ok).
pub fn status_json(s: &FitStatus) -> Value {
    serde_json::to_value(s).unwrap_or(Value::Null)
}

/// JSON of a protocol outcome (for `jam fit --model auto` and runs).
pub fn outcome_json(o: &ProtocolOutcome) -> Value {
    let (model, why) = match &o.choice {
        ModelChoice::Exp2 => ("exp2", Value::Null),
        ModelChoice::Exp1 { reasons, cutoff } => (
            "exp1",
            json!({
                "exp2_rejected_because": status_json(&FitStatus::IllDetermined(reasons.clone())),
                "exp1_range": serde_json::to_value(cutoff).unwrap_or(Value::Null),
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

/// The leave-one-block-out tables of `g`, refitted with a model and range.
struct Jackknife {
    /// Fit points of each leave-one-out table that has a result.
    points: Vec<(Vec<f64>, Vec<f64>)>,
    /// Number of blocks (a jackknife needs every one).
    blocks: usize,
    l: f64,
}

impl Jackknife {
    fn new(blocks: &[LineAccumulator], l: f64) -> Self {
        let loo = LineAccumulator::leave_one_out(blocks).unwrap_or_default();
        Self {
            points: loo
                .iter()
                .filter_map(|acc| acc.result().ok().map(|res| fit_points(&res)))
                .collect(),
            blocks: loo.len(),
            l,
        }
    }

    /// The fitted quantities of every leave-one-out table: exp2 `[A, xi,
    /// B, ell, B/A]`, exp1 `[A, xi, Bbar]`, on the chosen fit's range.
    fn samples(&self, chosen: &Chosen) -> Vec<Vec<f64>> {
        let l = self.l;
        self.points
            .iter()
            .filter_map(|(xj, gj)| match chosen {
                Chosen::Exp2(r) => fit_exp2(xj, gj, None, l, Some(r.range)).ok().map(|f| {
                    let p = f.params;
                    vec![p.a, p.xi, p.b, p.ell, p.b / p.a]
                }),
                Chosen::Exp1(r) => fit_exp1(xj, gj, None, l, Some(r.range))
                    .ok()
                    .map(|f| vec![f.params.a, f.params.xi, f.params.b_bar]),
            })
            .collect()
    }

    /// The jackknife error of quantity `k` (`None` beyond the model's
    /// quantities), when every block's refit succeeded.
    fn error(&self, samples: &[Vec<f64>], k: usize) -> Option<f64> {
        if samples.len() < 2 || samples.len() != self.blocks {
            return None;
        }
        let col: Vec<f64> = samples
            .iter()
            .map(|s| s.get(k).copied())
            .collect::<Option<_>>()?;
        jackknife_error(&col).ok().filter(|e| e.is_finite())
    }

    /// The jackknife error of exp1's `xi` on `range` (the paper's comparison).
    fn exp1_xi_error(&self, range: (f64, f64)) -> Option<f64> {
        let xi: Vec<f64> = self
            .points
            .iter()
            .filter_map(|(xj, gj)| fit_exp1(xj, gj, None, self.l, Some(range)).ok())
            .map(|f| f.params.xi)
            .collect();
        (xi.len() == self.blocks && self.blocks >= 2)
            .then(|| jackknife_error(&xi).ok())
            .flatten()
    }
}

/// Fit the pooled g with the paper's protocol ([`Protocol::PAPER`]:
/// docs/analysis.md, "The fit range and its systematic error") and estimate
/// the errors of the fitted quantities by a jackknife over the blocks of
/// frames; the start shift gives the systematic error beside them, and
/// exp1's `xi` (the paper's comparison) comes with its own jackknife error.
pub fn fit_with_jackknife(line: &LineCorrelations, blocks: &[LineAccumulator], l: f64) -> RunFit {
    fit_with_jackknife_using(line, blocks, l, &Protocol::PAPER)
}

/// [`fit_with_jackknife`] with another protocol (a start rule of another
/// multiple of `xi`, another shift): to measure how the results depend on
/// the protocol's choices (docs/analysis.md, "The fit range and its
/// systematic error"). `jam run` and `jam sweep` use [`Protocol::PAPER`].
pub fn fit_with_jackknife_using(
    line: &LineCorrelations,
    blocks: &[LineAccumulator],
    l: f64,
    protocol: &Protocol,
) -> RunFit {
    let (x, g) = fit_points(line);
    let outcome = match fit_protocol_with(&x, &g, None, l, protocol) {
        Ok(o) => o,
        Err(e) => {
            let msg = e.to_string();
            return RunFit {
                json: json!({ "error_message": msg }),
                summary: FitSummary {
                    error_message: Some(msg),
                    ..FitSummary::default()
                },
            };
        }
    };
    let mut chosen = match (&outcome.choice, &outcome.exp1) {
        (ModelChoice::Exp1 { .. }, Some(r)) => Chosen::Exp1(r.clone()),
        _ => Chosen::Exp2(outcome.exp2.clone()),
    };
    // Jackknife: refit each leave-one-block-out g with the chosen model and range.
    let jk = Jackknife::new(blocks, l);
    let mut samples = jk.samples(&chosen);
    // An exp2 kept although its chi^2 is not quadratic is judged by its
    // jackknife interval instead of the covariance: the relative error of
    // ell must pass the same 50 % test (docs/analysis.md, "The fit range and
    // its systematic error"), else the protocol's exp1 is the result.
    let mut rejected_by_jackknife: Option<JackknifeRejection> = None;
    if let (Chosen::Exp2(r), Some(exp1), true) = (&chosen, &outcome.exp1, outcome.non_quadratic) {
        let relative = jk.error(&samples, 3).map(|e| e / r.params.ell);
        if !relative.is_some_and(|q| q <= MAX_RELATIVE_ERROR) {
            rejected_by_jackknife = Some(JackknifeRejection {
                ell_jackknife_relative_error: relative,
                limit: MAX_RELATIVE_ERROR,
            });
            chosen = Chosen::Exp1(exp1.clone());
            samples = jk.samples(&chosen);
        }
    }
    let errors: Vec<Option<f64>> = (0..5).map(|k| jk.error(&samples, k)).collect();
    let common = FitSummary {
        error_source: Some("jackknife over blocks of frames".into()),
        jackknife_blocks: Some(jk.blocks),
        a_error: errors[0],
        xi_error: errors[1],
        ..FitSummary::default()
    };
    let summary = match &chosen {
        Chosen::Exp2(r) => exp2_summary(r, &outcome, &errors, &jk, common),
        Chosen::Exp1(r) => FitSummary {
            model: Some(FitModel::Exp1),
            status: Some(r.status.clone()),
            exp2_status: Some(outcome.exp2.status.clone()),
            a: Some(r.params.a),
            xi: Some(r.params.xi),
            xi_systematic: start_systematic(r, &outcome.exp1_shifted, |p| p.xi),
            xi_shifted: shifted_values(&outcome.exp1_shifted, |p| p.xi),
            exp2_rejected_by_jackknife: rejected_by_jackknife,
            b_bar: Some(r.params.b_bar),
            b_bar_error: errors[2],
            range: Some([r.range.0, r.range.1]),
            ..common
        },
    };
    let mut full = outcome_json(&outcome);
    full["jackknife"] = serde_json::to_value(&summary).unwrap_or(Value::Null);
    RunFit {
        json: full,
        summary,
    }
}

/// The summary of an exp2 result `r` with its jackknife `errors`, the
/// start systematics, the shifted-start values (for power laws that shift
/// every rate's start together, as `jam sweep` does) and the paper's exp1
/// comparison.
fn exp2_summary(
    r: &FitReport<Exp2Params>,
    outcome: &ProtocolOutcome,
    errors: &[Option<f64>],
    jk: &Jackknife,
    common: FitSummary,
) -> FitSummary {
    let p = r.params;
    let sys = |q: fn(&Exp2Params) -> f64| start_systematic(r, &outcome.exp2_shifted, q);
    let shifted = |q: fn(&Exp2Params) -> f64| shifted_values(&outcome.exp2_shifted, q);
    let comparison = outcome.exp1.as_ref();
    FitSummary {
        model: Some(FitModel::Exp2),
        status: Some(r.status.clone()),
        non_quadratic: Some(outcome.non_quadratic),
        a: Some(p.a),
        xi: Some(p.xi),
        xi_systematic: sys(|p| p.xi),
        b: Some(p.b),
        b_error: errors[2],
        ell: Some(p.ell),
        ell_error: errors[3],
        ell_systematic: sys(|p| p.ell),
        b_over_a: Some(p.b / p.a),
        b_over_a_error: errors[4],
        b_over_a_systematic: sys(|p| p.b / p.a),
        xi_shifted: shifted(|p| p.xi),
        ell_shifted: shifted(|p| p.ell),
        b_over_a_shifted: shifted(|p| p.b / p.a),
        systematic_source: Some(
            "largest change with the fit start moved by -50 % and +50 %".into(),
        ),
        range: Some([r.range.0, r.range.1]),
        start_converged: Some(outcome.start.converged),
        xi_exp1: comparison.map(|c| c.params.xi),
        xi_exp1_error: comparison.and_then(|c| jk.exp1_xi_error(c.range)),
        exp1_range: comparison.map(|c| [c.range.0, c.range.1]),
        ..common
    }
}
