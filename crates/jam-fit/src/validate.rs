//! Input checks shared by all fits.

use crate::error::FitError;

fn check_finite(what: &'static str, v: &[f64]) -> Result<(), FitError> {
    match v.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((index, &value)) => Err(FitError::NonFinite { what, index, value }),
        None => Ok(()),
    }
}

/// Check lengths, finiteness, strictly increasing `x` and positive sigmas.
pub(crate) fn check_xy(x: &[f64], y: &[f64], sigma: Option<&[f64]>) -> Result<(), FitError> {
    if y.len() != x.len() {
        return Err(FitError::LengthMismatch {
            what: "y",
            expected: x.len(),
            got: y.len(),
        });
    }
    if let Some(s) = sigma
        && s.len() != x.len()
    {
        return Err(FitError::LengthMismatch {
            what: "sigma",
            expected: x.len(),
            got: s.len(),
        });
    }
    check_finite("x", x)?;
    check_finite("y", y)?;
    if let Some(s) = sigma {
        check_finite("sigma", s)?;
        if let Some((index, &value)) = s.iter().enumerate().find(|(_, v)| !(**v > 0.0)) {
            return Err(FitError::NonPositiveSigma { index, value });
        }
    }
    for i in 1..x.len() {
        if !(x[i] > x[i - 1]) {
            return Err(FitError::NotIncreasing {
                index: i,
                value: x[i],
                previous: x[i - 1],
            });
        }
    }
    Ok(())
}

pub(crate) fn check_box(l: f64) -> Result<(), FitError> {
    if l.is_finite() && l > 0.0 {
        Ok(())
    } else {
        Err(FitError::InvalidBoxLength { l })
    }
}

pub(crate) fn check_range(r: (f64, f64)) -> Result<(), FitError> {
    if r.0.is_finite() && r.1.is_finite() && r.0 < r.1 {
        Ok(())
    } else {
        Err(FitError::InvalidRange { lo: r.0, hi: r.1 })
    }
}

/// Indices `lo..hi` (half-open) of the points with `range.0 <= x <= range.1`
/// (x is increasing, so they are contiguous).
pub(crate) fn select(x: &[f64], range: (f64, f64)) -> (usize, usize) {
    let lo = x.partition_point(|&v| v < range.0);
    let hi = x.partition_point(|&v| v <= range.1);
    (lo, hi.max(lo))
}
