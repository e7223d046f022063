//! `jam.fit`: the fit protocol of `jam run` on a `g(x)` given from Python.

use jam_fit::{ModelChoice, Protocol, fit_protocol_with};
use jam_run::fitting::outcome_json;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use serde_json::Value;

use crate::convert::{floats, json_to_py, object};

/// The outcome as the dict `jam.fit` returns: the chosen model's report at
/// the top level, `model`, and the whole protocol under `outcome`.
///
/// # Errors
/// `ValueError` for a bad input (the fit's one-line message), `RuntimeError`
/// when the outcome cannot be serialised.
pub fn fit_value(x: &[f64], g: &[f64], length: f64, sigma: Option<&[f64]>) -> PyResult<Value> {
    let outcome = fit_protocol_with(x, g, sigma, length, &Protocol::PAPER).map_err(|e| {
        // jam-fit calls the data `y`; here they are `g`.
        let message = e.to_string();
        let message = match message.strip_prefix('y') {
            Some(rest) if rest.starts_with('[') || rest.starts_with(" has") => format!("g{rest}"),
            _ => message,
        };
        PyValueError::new_err(message)
    })?;
    let serialise = |r: Result<Value, serde_json::Error>| {
        r.map_err(|e| PyRuntimeError::new_err(format!("the fit report: {e}")))
    };
    let (model, chosen) = match (&outcome.choice, &outcome.exp1) {
        (ModelChoice::Exp2, _) => ("exp2", serialise(serde_json::to_value(&outcome.exp2))?),
        (ModelChoice::Exp1 { .. }, Some(exp1)) => ("exp1", serialise(serde_json::to_value(exp1))?),
        (ModelChoice::Exp1 { .. }, None) => {
            return Err(PyRuntimeError::new_err(
                "the protocol chose exp1 but holds no exp1 fit",
            ));
        }
    };
    let mut map = object(chosen, "the fit report")?;
    map.insert("model".into(), Value::from(model));
    map.insert("outcome".into(), outcome_json(&outcome));
    Ok(Value::Object(map))
}

/// Fit a correlation function g(x) with the protocol of `jam run`
/// (docs/analysis.md, "The fit range and its systematic error"): exp2,
///     g(x) = f(x) + f(L - x),  f(x) = a exp(-x/xi) - b exp(-x/ell),
/// from the first point x_s >= 2 where it is acceptable with 3 xi <= x_s, to
/// L/2; when exp2 is ill-determined, exp1,
///     g(x) = a [exp(-x/xi) + exp(-(L - x)/xi)] - b_bar,
/// from x = 2 to 0.8 x_min (x_min the interior minimum of g) or L/4.
///
/// x: distances in small diameters d_s, strictly increasing, finite;
/// x, g and sigma are numpy arrays or lists of numbers;
/// g: the correlation at each x (any normalisation, e.g. g(0) = 1); L: box
/// side in d_s (the `L` of summary.json or of a frame); sigma: optional
/// standard errors of g, one per point (without them the errors are
/// scaled by chi^2/dof). Only the points inside each model's range are used.
///
/// Returns the chosen model's fit report as a dict:
///
/// - model: "exp2" or "exp1".
/// - params: {a, xi, b, ell} (exp2) or {a, xi, b_bar} (exp1); lengths in d_s.
/// - stderr: one-standard-deviation errors of params, from the covariance
///   (inflated by sqrt(2 tau) when the residuals are autocorrelated; see
///   error_source). g at neighbouring x is correlated, so for a measured g
///   these understate the error: `jam run` reports jackknife errors over
///   blocks of frames instead (summary.json's fit). None where infinite.
/// - status: list of reasons the fit is ill-determined ([] when it is
///   determined), each a dict tagged by "reason" (e.g. SmallBOverA).
/// - chi2_per_dof, dof, n_points, range (the x range used), box_length,
///   iterations, converged, covariance, scaled_by_chi2, error_source,
///   residual_autocorrelation_time.
/// - outcome: the whole protocol as fit.json's: both models, the start
///   search, the fits with the start moved by -50 % and +50 % (the
///   systematic error of the start), why exp2 was rejected.
///
/// Raises ValueError for bad input (lengths that differ, a non-finite value,
/// x not increasing, too few points in range).
#[pyfunction]
#[pyo3(signature = (x, g, L, sigma = None))]
#[allow(non_snake_case)] // `L` is the physicist's name of the box side.
pub fn fit<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    g: &Bound<'py, PyAny>,
    L: f64,
    sigma: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let x = floats("x", x)?;
    let g = floats("g", g)?;
    let sigma = match sigma {
        Some(s) if !s.is_none() => Some(floats("sigma", s)?),
        _ => None,
    };
    let value = py.detach(|| fit_value(&x, &g, L, sigma.as_deref()))?;
    json_to_py(py, &value)
}

/// Fit a power law y = c x^a by weighted least squares in log-log
/// (jam_fit::fit_power, what `jam fit --model power` and `jam sweep` use:
/// xi, eta against the rate). x and y are positive, as numpy arrays or
/// lists, in any order (sorted by x first); sigma: optional standard
/// errors of y (without them the errors are scaled by chi^2/dof).
///
/// Returns a dict: params {c, a}, stderr {c, a} (None where infinite),
/// status (list of reasons it is ill-determined, [] when determined),
/// chi2_per_dof, n_points, range (the x range), scaled_by_chi2,
/// error_source.
///
/// Raises ValueError for bad input (lengths that differ, a value that is
/// not positive and finite, fewer than 3 points).
#[pyfunction]
#[pyo3(signature = (x, y, sigma = None))]
pub fn power_law<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    sigma: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyAny>> {
    let x = floats("x", x)?;
    let y = floats("y", y)?;
    let sigma = match sigma {
        Some(s) if !s.is_none() => Some(floats("sigma", s)?),
        _ => None,
    };
    if x.len() != y.len() || sigma.as_ref().is_some_and(|s| s.len() != x.len()) {
        return Err(PyValueError::new_err(format!(
            "x, y (and sigma) must have the same length, got {} and {}{}",
            x.len(),
            y.len(),
            sigma
                .as_ref()
                .map(|s| format!(" and {}", s.len()))
                .unwrap_or_default()
        )));
    }
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    let (xs, ys) = (pick(&x), pick(&y));
    let ss = sigma.as_deref().map(pick);
    let r = py
        .detach(|| jam_fit::fit_power(&xs, &ys, ss.as_deref()))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let finite = |v: f64| {
        if v.is_finite() {
            Value::from(v)
        } else {
            Value::Null
        }
    };
    let value = serde_json::json!({
        "params": {"c": r.params.c, "a": r.params.a},
        "stderr": {"c": finite(r.stderr.c), "a": finite(r.stderr.a)},
        "status": jam_run::fitting::status_json(&r.status),
        "chi2_per_dof": finite(r.chi2_per_dof),
        "n_points": r.n_points,
        "range": [r.range.0, r.range.1],
        "scaled_by_chi2": r.scaled_by_chi2,
        "error_source": format!("{:?}", r.error_source),
    });
    json_to_py(py, &value)
}

/// The jackknife standard error of a quantity from its leave-one-block-out
/// estimates theta_i (the quantity computed with block i left out, n
/// blocks): sigma = sqrt((n - 1)/n * sum_i (theta_i - mean)^2)
/// (jam_fit::jackknife_error, the error `jam run` gives its fit
/// parameters over blocks of frames). estimates: a numpy array or a list
/// of numbers.
///
/// Raises ValueError for fewer than 2 estimates or a value that is not
/// finite.
#[pyfunction]
pub fn jackknife_error(estimates: &Bound<'_, PyAny>) -> PyResult<f64> {
    let estimates = floats("estimates", estimates)?;
    jam_fit::jackknife_error(&estimates).map_err(|e| PyValueError::new_err(e.to_string()))
}
