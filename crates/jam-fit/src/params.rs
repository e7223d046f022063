//! Parameter records and the model functions.

use std::fmt::Debug;

/// A set of fit parameters that can be handled generically (jackknife,
/// external errors, tables).
///
/// The order of [`FitParams::NAMES`], [`FitParams::to_vec`] and
/// [`FitParams::from_slice`] is the order of the struct fields, and also the
/// row/column order of [`crate::FitReport::covariance`].
pub trait FitParams: Copy + Debug + PartialEq {
    /// Parameter names, in field order.
    const NAMES: &'static [&'static str];
    /// The values, in field order.
    fn to_vec(&self) -> Vec<f64>;
    /// Build from values in field order; `None` if `v` has the wrong length.
    fn from_slice(v: &[f64]) -> Option<Self>;
    /// Build with field `k` (in field order) set to `f(k)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
}

/// Parameters of the two-exponential model **exp2** (docs/analysis.md, "Fit models"; paper Eqs. 12–13):
///
/// `g(x) = f(x) + f(L - x)`, `f(x) = a exp(-x/xi) - b exp(-x/ell)`.
///
/// Lengths `xi`, `ell` are in the units of `x` (usually the small-disk
/// diameter); `a`, `b` in the units of `g`. The physical constraints are
/// `a, b >= 0` and `xi, ell > 0`; the fit enforces `xi, ell > 0` exactly (it
/// works with their logarithms) and *checks* `a, b >= 0`, reporting a
/// violation as ill-determined.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Exp2Params {
    /// Amplitude of the short-range positive term.
    pub a: f64,
    /// Decay length of the positive term.
    pub xi: f64,
    /// Amplitude of the long-range negative term (enters with a minus sign).
    pub b: f64,
    /// Decay length of the negative term.
    pub ell: f64,
}

/// Parameters of the one-exponential model **exp1** (docs/analysis.md, "Fit models"; paper Eq. 14):
///
/// `g(x) = a [exp(-x/xi) + exp(-(L-x)/xi)] - b_bar`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Exp1Params {
    /// Amplitude (units of `g`); checked to be `>= 0`.
    pub a: f64,
    /// Decay length (units of `x`), `> 0`.
    pub xi: f64,
    /// Constant offset, subtracted (units of `g`); not constrained in sign.
    pub b_bar: f64,
}

/// Parameters of the power law `y = c x^a`.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PowerParams {
    /// Prefactor (units of `y` / units of `x`^a), `> 0`.
    pub c: f64,
    /// Exponent (dimensionless).
    pub a: f64,
}

impl FitParams for Exp2Params {
    const NAMES: &'static [&'static str] = &["a", "xi", "b", "ell"];
    fn to_vec(&self) -> Vec<f64> {
        vec![self.a, self.xi, self.b, self.ell]
    }
    fn from_slice(v: &[f64]) -> Option<Self> {
        match *v {
            [a, xi, b, ell] => Some(Self { a, xi, b, ell }),
            _ => None,
        }
    }
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self {
            a: f(0),
            xi: f(1),
            b: f(2),
            ell: f(3),
        }
    }
}

impl FitParams for Exp1Params {
    const NAMES: &'static [&'static str] = &["a", "xi", "b_bar"];
    fn to_vec(&self) -> Vec<f64> {
        vec![self.a, self.xi, self.b_bar]
    }
    fn from_slice(v: &[f64]) -> Option<Self> {
        match *v {
            [a, xi, b_bar] => Some(Self { a, xi, b_bar }),
            _ => None,
        }
    }
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self {
            a: f(0),
            xi: f(1),
            b_bar: f(2),
        }
    }
}

impl FitParams for PowerParams {
    const NAMES: &'static [&'static str] = &["c", "a"];
    fn to_vec(&self) -> Vec<f64> {
        vec![self.c, self.a]
    }
    fn from_slice(v: &[f64]) -> Option<Self> {
        match *v {
            [c, a] => Some(Self { c, a }),
            _ => None,
        }
    }
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        Self { c: f(0), a: f(1) }
    }
}

/// `exp(-x/lambda) + exp(-(L-x)/lambda)`: a decay and its periodic image.
pub(crate) fn periodic_decay(x: f64, lambda: f64, l: f64) -> f64 {
    (-x / lambda).exp() + (-(l - x) / lambda).exp()
}

/// The exp2 model `g(x) = f(x) + f(L-x)`, `f(x) = a e^{-x/xi} - b e^{-x/ell}`,
/// at `x` for box length `l`, so callers can plot a fit.
///
/// ```
/// use jam_fit::{exp2_model, Exp2Params};
/// let p = Exp2Params { a: 1.0, xi: 3.0, b: 0.3, ell: 15.0 };
/// let g = exp2_model(0.0, &p, 150.0);
/// let f = |x: f64| (-x / 3.0f64).exp() - 0.3 * (-x / 15.0f64).exp();
/// assert!((g - (f(0.0) + f(150.0))).abs() < 1e-15);
/// ```
pub fn exp2_model(x: f64, p: &Exp2Params, l: f64) -> f64 {
    p.a * periodic_decay(x, p.xi, l) - p.b * periodic_decay(x, p.ell, l)
}

/// The exp1 model `g(x) = a [e^{-x/xi} + e^{-(L-x)/xi}] - b_bar` at `x` for
/// box length `l`.
///
/// ```
/// use jam_fit::{exp1_model, Exp1Params};
/// let p = Exp1Params { a: 2.0, xi: 1.0, b_bar: 0.5 };
/// assert!((exp1_model(10.0, &p, 20.0) - (4.0 * (-10.0f64).exp() - 0.5)).abs() < 1e-15);
/// ```
pub fn exp1_model(x: f64, p: &Exp1Params, l: f64) -> f64 {
    p.a * periodic_decay(x, p.xi, l) - p.b_bar
}

/// The power law `y = c x^a` at `x`.
///
/// ```
/// use jam_fit::{power_model, PowerParams};
/// assert_eq!(power_model(4.0, &PowerParams { c: 3.0, a: 0.5 }), 6.0);
/// ```
pub fn power_model(x: f64, p: &PowerParams) -> f64 {
    p.c * x.powf(p.a)
}
