//! Error analysis: covariance from the Jacobian, residual autocorrelation,
//! jackknife.

use crate::error::FitError;
use crate::params::FitParams;
use crate::report::SINGULAR_RCOND;
use nalgebra::DMatrix;

/// Fewest residuals for which an autocorrelation time is estimated.
pub const MIN_POINTS_FOR_TAU: usize = 20;

/// Window constant `c` of Sokal's self-consistent window `M >= c tau(M)`.
const SOKAL_C: f64 = 6.0;

/// Covariance `(J^T J)^{-1}` of a (weighted) Jacobian, via the SVD of the
/// column-normalised Jacobian. `None` when a column is zero or the reciprocal
/// condition number is below [`SINGULAR_RCOND`].
pub(crate) fn covariance_from_jacobian(j: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let p = j.ncols();
    let mut norms = Vec::with_capacity(p);
    let mut js = j.clone();
    for (k, mut col) in js.column_iter_mut().enumerate() {
        let n = col.norm();
        if !(n.is_finite() && n > 0.0) {
            return None;
        }
        col /= n;
        norms.push(n);
        debug_assert_eq!(norms.len(), k + 1);
    }
    let svd = js.svd(false, true);
    let s = &svd.singular_values;
    let smax = s.max();
    let smin = s.min();
    if !(smin > SINGULAR_RCOND * smax) {
        return None;
    }
    let v_t = svd.v_t?;
    // (Js^T Js)^{-1} = V S^-2 V^T
    let mut inner = DMatrix::<f64>::zeros(p, p);
    for a in 0..p {
        for b in 0..p {
            let mut acc = 0.0;
            for (k, sk) in s.iter().enumerate() {
                acc += v_t[(k, a)] * v_t[(k, b)] / (sk * sk);
            }
            inner[(a, b)] = acc / (norms[a] * norms[b]);
        }
    }
    if inner.iter().all(|v| v.is_finite()) {
        Some(inner)
    } else {
        None
    }
}

/// Integrated autocorrelation time of a sequence (in units of its index) and
/// the summation window used: `tau = 1/2 + sum_{k=1}^{M} rho_k` with the
/// smallest `M` such that `M >= 6 tau(M)` (Sokal's automatic window), `M` at
/// most `n/4`. `None` for fewer than [`MIN_POINTS_FOR_TAU`] values.
///
/// White noise gives `tau ~ 0.5`; AR(1) noise with coefficient `phi` gives
/// `(1 + phi) / (2 (1 - phi))`.
///
/// ```
/// let r: Vec<f64> = (0..400).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
/// let (tau, _m) = jam_fit::integrated_autocorrelation_time(&r).unwrap();
/// assert!(tau < 0.5); // anti-correlated
/// ```
pub fn integrated_autocorrelation_time(r: &[f64]) -> Option<(f64, usize)> {
    let n = r.len();
    if n < MIN_POINTS_FOR_TAU {
        return None;
    }
    let mean = r.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = r.iter().map(|v| v - mean).collect();
    let c0: f64 = d.iter().map(|v| v * v).sum::<f64>();
    if !(c0 > 0.0 && c0.is_finite()) {
        return Some((0.5, 0));
    }
    let max_m = n / 4;
    let mut tau = 0.5;
    let mut m_used = 0;
    for m in 1..=max_m {
        let ck: f64 = d[..n - m].iter().zip(&d[m..]).map(|(a, b)| a * b).sum();
        tau += ck / c0;
        m_used = m;
        if m as f64 >= SOKAL_C * tau {
            break;
        }
    }
    Some((tau, m_used))
}

/// Decide whether residual autocorrelation is significant and return the
/// inflation factor if so.
///
/// Under independent residuals the estimate `tau - 1/2 = sum_{k<=M} rho_k` has
/// standard deviation about `sqrt(M/n)`; inflation is applied when
/// `tau - 1/2 > 2 sqrt(M/n)`. The factor is `sqrt(2 tau_up)` with the
/// one-sigma upper bound `tau_up = tau (1 + sqrt(2 (2M+1) / n))` (Sokal's
/// variance of the estimate): `tau` from residuals is biased low, because
/// the fit absorbs part of the correlated noise, and it is noisy.
pub(crate) fn inflation(residuals: &[f64]) -> (Option<f64>, Option<f64>) {
    match integrated_autocorrelation_time(residuals) {
        None => (None, None),
        Some((tau, m)) => {
            let n = residuals.len() as f64;
            let m = m.max(1) as f64;
            let threshold = 0.5 + 2.0 * (m / n).sqrt();
            if tau > threshold {
                let tau_up = tau * (1.0 + (2.0 * (2.0 * m + 1.0) / n).sqrt());
                (Some(tau), Some((2.0 * tau_up).sqrt()))
            } else {
                (Some(tau), None)
            }
        }
    }
}

/// Jackknife standard error from block-deleted estimates `theta_i`
/// (estimate with block `i` left out, `n` blocks):
/// `sigma = sqrt((n-1)/n * sum_i (theta_i - mean)^2)`.
///
/// # Errors
/// [`FitError::TooFewJackknifeSamples`] for fewer than 2 estimates;
/// [`FitError::NonFinite`] for a NaN or infinite estimate.
///
/// ```
/// // estimates 1, 2, 3: mean 2, sum of squares 2, sigma = sqrt(2/3 * 2)
/// let s = jam_fit::jackknife_error(&[1.0, 2.0, 3.0]).unwrap();
/// assert!((s - (4.0f64 / 3.0).sqrt()).abs() < 1e-15);
/// ```
pub fn jackknife_error(estimates: &[f64]) -> Result<f64, FitError> {
    let n = estimates.len();
    if n < 2 {
        return Err(FitError::TooFewJackknifeSamples { got: n });
    }
    if let Some((index, &value)) = estimates.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FitError::NonFinite {
            what: "estimates",
            index,
            value,
        });
    }
    let nf = n as f64;
    let mean = estimates.iter().sum::<f64>() / nf;
    let ss: f64 = estimates.iter().map(|t| (t - mean) * (t - mean)).sum();
    Ok(((nf - 1.0) / nf * ss).sqrt())
}

/// [`jackknife_error`] applied to every parameter of block-deleted fits,
/// giving a record of errors to pass to
/// [`crate::FitReport::with_external_errors`].
///
/// # Errors
/// As [`jackknife_error`].
pub fn jackknife_params<P: FitParams>(estimates: &[P]) -> Result<P, FitError> {
    if estimates.len() < 2 {
        return Err(FitError::TooFewJackknifeSamples {
            got: estimates.len(),
        });
    }
    let rows: Vec<Vec<f64>> = estimates.iter().map(FitParams::to_vec).collect();
    let mut out = Vec::with_capacity(P::NAMES.len());
    for k in 0..P::NAMES.len() {
        let col: Vec<f64> = rows
            .iter()
            .map(|r| r.get(k).copied().unwrap_or(f64::NAN))
            .collect();
        out.push(jackknife_error(&col)?);
    }
    Ok(P::from_fn(|k| out[k]))
}
