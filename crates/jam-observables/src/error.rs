//! The error type of the statistics in this crate, apart from the
//! modules that use it (blocking, transport, rattlers import it from here).

use thiserror::Error;

/// Errors from the statistics in this crate ([`block_average`](crate::block_average),
/// [`crate::transport`], [`crate::rattlers`]).
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum StatsError {
    /// The series to average has no samples.
    #[error("empty series: there is nothing to average")]
    EmptySeries,
    /// The series is too short for any error estimate.
    #[error("too few samples: got {n}, need at least {min} for a blocking error estimate")]
    TooFewSamples {
        /// Samples given.
        n: usize,
        /// Samples needed.
        min: usize,
    },
    /// A sample is NaN or infinite (a blown-up or unfinished run?).
    #[error("sample {index} is not finite ({value}); drop or fix it before averaging")]
    NonFiniteSample {
        /// Index of the first offending sample.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// A transport coefficient was asked for at a zero or non-finite shear rate.
    #[error(
        "shear rate must be finite and non-zero to form a transport coefficient, got {shear_rate}"
    )]
    InvalidShearRate {
        /// The shear rate given.
        shear_rate: f64,
    },
    /// A ratio's denominator has value zero.
    #[error("cannot divide by a measurement whose value is zero")]
    ZeroDenominator,
    /// An input to error propagation is NaN or infinite.
    #[error("{what} is not finite ({value})")]
    NonFiniteInput {
        /// Which input.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A covariance larger than the product of the two errors (Cauchy–Schwarz).
    #[error(
        "covariance {covariance} exceeds the product of the errors {bound} in magnitude; \
         it cannot belong to these two measurements"
    )]
    InconsistentCovariance {
        /// The covariance given.
        covariance: f64,
        /// `|error_a * error_b|`.
        bound: f64,
    },
    /// A contact names a particle index `>= n`.
    #[error("contact {index} = [{i}, {j}] names a particle out of range for n = {n}")]
    ContactOutOfRange {
        /// Position of the contact in the list.
        index: usize,
        /// First particle.
        i: u32,
        /// Second particle.
        j: u32,
        /// Number of particles.
        n: usize,
    },
    /// A contact joins a particle to itself.
    #[error("contact {index} joins particle {particle} to itself")]
    SelfContact {
        /// Position of the contact in the list.
        index: usize,
        /// The particle.
        particle: u32,
    },
}
