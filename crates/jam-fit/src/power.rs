//! Power-law fit in logs.

use crate::error::FitError;
use crate::params::PowerParams;
use crate::report::{ErrorSource, FitReport, FitStatus};
use crate::stats::inflation;
use crate::validate::check_xy;

/// Fit `y = c x^a` by weighted linear least squares of `ln y` on `ln x`, with
/// `sigma_{ln y} = sigma_y / y` when `sigma` (standard deviations of `y`) is
/// given; with `None` the points get equal weight in logs and the covariance is
/// scaled by `chi^2/dof`. All points are used; [`FitReport::range`] is
/// `(x_first, x_last)`.
///
/// The fit is linear, so it needs no start value and always "converges". With
/// fewer than 20 points residual autocorrelation cannot be detected
/// ([`FitReport::residual_autocorrelation_time`] is `None`): if the points are
/// correlated (e.g. overlapping windows of one run) the errors are
/// understated; attach jackknife errors with
/// [`FitReport::with_external_errors`].
///
/// # Errors
/// [`FitError`] for mismatched lengths, NaN/infinite values, `x` not strictly
/// increasing, non-positive `x`, `y` or sigma, or fewer than 3 points.
///
/// ```
/// use jam_fit::fit_power;
/// let x = [0.01, 0.02, 0.05, 0.1, 0.2];
/// let y: Vec<f64> = x.iter().map(|&x: &f64| 3.0 * x.powf(-0.415)).collect();
/// let fit = fit_power(&x, &y, None)?;
/// assert!((fit.params.a + 0.415).abs() < 1e-10);
/// assert!((fit.params.c - 3.0).abs() < 1e-10);
/// # Ok::<(), jam_fit::FitError>(())
/// ```
pub fn fit_power(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
) -> Result<FitReport<PowerParams>, FitError> {
    check_xy(x, y, sigma)?;
    for (what, v) in [("x", x), ("y", y)] {
        if let Some((index, &value)) = v.iter().enumerate().find(|(_, v)| !(**v > 0.0)) {
            return Err(FitError::NonPositiveForLog { what, index, value });
        }
    }
    let n = x.len();
    let range = match (x.first(), x.last()) {
        (Some(&a), Some(&b)) => (a, b),
        _ => (0.0, 0.0),
    };
    if n < 3 {
        return Err(FitError::TooFewPoints {
            model: "power",
            params: 2,
            needed: 3,
            got: n,
            range,
        });
    }
    let u: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let v: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    // weights 1 / sigma_ln^2
    let w: Vec<f64> = match sigma {
        Some(s) => s.iter().zip(y).map(|(s, y)| (y / s) * (y / s)).collect(),
        None => vec![1.0; n],
    };
    let sw: f64 = w.iter().sum();
    let ubar = w.iter().zip(&u).map(|(w, u)| w * u).sum::<f64>() / sw;
    let vbar = w.iter().zip(&v).map(|(w, v)| w * v).sum::<f64>() / sw;
    let suu: f64 = (0..n).map(|i| w[i] * (u[i] - ubar) * (u[i] - ubar)).sum();
    let suv: f64 = (0..n).map(|i| w[i] * (u[i] - ubar) * (v[i] - vbar)).sum();
    let a = suv / suu;
    let lnc = vbar - a * ubar;
    let resid: Vec<f64> = (0..n)
        .map(|i| w[i].sqrt() * (v[i] - lnc - a * u[i]))
        .collect();
    let chi2: f64 = resid.iter().map(|r| r * r).sum();
    let dof = n - 2;
    let chi2_per_dof = chi2 / dof as f64;
    let scaled = sigma.is_none();
    let (tau, factor) = inflation(&resid);
    let scale = if scaled { chi2_per_dof } else { 1.0 } * factor.map_or(1.0, |f| f * f);
    // covariance of (ln c, a) with ln c = vbar - a ubar
    let var_a = scale / suu;
    let var_lnc = scale * (1.0 / sw + ubar * ubar / suu);
    let cov_lnc_a = -scale * ubar / suu;
    let c = lnc.exp();
    let covariance = vec![
        vec![c * c * var_lnc, c * cov_lnc_a],
        vec![c * cov_lnc_a, var_a],
    ];
    Ok(FitReport {
        params: PowerParams { c, a },
        stderr: PowerParams {
            c: c * var_lnc.sqrt(),
            a: var_a.sqrt(),
        },
        covariance: Some(covariance),
        chi2_per_dof,
        dof,
        n_points: n,
        range,
        box_length: None,
        iterations: 0,
        converged: true,
        scaled_by_chi2: scaled,
        error_source: factor.map_or(ErrorSource::Covariance, |factor| {
            ErrorSource::CovarianceInflated { factor }
        }),
        residual_autocorrelation_time: tau,
        status: FitStatus::Ok,
    })
}
