//! The error type for bad input.

/// Why a fit (or a helper) refused its input.
///
/// Every variant names the offending argument and, where there is one, the
/// index and value, so the message can be shown to a user as it is. These are
/// *input* errors; a fit that runs but cannot determine its parameters is not an
/// error but a [`crate::FitStatus::IllDetermined`] report.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// An input slice does not have the length of `x`.
    #[error("{what} has length {got}, but x has length {expected}")]
    LengthMismatch {
        /// Which argument (`"y"`, `"sigma"`, ...).
        what: &'static str,
        /// The length of `x`.
        expected: usize,
        /// The length that was passed.
        got: usize,
    },
    /// A value is NaN or infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NonFinite {
        /// Which argument (`"x"`, `"y"`, `"sigma"`).
        what: &'static str,
        /// Index of the first offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// `x` is not strictly increasing.
    #[error("x must be strictly increasing, but x[{index}] = {value} <= x[{}] = {previous}", .index - 1)]
    NotIncreasing {
        /// Index of the first value that is not larger than its predecessor.
        index: usize,
        /// `x[index]`.
        value: f64,
        /// `x[index - 1]`.
        previous: f64,
    },
    /// A standard deviation is zero or negative.
    #[error("sigma[{index}] = {value} must be positive")]
    NonPositiveSigma {
        /// Index of the first offending sigma.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A value that must be logged (power-law fit) is zero or negative.
    #[error("{what}[{index}] = {value} must be positive: a power law is fitted in logs")]
    NonPositiveForLog {
        /// `"x"` or `"y"`.
        what: &'static str,
        /// Index of the first offending value.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The box length `L` is not a positive finite number.
    #[error("box length L = {l} must be positive and finite")]
    InvalidBoxLength {
        /// The value passed.
        l: f64,
    },
    /// The fit range is not a finite interval with `lo < hi` (for the
    /// exponential models also inside `[0, L]`).
    #[error("fit range ({lo}, {hi}) is invalid: need finite lo < hi (within [0, L] for g(x))")]
    InvalidRange {
        /// Lower end passed.
        lo: f64,
        /// Upper end passed.
        hi: f64,
    },
    /// Fewer points in the fit range than the model has parameters plus one
    /// (at least one degree of freedom is needed for the error estimate).
    #[error(
        "{model} fit needs at least {needed} points ({params} parameters + 1), \
         but only {got} lie in the range [{}, {}]", .range.0, .range.1
    )]
    TooFewPoints {
        /// `"exp2"`, `"exp1"` or `"power"`.
        model: &'static str,
        /// Number of model parameters.
        params: usize,
        /// Points needed (`params + 1`).
        needed: usize,
        /// Points found in the range.
        got: usize,
        /// The range that was applied (inclusive at both ends).
        range: (f64, f64),
    },
    /// An externally supplied standard error is negative or not finite.
    #[error("external error for {param} = {value} must be finite and non-negative")]
    InvalidExternalError {
        /// Parameter name.
        param: &'static str,
        /// The value passed.
        value: f64,
    },
    /// The jackknife needs at least two block-deleted estimates.
    #[error("jackknife needs at least 2 block-deleted estimates, got {got}")]
    TooFewJackknifeSamples {
        /// Number of estimates passed.
        got: usize,
    },
}
