//! The paper's fit protocol: exp2, falling back to exp1 on a shorter range.

use crate::error::FitError;
use crate::params::{Exp1Params, Exp2Params};
use crate::report::{FitReport, IllReason};
use crate::symexp::{DEFAULT_X_MIN, fit_exp1, fit_exp2};

/// exp1 is fitted on `x <= EXP1_CUTOFF_OF_MINIMUM * x_min` (SPEC §6).
pub const EXP1_CUTOFF_OF_MINIMUM: f64 = 0.8;
/// Without an interior minimum, exp1 is fitted on `x <= EXP1_CUTOFF_OF_L * L`.
pub const EXP1_CUTOFF_OF_L: f64 = 0.25;
/// A minimum is "interior" when the smoothed data there lie this many
/// standard errors below the smoothed data at `L/2`.
pub const MINIMUM_SIGNIFICANCE: f64 = 5.0;

/// How the upper end of the exp1 range was chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Exp1Cutoff {
    /// `g` has an interior minimum at `x_min`; the range ends at `0.8 x_min`.
    BelowMinimum {
        /// Location of the minimum of the (smoothed) data on `[2, L/2]`.
        x_min: f64,
    },
    /// `g` has no significant interior minimum on `[2, L/2]`; the range ends at `L/4`.
    NoInteriorMinimum,
}

/// Which model the protocol settled on, and why.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelChoice {
    /// exp2 is well determined and is the result.
    Exp2,
    /// exp2 was ill-determined for `reasons`; exp1 was fitted instead on
    /// `[2, cutoff]`.
    Exp1 {
        /// Why exp2 was rejected (its [`crate::FitStatus`] reasons).
        reasons: Vec<IllReason>,
        /// How the exp1 range was chosen.
        cutoff: Exp1Cutoff,
    },
}

/// Result of [`fit_protocol`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolOutcome {
    /// Which model is the result, and why.
    pub choice: ModelChoice,
    /// The exp2 fit on the default range `[2, L/2]` (always done).
    pub exp2: FitReport<Exp2Params>,
    /// The exp1 fit, present exactly when `choice` is [`ModelChoice::Exp1`].
    /// Its own [`FitReport::status`] may again be ill-determined.
    pub exp1: Option<FitReport<Exp1Params>>,
}

/// Location of a significant interior minimum of the data on `[2, L/2]`.
///
/// The data are smoothed with a running mean (half-width `max(1, m/40)`
/// points for `m` points); the minimum is interior when the smoothed value
/// there is more than [`MINIMUM_SIGNIFICANCE`] standard errors below the
/// smoothed value at the last point. Per-point errors are `sigma` or
/// `noise`, multiplied by `sqrt(max(1, 2 tau))`.
fn interior_minimum(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
    noise: f64,
    tau: f64,
) -> Option<f64> {
    let i0 = x.partition_point(|&v| v < DEFAULT_X_MIN);
    let i1 = x.partition_point(|&v| v <= 0.5 * l);
    let m = i1.checked_sub(i0)?;
    if m < 5 {
        return None;
    }
    let hw = (m / 40).max(1);
    let corr = (2.0 * tau).max(1.0);
    let smooth = |k: usize| -> (f64, f64) {
        let a = k.saturating_sub(hw).max(i0);
        let b = (k + hw + 1).min(i1);
        let cnt = (b - a) as f64;
        let mean = y[a..b].iter().sum::<f64>() / cnt;
        let var: f64 = (a..b)
            .map(|i| sigma.map_or(noise, |s| s[i]).powi(2))
            .sum::<f64>();
        (mean, (var * corr).sqrt() / cnt)
    };
    let (mut kmin, mut smin) = (i0, smooth(i0));
    for k in i0 + 1..i1 {
        let s = smooth(k);
        if s.0 < smin.0 {
            kmin = k;
            smin = s;
        }
    }
    let end = smooth(i1 - 1);
    let depth = end.0 - smin.0;
    let err = (smin.1 * smin.1 + end.1 * end.1).sqrt();
    (kmin + 1 < i1 && depth > MINIMUM_SIGNIFICANCE * err).then(|| x[kmin])
}

/// The paper's protocol (SPEC §6): fit exp2 on `[2, L/2]`; if it is
/// ill-determined, fit exp1 on `[2, 0.8 x_min]`, `x_min` the location of the
/// minimum of `g`, or on `[2, L/4]` when `g` has no interior minimum.
///
/// `x_min` is searched on `[2, L/2]` rather than `(0, L/2]` (below 2 the
/// neighbour-shell structure dominates), in the data smoothed by a running
/// mean, and counts as interior only when it lies significantly (5 standard
/// errors) below `g(L/2)`; otherwise noise in a flat tail would produce a
/// spurious minimum.
///
/// # Errors
/// Input errors as [`fit_exp2`]; also from [`fit_exp1`] when its range holds
/// too few points.
///
/// ```
/// use jam_fit::{exp1_model, fit_protocol, Exp1Cutoff, Exp1Params, ModelChoice};
/// // pure exponential (b = 0): exp2 cannot determine ell, exp1 is used on [2, L/4]
/// let truth = Exp1Params { a: 1.0, xi: 3.0, b_bar: 0.0 };
/// let x: Vec<f64> = (1..300).map(|k| k as f64 * 0.5).collect();
/// let y: Vec<f64> = x.iter().map(|&x| exp1_model(x, &truth, 150.0)).collect();
/// let out = fit_protocol(&x, &y, None, 150.0)?;
/// assert!(matches!(out.choice, ModelChoice::Exp1 { cutoff: Exp1Cutoff::NoInteriorMinimum, .. }));
/// let exp1 = out.exp1.unwrap();
/// assert_eq!(exp1.range, (2.0, 37.5));
/// assert!((exp1.params.xi - 3.0).abs() < 1e-6);
/// # Ok::<(), jam_fit::FitError>(())
/// ```
pub fn fit_protocol(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
) -> Result<ProtocolOutcome, FitError> {
    let exp2 = fit_exp2(x, y, sigma, l, None)?;
    if exp2.status.is_ok() {
        return Ok(ProtocolOutcome {
            choice: ModelChoice::Exp2,
            exp2,
            exp1: None,
        });
    }
    let noise = exp2.chi2_per_dof.max(0.0).sqrt();
    let tau = exp2.residual_autocorrelation_time.unwrap_or(0.5);
    let (cutoff, hi) = match interior_minimum(x, y, sigma, l, noise, tau) {
        Some(x_min) => (
            Exp1Cutoff::BelowMinimum { x_min },
            EXP1_CUTOFF_OF_MINIMUM * x_min,
        ),
        None => (Exp1Cutoff::NoInteriorMinimum, EXP1_CUTOFF_OF_L * l),
    };
    let exp1 = fit_exp1(x, y, sigma, l, Some((DEFAULT_X_MIN, hi)))?;
    Ok(ProtocolOutcome {
        choice: ModelChoice::Exp1 {
            reasons: exp2.status.reasons().to_vec(),
            cutoff,
        },
        exp2,
        exp1: Some(exp1),
    })
}
