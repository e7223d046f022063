//! The fit report and the typed verdict on how well a fit is determined.

use serde::{Deserialize, Deserializer, Serialize};

use crate::error::FitError;
use crate::params::{Exp1Params, Exp2Params, FitParams, PowerParams};

/// Read a number that JSON may hold as `null` (serde_json writes a
/// non-finite `f64`, e.g. an infinite relative error, as `null`): `null`
/// reads back as NaN.
fn number_or_nan<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// A parameter name, one of the models' [`FitParams::NAMES`] (an alias,
/// so that serde reads it by matching the known names instead of borrowing
/// from the input).
pub type ParamName = &'static str;

/// Read a parameter name back as the `&'static str` of the model that
/// names it (any of [`FitParams::NAMES`]); another name is an error.
fn parameter_name<'de, D: Deserializer<'de>>(d: D) -> Result<ParamName, D::Error> {
    let name = String::deserialize(d)?;
    [Exp2Params::NAMES, Exp1Params::NAMES, PowerParams::NAMES]
        .iter()
        .flat_map(|names| names.iter())
        .find(|n| **n == name)
        .copied()
        .ok_or_else(|| serde::de::Error::custom(format!("unknown fit parameter {name:?}")))
}

/// exp2 is ill-determined when `ell > ELL_MAX_OVER_L * L` (docs/analysis.md, "Fit models").
pub const ELL_MAX_OVER_L: f64 = 0.4;
/// exp2 is ill-determined when `b / a < MIN_B_OVER_A` (docs/analysis.md, "Fit models"); this includes `b <= 0`.
pub const MIN_B_OVER_A: f64 = 0.01;
/// exp2 is ill-determined when `xi / ell > MAX_XI_OVER_ELL` (docs/analysis.md, "Fit models").
pub const MAX_XI_OVER_ELL: f64 = 0.8;
/// A decay length whose relative standard error exceeds this is ill-determined
/// (docs/analysis.md, "Fit models", for `ell` in exp2; also applied to `xi` in exp1).
pub const MAX_RELATIVE_ERROR: f64 = 0.5;
/// Reciprocal condition number of the column-normalised weighted Jacobian
/// below which it is treated as singular.
pub const SINGULAR_RCOND: f64 = 1e-10;

/// Where the standard errors in [`FitReport::stderr`] come from.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "source", rename_all = "snake_case")]
#[non_exhaustive]
pub enum ErrorSource {
    /// Square roots of the diagonal of the least-squares covariance
    /// `(J^T W J)^{-1}`, scaled by `chi^2/dof` when no sigmas were given
    /// (see [`FitReport::scaled_by_chi2`]). Residuals showed no significant
    /// autocorrelation, or there were too few points to tell.
    Covariance,
    /// As [`ErrorSource::Covariance`], multiplied by `factor = sqrt(2 tau)`
    /// because the residuals are autocorrelated with integrated
    /// autocorrelation time `tau` (in points; see
    /// [`FitReport::residual_autocorrelation_time`]).
    CovarianceInflated {
        /// The factor the covariance errors were multiplied by (`> 1`).
        factor: f64,
    },
    /// Supplied by the caller (e.g. a jackknife over blocks of frames, see
    /// [`crate::jackknife_params`]) via [`FitReport::with_external_errors`].
    External,
}

/// Why a fit is ill-determined.
///
/// In JSON (summary.json, fit.json) a reason is an object tagged by its
/// name, e.g. `{"reason": "SmallBOverA", "ratio": 0.004}`; a non-finite
/// number is written as `null` and read back as NaN.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason")]
#[non_exhaustive]
pub enum IllReason {
    /// exp2: `ell > 0.4 L`: the long decay is comparable to the half box and
    /// cannot be told from its periodic image or a constant.
    EllNearHalfBox {
        /// Fitted `ell`.
        #[serde(deserialize_with = "number_or_nan")]
        ell: f64,
        /// Box length.
        #[serde(deserialize_with = "number_or_nan")]
        l: f64,
    },
    /// exp2: `b / a < 0.01` (including `b <= 0`): the negative term is not
    /// supported by the data.
    SmallBOverA {
        /// Fitted `b / a`.
        #[serde(deserialize_with = "number_or_nan")]
        ratio: f64,
    },
    /// exp2: `xi / ell > 0.8`: the two decay lengths are too close to be separated.
    XiOverEllLarge {
        /// Fitted `xi / ell`.
        #[serde(deserialize_with = "number_or_nan")]
        ratio: f64,
    },
    /// A decay length has relative standard error above 50 % (`ell` in exp2,
    /// `xi` in exp1).
    LargeRelativeError {
        /// Parameter name (`"ell"` or `"xi"`).
        #[serde(deserialize_with = "parameter_name")]
        param: ParamName,
        /// `stderr / value`.
        #[serde(deserialize_with = "number_or_nan")]
        relative_error: f64,
    },
    /// exp1: `xi > 0.4 L`: the decay cannot be told from the constant offset.
    XiNearHalfBox {
        /// Fitted `xi`.
        #[serde(deserialize_with = "number_or_nan")]
        xi: f64,
        /// Box length.
        #[serde(deserialize_with = "number_or_nan")]
        l: f64,
    },
    /// An amplitude that must be `>= 0` sits at its bound 0: the
    /// unconstrained optimum has it negative, so the constrained optimum lies
    /// on the boundary and the term is absent from the data. Its partner
    /// decay length is then undetermined (reported with infinite error, value
    /// from the start-value scan).
    AmplitudeAtBound {
        /// Parameter name (`"a"` or `"b"`).
        #[serde(deserialize_with = "parameter_name")]
        param: ParamName,
        /// The (negative) value of the unconstrained optimum.
        #[serde(deserialize_with = "number_or_nan")]
        unconstrained: f64,
    },
    /// Removing the term of amplitude `param` (for exp2: `b`, i.e. fitting
    /// `b = 0`; for exp1: `a`, i.e. fitting the constant `-b_bar` alone)
    /// raises chi^2 by only `delta_chi2` (in units of the error variance),
    /// less than [`crate::MIN_TERM_DELTA_CHI2`]: the term is not supported
    /// by the data.
    TermNotSignificant {
        /// Amplitude of the term (`"b"`).
        #[serde(deserialize_with = "parameter_name")]
        param: ParamName,
        /// chi^2 without the term minus chi^2 with it, over the error variance.
        #[serde(deserialize_with = "number_or_nan")]
        delta_chi2: f64,
    },
    /// The chi^2 surface is not quadratic on the scale of the error bars, so
    /// the covariance errors cannot be trusted: moving by ±2 standard errors
    /// of `param` along its error-ellipse direction raises chi^2 by `ratio`
    /// times the quadratic prediction (4), with `ratio` outside `[1/2, 2]`.
    NonQuadraticChi2 {
        /// Parameter name.
        #[serde(deserialize_with = "parameter_name")]
        param: ParamName,
        /// Actual / predicted rise of chi^2 (the one furthest from 1).
        #[serde(deserialize_with = "number_or_nan")]
        ratio: f64,
    },
    /// The Jacobian at the optimum is (numerically) singular: some parameter
    /// combination is not constrained by the data at all. Standard errors are
    /// then infinite.
    SingularJacobian,
    /// The Levenberg–Marquardt refinement did not report convergence.
    NotConverged,
}

impl IllReason {
    /// `true` for reasons that are not decided from the parameter values and
    /// their standard errors, but from the fit itself (convergence, Jacobian,
    /// constraint, shape of chi^2); they are kept when the errors are replaced
    /// by external ones.
    pub fn is_structural(&self) -> bool {
        matches!(
            self,
            IllReason::SingularJacobian
                | IllReason::NotConverged
                | IllReason::AmplitudeAtBound { .. }
                | IllReason::NonQuadraticChi2 { .. }
                | IllReason::TermNotSignificant { .. }
        )
    }
}

/// The verdict on a fit.
///
/// In JSON the list of its reasons: `[]` for [`FitStatus::Ok`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "Vec<IllReason>", from = "Vec<IllReason>")]
pub enum FitStatus {
    /// The parameters are determined by the data.
    Ok,
    /// The fit ran but is not to be trusted, for the reasons listed (never empty).
    IllDetermined(Vec<IllReason>),
}

impl From<FitStatus> for Vec<IllReason> {
    fn from(s: FitStatus) -> Self {
        s.reasons().to_vec()
    }
}

impl From<Vec<IllReason>> for FitStatus {
    fn from(r: Vec<IllReason>) -> Self {
        FitStatus::from_reasons(r)
    }
}

impl FitStatus {
    /// `true` for [`FitStatus::Ok`].
    pub fn is_ok(&self) -> bool {
        matches!(self, FitStatus::Ok)
    }
    /// The reasons (empty for [`FitStatus::Ok`]).
    pub fn reasons(&self) -> &[IllReason] {
        match self {
            FitStatus::Ok => &[],
            FitStatus::IllDetermined(r) => r,
        }
    }
    pub(crate) fn from_reasons(r: Vec<IllReason>) -> Self {
        if r.is_empty() {
            FitStatus::Ok
        } else {
            FitStatus::IllDetermined(r)
        }
    }
}

/// Everything a fit reports. `P` is [`Exp2Params`], [`Exp1Params`] or
/// [`PowerParams`].
///
/// Serialisable (fit.json holds the reports of a run's protocol): a
/// non-finite error is written as `null`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitReport<P> {
    /// Best-fit parameters.
    pub params: P,
    /// One-standard-deviation errors of [`FitReport::params`]; see
    /// [`FitReport::error_source`] for where they come from. Infinite when the
    /// Jacobian is singular, and for an amplitude at its bound and the then
    /// undetermined decay length ([`IllReason::AmplitudeAtBound`]).
    pub stderr: P,
    /// Covariance matrix of the parameters in field order of `P`
    /// ([`FitParams::NAMES`]), including any inflation factor squared, but not
    /// replaced by external errors. `None` when the Jacobian is singular or
    /// an amplitude is at its bound.
    pub covariance: Option<Vec<Vec<f64>>>,
    /// `chi^2 / dof` with the given sigmas; without sigmas (unit weights) this
    /// is the residual variance, the estimate of `sigma^2` per point.
    pub chi2_per_dof: f64,
    /// Degrees of freedom, `n_points - number of parameters`.
    pub dof: usize,
    /// Number of data points used (those with `range.0 <= x <= range.1`).
    pub n_points: usize,
    /// The range of `x` applied, inclusive at both ends.
    pub range: (f64, f64),
    /// Box length `L` used (exp models); `None` for power laws.
    pub box_length: Option<f64>,
    /// Number of residual evaluations of the Levenberg–Marquardt refinement
    /// (0 for the power law, which is linear in logs).
    pub iterations: usize,
    /// Whether the refinement reported convergence (always `true` for the
    /// power law).
    pub converged: bool,
    /// `true` when no sigmas were given and the covariance was scaled by
    /// `chi^2/dof`; `false` when the given sigmas were taken as they are.
    pub scaled_by_chi2: bool,
    /// Where [`FitReport::stderr`] comes from.
    pub error_source: ErrorSource,
    /// Integrated autocorrelation time `tau` of the weighted residuals, in
    /// units of points (`0.5` for independent residuals), from the
    /// autocorrelation summed up to a self-consistent window (Sokal). `None`
    /// with fewer than 20 points: then a correlation of the errors cannot be
    /// detected, and if the points are correlated the errors are understated.
    pub residual_autocorrelation_time: Option<f64>,
    /// Whether the fit determines its parameters.
    pub status: FitStatus,
}

/// Rules that decide from the parameters and their errors whether a fit is
/// ill-determined; implemented per model.
pub trait IllDetermination: FitParams {
    /// The parameter-based reasons (not [`IllReason::is_structural`] ones).
    fn ill_reasons(&self, stderr: &Self, box_length: Option<f64>) -> Vec<IllReason>;
}

impl IllDetermination for Exp2Params {
    fn ill_reasons(&self, se: &Self, box_length: Option<f64>) -> Vec<IllReason> {
        let mut r = Vec::new();
        if let Some(l) = box_length
            && self.ell > ELL_MAX_OVER_L * l
        {
            r.push(IllReason::EllNearHalfBox { ell: self.ell, l });
        }
        let ratio = self.b / self.a;
        if !(ratio >= MIN_B_OVER_A) {
            r.push(IllReason::SmallBOverA { ratio });
        }
        let q = self.xi / self.ell;
        if q > MAX_XI_OVER_ELL {
            r.push(IllReason::XiOverEllLarge { ratio: q });
        }
        let rel = se.ell / self.ell;
        if !(rel <= MAX_RELATIVE_ERROR) {
            r.push(IllReason::LargeRelativeError {
                param: "ell",
                relative_error: rel,
            });
        }
        r
    }
}

impl IllDetermination for Exp1Params {
    fn ill_reasons(&self, se: &Self, box_length: Option<f64>) -> Vec<IllReason> {
        let mut r = Vec::new();
        if let Some(l) = box_length
            && self.xi > ELL_MAX_OVER_L * l
        {
            r.push(IllReason::XiNearHalfBox { xi: self.xi, l });
        }
        let rel = se.xi / self.xi;
        if !(rel <= MAX_RELATIVE_ERROR) {
            r.push(IllReason::LargeRelativeError {
                param: "xi",
                relative_error: rel,
            });
        }
        r
    }
}

impl IllDetermination for PowerParams {
    fn ill_reasons(&self, _se: &Self, _box_length: Option<f64>) -> Vec<IllReason> {
        Vec::new()
    }
}

impl<P: IllDetermination> FitReport<P> {
    /// Replace the standard errors by externally estimated ones (e.g. a
    /// jackknife over blocks of frames, [`crate::jackknife_params`]), which
    /// are the better source for correlated data. Sets
    /// [`FitReport::error_source`] to [`ErrorSource::External`] and
    /// re-evaluates [`FitReport::status`] with the new errors (structural
    /// reasons such as a singular Jacobian are kept).
    ///
    /// # Errors
    /// [`FitError::InvalidExternalError`] if an error is negative or not finite.
    ///
    /// ```
    /// use jam_fit::{fit_power, jackknife_params, ErrorSource, PowerParams};
    /// let x = [1.0, 2.0, 4.0, 8.0, 16.0];
    /// let y: Vec<f64> = x.iter().map(|&x: &f64| 2.0 * x.powf(-0.4)).collect();
    /// let fit = fit_power(&x, &y, None)?;
    /// // block-deleted estimates from a jackknife over frames (made up here)
    /// let blocks = [PowerParams { c: 2.01, a: -0.41 }, PowerParams { c: 1.99, a: -0.39 },
    ///               PowerParams { c: 2.00, a: -0.40 }];
    /// let fit = fit.with_external_errors(jackknife_params(&blocks)?)?;
    /// assert_eq!(fit.error_source, ErrorSource::External);
    /// assert!(fit.stderr.a > 0.0);
    /// # Ok::<(), jam_fit::FitError>(())
    /// ```
    pub fn with_external_errors(mut self, stderr: P) -> Result<Self, FitError> {
        for (name, v) in P::NAMES.iter().zip(stderr.to_vec()) {
            if !(v.is_finite() && v >= 0.0) {
                return Err(FitError::InvalidExternalError {
                    param: name,
                    value: v,
                });
            }
        }
        let mut reasons: Vec<IllReason> = self
            .status
            .reasons()
            .iter()
            .copied()
            .filter(IllReason::is_structural)
            .collect();
        reasons.extend(self.params.ill_reasons(&stderr, self.box_length));
        self.stderr = stderr;
        self.error_source = ErrorSource::External;
        self.status = FitStatus::from_reasons(reasons);
        Ok(self)
    }
}
