//! The paper's fit protocol: exp2, falling back to exp1 on a shorter range.

use crate::error::FitError;
use crate::params::{Exp1Params, Exp2Params};
use crate::report::{FitReport, IllReason};
use crate::symexp::{DEFAULT_X_MIN, fit_exp1, fit_exp2};

/// exp1 is fitted on `x <= EXP1_CUTOFF_OF_MINIMUM * x_min` (docs/analysis.md, "Fit models").
pub const EXP1_CUTOFF_OF_MINIMUM: f64 = 0.8;
/// Without an interior minimum, exp1 is fitted on `x <= EXP1_CUTOFF_OF_L * L`.
pub const EXP1_CUTOFF_OF_L: f64 = 0.25;
/// A minimum is "interior" when the smoothed data there lie this many
/// standard errors below the smoothed data at `L/2`.
pub const MINIMUM_SIGNIFICANCE: f64 = 5.0;

/// How the upper end of the exp1 range was chosen.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "rule")]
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
    /// exp2 was ill-determined for `reasons`, or its start rule found no
    /// start ([`StartOutcome::converged`] `false`); exp1 was fitted instead
    /// on `[2, cutoff]`.
    Exp1 {
        /// Why exp2 was rejected (its [`crate::FitStatus`] reasons; empty
        /// when exp2 was acceptable but no start satisfied the rule).
        reasons: Vec<IllReason>,
        /// How the exp1 range was chosen.
        cutoff: Exp1Cutoff,
    },
}

/// Result of [`fit_protocol`] and [`fit_protocol_with`].
#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolOutcome {
    /// Which model is the result, and why.
    pub choice: ModelChoice,
    /// The exp2 fit on `[start, L/2]` (always done; `start` is 2 for
    /// [`fit_protocol`], from the [`StartRule`] for [`fit_protocol_with`]).
    pub exp2: FitReport<Exp2Params>,
    /// The exp1 fit: present when `choice` is [`ModelChoice::Exp1`], and
    /// always when [`Protocol::exp1_comparison`] is set (the paper's
    /// comparison). Its own [`FitReport::status`] may again be ill-determined.
    pub exp1: Option<FitReport<Exp1Params>>,
    /// The start of the exp2 range and how it was found.
    pub start: StartOutcome,
    /// `true` when exp2 was accepted although chi^2 is not quadratic along
    /// some parameter ([`IllReason::NonQuadraticChi2`] its only reasons):
    /// its covariance errors are then not to be used; take jackknife (or
    /// profile) intervals instead, as `jam run` does.
    pub non_quadratic: bool,
    /// The chosen model refitted with the start moved by `-shift` and
    /// `+shift` ([`Protocol::start_shift`]), the end kept, for the
    /// systematic error of the start ([`start_systematic`]). Entries are
    /// `None` where that fit failed (too few points); empty when the
    /// protocol asked for no shift.
    pub exp2_shifted: Vec<Option<FitReport<Exp2Params>>>,
    /// The same for exp1 (start 2 moved, end kept), whenever
    /// [`ProtocolOutcome::exp1`] is present: the choice, or the comparison.
    pub exp1_shifted: Vec<Option<FitReport<Exp1Params>>>,
}

/// Where the exp2 fit range starts (docs/analysis.md, "The fit range and
/// its systematic error").
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum StartRule {
    /// A fixed `x`.
    Fixed(f64),
    /// The first data point `x_s >= floor` at which the exp2 fit on
    /// `[x_s, L/2]` is acceptable and `factor * xi <= x_s`, searched point
    /// by point upward to `L/4` (at most [`MAX_START_ITERATIONS`] fits).
    /// Without such a point the start stays at `floor`, unconverged, and
    /// the protocol falls back to exp1.
    MultipleOfXi {
        /// Start over `xi`.
        factor: f64,
        /// Smallest start.
        floor: f64,
    },
}

/// How the start of the exp2 range came out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartOutcome {
    /// The start used.
    pub start: f64,
    /// exp2 fits made to find it (1 for a fixed start).
    pub iterations: usize,
    /// `false` when [`StartRule::MultipleOfXi`] found no start (then the
    /// start is the floor, the fit is the one from there, and the protocol
    /// falls back to exp1).
    pub converged: bool,
}

/// The start rule of [`Protocol::PAPER`]: the exp2 range starts at the
/// first point `x_s >= 2` with `START_XI_MULTIPLE * xi <= x_s`. Chosen from
/// measured g(x) (docs/analysis.md, "The fit range and its systematic
/// error"): at N = 65536, 1e-4 and 5e-5, `ell` grows with the start up to
/// about `2 xi` and is flat past it, so with 3 the -50 % shift for the
/// systematic (`1.5 xi`) stays on that plateau.
pub const START_XI_MULTIPLE: f64 = 3.0;

/// Most exp2 fits made to find a [`StartRule::MultipleOfXi`] start.
pub const MAX_START_ITERATIONS: usize = 400;

/// A fit protocol: where the exp2 range starts, which verdicts reject exp2,
/// and the start shift for the systematic error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Protocol {
    /// The start of the exp2 range.
    pub start: StartRule,
    /// Accept exp2 when [`IllReason::NonQuadraticChi2`] is its only reason
    /// (the errors then come from a jackknife, not the covariance).
    pub accept_non_quadratic: bool,
    /// Relative shift of the start (0.5: refit from `0.5 start` and
    /// `1.5 start`); 0 for none.
    pub start_shift: f64,
    /// Fit exp1 beside an accepted exp2 (the paper's comparison).
    pub exp1_comparison: bool,
}

impl Protocol {
    /// [`fit_protocol`]: exp2 from `x = 2`, every verdict rejects, no shift.
    pub const FIXED_START: Protocol = Protocol {
        start: StartRule::Fixed(DEFAULT_X_MIN),
        accept_non_quadratic: false,
        start_shift: 0.0,
        exp1_comparison: false,
    };
    /// The protocol of `jam run` and `jam sweep` (docs/analysis.md, "The fit
    /// range and its systematic error"): exp2 from the first point `x_s >= 2`
    /// where it is acceptable with `3 xi <= x_s` ([`START_XI_MULTIPLE`]);
    /// a non-quadratic chi^2 alone does not reject exp2; the start moved by
    /// ±50 % for the systematic error; exp1 always fitted beside it.
    pub const PAPER: Protocol = Protocol {
        start: StartRule::MultipleOfXi {
            factor: START_XI_MULTIPLE,
            floor: DEFAULT_X_MIN,
        },
        accept_non_quadratic: true,
        start_shift: 0.5,
        exp1_comparison: true,
    };

    fn accepts(&self, r: &FitReport<Exp2Params>) -> bool {
        r.status.is_ok()
            || (self.accept_non_quadratic
                && r.status
                    .reasons()
                    .iter()
                    .all(|r| matches!(r, IllReason::NonQuadraticChi2 { .. })))
    }
}

/// Whether a shifted fit counts for the systematic: its verdict is `Ok`, or
/// only [`IllReason::NonQuadraticChi2`]. A start moved out of the range where
/// the model is determined says that the start is not free there, not how
/// much the result moves with it.
pub fn shifted_fit_counts<P>(r: &FitReport<P>) -> bool {
    r.status
        .reasons()
        .iter()
        .all(|r| matches!(r, IllReason::NonQuadraticChi2 { .. }))
}

/// The systematic error of a quantity from the start shift: the largest
/// `|q(shifted) - q(central)|` over the shifted fits that ran and
/// [count](shifted_fit_counts); `None` when none does or a value is not finite.
///
/// ```
/// use jam_fit::{exp2_model, fit_protocol_with, start_systematic, Exp2Params, Protocol};
/// let truth = Exp2Params { a: 1.0, xi: 2.9, b: 0.3, ell: 15.0 };
/// let x: Vec<f64> = (1..300).map(|k| k as f64 * 0.5).collect();
/// let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, 150.0)).collect();
/// let out = fit_protocol_with(&x, &y, None, 150.0, &Protocol::PAPER)?;
/// assert_eq!(out.start.start, 9.0); // the first point past 3 xi = 8.7
/// // exact data: every start gives the truth
/// let sys = start_systematic(&out.exp2, &out.exp2_shifted, |p| p.ell).unwrap();
/// assert!(sys < 1e-6);
/// # Ok::<(), jam_fit::FitError>(())
/// ```
pub fn start_systematic<P>(
    central: &FitReport<P>,
    shifted: &[Option<FitReport<P>>],
    q: impl Fn(&P) -> f64,
) -> Option<f64> {
    let c = q(&central.params);
    let mut worst: Option<f64> = None;
    for r in shifted.iter().flatten().filter(|r| shifted_fit_counts(r)) {
        let d = (q(&r.params) - c).abs();
        if !d.is_finite() {
            return None;
        }
        worst = Some(worst.map_or(d, |w: f64| w.max(d)));
    }
    worst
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

/// The paper's protocol (docs/analysis.md, "Fit models"): fit exp2 on `[2, L/2]`; if it is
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
    fit_protocol_with(x, y, sigma, l, &Protocol::FIXED_START)
}

/// The exp2 fit on `[start, L/2]` with the start found by `rule`.
fn exp2_with_start(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
    protocol: &Protocol,
) -> Result<(FitReport<Exp2Params>, StartOutcome), FitError> {
    let (factor, floor) = match protocol.start {
        StartRule::Fixed(start) => {
            let fit = fit_exp2(x, y, sigma, l, Some((start, 0.5 * l)))?;
            let outcome = StartOutcome {
                start,
                iterations: 1,
                converged: true,
            };
            return Ok((fit, outcome));
        }
        StartRule::MultipleOfXi { factor, floor } => (factor, floor),
    };
    // Scan the starts upward over the data points, from the first at or
    // above the floor, to the first whose exp2 fit is acceptable and has
    // `factor * xi <= start`. The search ends at L/4 (too little of the long
    // term is left beyond it); then the fit from the floor is returned,
    // unconverged, and the protocol falls back to exp1.
    let last = 0.25 * l;
    let mut k = x.partition_point(|&v| v < floor);
    let mut first: Option<FitReport<Exp2Params>> = None;
    let mut fits = 0;
    while k < x.len() && x[k] <= last && fits < MAX_START_ITERATIONS {
        let start = x[k].max(floor);
        let fit = fit_exp2(x, y, sigma, l, Some((start, 0.5 * l)))?;
        fits += 1;
        let wanted = factor * fit.params.xi;
        let acceptable = protocol.accepts(&fit);
        if acceptable && wanted.is_finite() && wanted <= x[k] {
            let outcome = StartOutcome {
                start,
                iterations: fits,
                converged: true,
            };
            return Ok((fit, outcome));
        }
        if first.is_none() {
            first = Some(fit);
        }
        k += 1;
    }
    let outcome = StartOutcome {
        start: floor,
        iterations: fits.max(1),
        converged: false,
    };
    match first {
        Some(fit) => Ok((fit, outcome)),
        None => Ok((fit_exp2(x, y, sigma, l, Some((floor, 0.5 * l)))?, outcome)),
    }
}

/// The starts `(1 - shift) start` and `(1 + shift) start` (none for shift 0).
fn shifted_starts(start: f64, shift: f64) -> Vec<f64> {
    if shift > 0.0 {
        vec![(1.0 - shift) * start, (1.0 + shift) * start]
    } else {
        Vec::new()
    }
}

/// [`fit_protocol`] with a chosen [`Protocol`]: the exp2 range starts as
/// `protocol.start` says; exp2 is the result when it is well determined (or
/// only non-quadratic, with [`Protocol::accept_non_quadratic`]); otherwise
/// exp1 on `[2, 0.8 x_min]` (or `[2, L/4]`). The chosen model is refitted
/// from the shifted starts for [`start_systematic`].
///
/// # Errors
/// As [`fit_protocol`].
pub fn fit_protocol_with(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
    protocol: &Protocol,
) -> Result<ProtocolOutcome, FitError> {
    let (exp2, start) = exp2_with_start(x, y, sigma, l, protocol)?;
    let shifts = shifted_starts(start.start, protocol.start_shift);
    let exp1_range = |exp2: &FitReport<Exp2Params>| {
        let noise = exp2.chi2_per_dof.max(0.0).sqrt();
        let tau = exp2.residual_autocorrelation_time.unwrap_or(0.5);
        match interior_minimum(x, y, sigma, l, noise, tau) {
            Some(x_min) => (
                Exp1Cutoff::BelowMinimum { x_min },
                EXP1_CUTOFF_OF_MINIMUM * x_min,
            ),
            None => (Exp1Cutoff::NoInteriorMinimum, EXP1_CUTOFF_OF_L * l),
        }
    };
    let exp1_shifted_to = |hi: f64| -> Vec<Option<FitReport<Exp1Params>>> {
        shifted_starts(DEFAULT_X_MIN, protocol.start_shift)
            .iter()
            .map(|&s| fit_exp1(x, y, sigma, l, Some((s, hi))).ok())
            .collect()
    };
    // An exp2 that is acceptable but from a start the rule did not reach
    // (no start up to L/4 has `factor * xi <= start`) is not the result.
    if start.converged && protocol.accepts(&exp2) {
        let exp2_shifted = shifts
            .iter()
            .map(|&s| fit_exp2(x, y, sigma, l, Some((s, exp2.range.1))).ok())
            .collect();
        let (exp1, exp1_shifted) = if protocol.exp1_comparison {
            let (_, hi) = exp1_range(&exp2);
            let exp1 = fit_exp1(x, y, sigma, l, Some((DEFAULT_X_MIN, hi))).ok();
            let shifted = if exp1.is_some() {
                exp1_shifted_to(hi)
            } else {
                Vec::new()
            };
            (exp1, shifted)
        } else {
            (None, Vec::new())
        };
        return Ok(ProtocolOutcome {
            choice: ModelChoice::Exp2,
            non_quadratic: !exp2.status.is_ok(),
            exp2,
            exp1,
            start,
            exp2_shifted,
            exp1_shifted,
        });
    }
    let (cutoff, hi) = exp1_range(&exp2);
    let exp1 = fit_exp1(x, y, sigma, l, Some((DEFAULT_X_MIN, hi)))?;
    let exp1_shifted = exp1_shifted_to(hi);
    Ok(ProtocolOutcome {
        choice: ModelChoice::Exp1 {
            reasons: exp2.status.reasons().to_vec(),
            cutoff,
        },
        exp2,
        exp1: Some(exp1),
        start,
        non_quadratic: false,
        exp2_shifted: Vec::new(),
        exp1_shifted,
    })
}
