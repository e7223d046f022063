//! Reductions for the per-particle hot loops.

/// The largest of `values`, or 0 for none; NaN values are ignored (callers
/// that must catch a NaN check the coordinates it leaves behind).
///
/// Four running maxima in rotation: a single running maximum is a chain of
/// dependent max operations, which made it the slowest part of an Euler
/// update sweep. The maximum is exact in any order, so the result does not
/// depend on how the values are grouped.
///
/// ```
/// use jam_core::max_ignoring_nan;
/// assert_eq!(max_ignoring_nan([0.5, 3.0, f64::NAN, 2.0, 1.0].into_iter()), 3.0);
/// assert_eq!(max_ignoring_nan(std::iter::empty()), 0.0);
/// ```
#[inline(always)]
pub fn max_ignoring_nan(values: impl Iterator<Item = f64>) -> f64 {
    let gt = |m: f64, v: f64| if v > m { v } else { m };
    let (a, b, c, d) = values.fold((0.0, 0.0, 0.0, 0.0), |(a, b, c, d), v| (b, c, d, gt(a, v)));
    gt(gt(a, b), gt(c, d))
}
