//! Transport coefficients and ratios with propagated errors.
//!
//! The steady-state viscosities of docs/model.md ("Observables") are `eta_p = p / gammadot` and
//! `eta = sigma / gammadot`, with `p` and `sigma` time averages carrying a
//! blocking error bar ([`crate::blocking::block_average`]) and the shear rate
//! imposed exactly.
//!
//! ```
//! use jam_observables::blocking::block_average;
//! use jam_observables::transport::transport_coefficient;
//!
//! let pressure = [2.0e-3, 2.2e-3, 1.9e-3, 2.1e-3, 2.0e-3, 1.8e-3, 2.2e-3, 2.0e-3];
//! let p = block_average(&pressure)?.measurement();
//! let eta_p = transport_coefficient(p, 1.0e-5)?;
//! println!("eta_p = {} +/- {}", eta_p.value, eta_p.error);
//! # Ok::<(), jam_observables::StatsError>(())
//! ```

use crate::error::StatsError;

/// A value with its one-standard-deviation error bar.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Best estimate.
    pub value: f64,
    /// Standard error (non-negative; the sign is ignored by the functions
    /// here).
    pub error: f64,
}

impl Measurement {
    /// A measurement `value +/- error`.
    pub fn new(value: f64, error: f64) -> Self {
        Self { value, error }
    }

    /// `|error / value|`; infinite for a zero value with non-zero error,
    /// NaN for `0 +/- 0`.
    pub fn relative_error(&self) -> f64 {
        (self.error / self.value).abs()
    }
}

impl From<&crate::blocking::BlockingEstimate> for Measurement {
    fn from(est: &crate::blocking::BlockingEstimate) -> Self {
        est.measurement()
    }
}

/// A transport coefficient `stress / shear_rate` (`eta_p = p / gammadot` or
/// `eta = sigma / gammadot`), the shear rate taken as exact:
/// error `|stress.error / shear_rate|`.
///
/// # Errors
/// [`StatsError::InvalidShearRate`] if `shear_rate` is zero or not finite
/// (rather than returning infinity or NaN); [`StatsError::NonFiniteInput`] if
/// the stress value or error is not finite.
///
/// # Example
/// ```
/// use jam_observables::transport::{transport_coefficient, Measurement};
///
/// let eta = transport_coefficient(Measurement::new(3.0e-4, 2.0e-5), 1.0e-4)?;
/// assert!((eta.value - 3.0).abs() < 1e-12);
/// assert!((eta.error - 0.2).abs() < 1e-12);
/// assert!(transport_coefficient(Measurement::new(1.0, 0.1), 0.0).is_err());
/// # Ok::<(), jam_observables::StatsError>(())
/// ```
pub fn transport_coefficient(
    stress: Measurement,
    shear_rate: f64,
) -> Result<Measurement, StatsError> {
    if shear_rate == 0.0 || !shear_rate.is_finite() {
        return Err(StatsError::InvalidShearRate { shear_rate });
    }
    check_finite(&stress, "stress value", "stress error")?;
    Ok(Measurement {
        value: stress.value / shear_rate,
        error: (stress.error / shear_rate).abs(),
    })
}

/// The ratio `a / b` with first-order (linear, "delta method") error
/// propagation:
///
/// `var(a/b) = error_a^2 / b^2 + a^2 error_b^2 / b^4 - 2 a cov(a, b) / b^3`,
///
/// i.e. `r^2 [(e_a/a)^2 + (e_b/b)^2 - 2 cov/(a b)]` written so that `a = 0`
/// is fine. Pass `covariance = 0` for independent measurements. For two means
/// from the same run (say `sigma` and `p`, for `mu = sigma / p`) the means are
/// correlated; blocking gives their covariance as
/// `(E[a+b]^2 - E[a]^2 - E[b]^2) / 2`, with `E[x]` the
/// [`crate::blocking::block_average`] error of series `x`. The linearisation
/// is good while `e_b / |b|` is small (say below 10%); beyond that the
/// ratio's distribution is skewed and the error is only indicative. The
/// returned value is `a.value / b.value`; the mean of `a / b` over the
/// fluctuations differs from it at second order, by
/// `r (e_b/b)^2 - cov / b^2`, which is negligible next to the error when
/// `e_b / |b|` is small.
///
/// # Errors
/// [`StatsError::ZeroDenominator`] if `b.value == 0`;
/// [`StatsError::NonFiniteInput`] for a NaN or infinite input;
/// [`StatsError::InconsistentCovariance`] if
/// `|covariance| > |error_a error_b|` (beyond rounding).
///
/// # Example
/// ```
/// use jam_observables::transport::{ratio, Measurement};
///
/// // (10 +/- 1) / (2 +/- 0.1), independent: 5 * sqrt(0.1^2 + 0.05^2)
/// let r = ratio(Measurement::new(10.0, 1.0), Measurement::new(2.0, 0.1), 0.0)?;
/// assert!((r.value - 5.0).abs() < 1e-12);
/// assert!((r.error - 5.0 * 0.0125_f64.sqrt()).abs() < 1e-12);
/// # Ok::<(), jam_observables::StatsError>(())
/// ```
pub fn ratio(a: Measurement, b: Measurement, covariance: f64) -> Result<Measurement, StatsError> {
    check_finite(&a, "numerator value", "numerator error")?;
    check_finite(&b, "denominator value", "denominator error")?;
    if !covariance.is_finite() {
        return Err(StatsError::NonFiniteInput {
            what: "covariance",
            value: covariance,
        });
    }
    if b.value == 0.0 {
        return Err(StatsError::ZeroDenominator);
    }
    let bound = (a.error * b.error).abs();
    if covariance.abs() > bound * (1.0 + 1e-12) {
        return Err(StatsError::InconsistentCovariance { covariance, bound });
    }
    let r = a.value / b.value;
    // Partial derivatives of a/b.
    let da = 1.0 / b.value;
    let db = -r / b.value;
    let var =
        da * da * a.error * a.error + db * db * b.error * b.error + 2.0 * da * db * covariance;
    Ok(Measurement {
        value: r,
        error: var.max(0.0).sqrt(),
    })
}

fn check_finite(
    m: &Measurement,
    what_value: &'static str,
    what_error: &'static str,
) -> Result<(), StatsError> {
    if !m.value.is_finite() {
        return Err(StatsError::NonFiniteInput {
            what: what_value,
            value: m.value,
        });
    }
    if !m.error.is_finite() {
        return Err(StatsError::NonFiniteInput {
            what: what_error,
            value: m.error,
        });
    }
    Ok(())
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use rand::{Rng, SeedableRng};
    use rand_xoshiro::Xoshiro256PlusPlus;

    fn gauss(rng: &mut Xoshiro256PlusPlus) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random::<f64>();
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }

    #[test]
    fn transport_coefficient_by_hand() {
        let eta = transport_coefficient(Measurement::new(2.0e-3, 1.0e-4), 1.0e-5).unwrap();
        assert_relative_eq!(eta.value, 200.0, max_relative = 1e-14);
        assert_relative_eq!(eta.error, 10.0, max_relative = 1e-14);
        // Reversed shear: both stress and rate flip sign in practice; the
        // error stays positive.
        let eta = transport_coefficient(Measurement::new(-2.0e-3, 1.0e-4), -1.0e-5).unwrap();
        assert_relative_eq!(eta.value, 200.0, max_relative = 1e-14);
        assert_relative_eq!(eta.error, 10.0, max_relative = 1e-14);
        let eta = transport_coefficient(Measurement::new(2.0e-3, 1.0e-4), -1.0e-5).unwrap();
        assert_relative_eq!(eta.value, -200.0, max_relative = 1e-14);
        assert!(eta.error > 0.0);
        assert_relative_eq!(eta.relative_error(), 0.05, max_relative = 1e-12);
    }

    #[test]
    fn transport_coefficient_rejects_bad_shear_rate() {
        let p = Measurement::new(1.0, 0.1);
        for rate in [0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            match transport_coefficient(p, rate) {
                Err(StatsError::InvalidShearRate { shear_rate }) => {
                    assert!(shear_rate.to_bits() == rate.to_bits() || rate.is_nan());
                }
                other => panic!("rate {rate}: expected InvalidShearRate, got {other:?}"),
            }
        }
        assert!(matches!(
            transport_coefficient(Measurement::new(f64::NAN, 0.1), 1.0),
            Err(StatsError::NonFiniteInput {
                what: "stress value",
                ..
            })
        ));
        assert!(matches!(
            transport_coefficient(Measurement::new(1.0, f64::INFINITY), 1.0),
            Err(StatsError::NonFiniteInput {
                what: "stress error",
                ..
            })
        ));
    }

    #[test]
    fn ratio_by_hand() {
        // r = 2; var = 0.09/9 + 4 * 0.04/9 - 2 * (2/9) * 0.03 = 0.0144444...
        let r = ratio(Measurement::new(6.0, 0.3), Measurement::new(3.0, 0.2), 0.03).unwrap();
        assert_relative_eq!(r.value, 2.0, max_relative = 1e-15);
        assert_relative_eq!(r.error, (0.13_f64 / 9.0).sqrt(), max_relative = 1e-12);
        // Independent.
        let r = ratio(Measurement::new(6.0, 0.3), Measurement::new(3.0, 0.2), 0.0).unwrap();
        assert_relative_eq!(r.error, (0.25_f64 / 9.0).sqrt(), max_relative = 1e-12);
        // Zero numerator is fine: error e_a / |b|.
        let r = ratio(Measurement::new(0.0, 1.0), Measurement::new(-2.0, 0.5), 0.0).unwrap();
        assert_eq!(r.value, -0.0);
        assert_relative_eq!(r.error, 0.5, max_relative = 1e-15);
        // Perfect correlation a = 2 b: the ratio is exact.
        let r = ratio(Measurement::new(2.0, 0.2), Measurement::new(1.0, 0.1), 0.02).unwrap();
        assert_relative_eq!(r.value, 2.0);
        assert!(r.error < 1e-7, "{}", r.error);
    }

    #[test]
    fn ratio_rejects_bad_input() {
        let a = Measurement::new(1.0, 0.1);
        assert_eq!(
            ratio(a, Measurement::new(0.0, 0.1), 0.0),
            Err(StatsError::ZeroDenominator)
        );
        assert!(matches!(
            ratio(a, Measurement::new(1.0, 0.1), 0.02),
            Err(StatsError::InconsistentCovariance { .. })
        ));
        assert!(matches!(
            ratio(a, a, f64::NAN),
            Err(StatsError::NonFiniteInput {
                what: "covariance",
                ..
            })
        ));
        assert!(matches!(
            ratio(a, Measurement::new(f64::INFINITY, 0.1), 0.0),
            Err(StatsError::NonFiniteInput {
                what: "denominator value",
                ..
            })
        ));
    }

    /// Draws correlated Gaussian (a, b) and compares the spread of a/b with
    /// the first-order propagated error.
    #[test]
    fn ratio_error_matches_monte_carlo() {
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(42);
        let samples = 200_000;
        for (a, b, corr) in [
            (
                Measurement::new(5.0, 0.05),
                Measurement::new(2.0, 0.04),
                0.0,
            ),
            (
                Measurement::new(5.0, 0.05),
                Measurement::new(2.0, 0.04),
                0.6,
            ),
            (
                Measurement::new(-1.0, 0.02),
                Measurement::new(4.0, 0.08),
                -0.7,
            ),
            (
                Measurement::new(0.0, 0.01),
                Measurement::new(1.0, 0.01),
                0.3,
            ),
        ] {
            let cov = corr * a.error * b.error;
            let r = ratio(a, b, cov).unwrap();
            let (mut sum, mut sum2) = (0.0, 0.0);
            for _ in 0..samples {
                let (z1, z2) = (gauss(&mut rng), gauss(&mut rng));
                let x = a.value + a.error * z1;
                let y = b.value + b.error * (corr * z1 + (1.0 - corr * corr).sqrt() * z2);
                let q = x / y;
                sum += q;
                sum2 += q * q;
            }
            let mean = sum / samples as f64;
            let sd = (sum2 / samples as f64 - mean * mean).sqrt();
            // Sampling error of sd is 1/sqrt(2 * 2e5) = 0.16%; the
            // linearisation error is O((e_b/b)^2), here below 0.1%.
            assert_relative_eq!(r.error, sd, max_relative = 0.01);
            // The value a/b is the first-order estimate; E[a/b] differs at
            // second order: r (e_b/b)^2 - cov/b^2.
            let second_order =
                r.value + r.value * (b.error / b.value).powi(2) - cov / b.value.powi(2);
            assert!((mean - second_order).abs() < 5.0 * sd / (samples as f64).sqrt());

            let eta = transport_coefficient(a, 1.0e-3).unwrap();
            assert_relative_eq!(eta.error, a.error * 1.0e3, max_relative = 1e-14);
        }
    }
}
