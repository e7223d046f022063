//! Exponential and power-law fits with honest errors, for correlation
//! lengths and critical exponents of sheared jamming (docs/analysis.md, "Fit models").
//!
//! * [`fit_exp2`]: `g(x) = f(x) + f(L-x)`, `f = a e^{-x/xi} - b e^{-x/ell}`;
//! * [`fit_exp1`]: `g(x) = a [e^{-x/xi} + e^{-(L-x)/xi}] - b_bar`;
//! * [`fit_power`]: `y = c x^a`, in logs with `sigma_{ln y} = sigma_y / y`;
//! * [`fit_protocol`]: the paper's protocol, exp2 with fall-back to exp1.
//!
//! No start values are needed. Every fit returns a [`FitReport`] with the
//! parameters, standard errors and where they come from ([`ErrorSource`]),
//! `chi^2/dof`, the range and number of points used, the iteration count,
//! convergence, the autocorrelation time of the residuals, and a typed
//! verdict ([`FitStatus`]) that flags ill-determined fits with reasons
//! ([`IllReason`]). Bad input is a [`FitError`].
//!
//! The method (variable projection via the `varpro` crate, start-value scan,
//! constraints, error inflation for correlated residuals, criteria) is
//! described in `docs/fitting.md`.
//!
//! ```
//! use jam_fit::{exp2_model, fit_protocol, Exp2Params, ModelChoice};
//! let l = 150.0;
//! let truth = Exp2Params { a: 1.0, xi: 3.0, b: 0.3, ell: 15.0 };
//! let x: Vec<f64> = (1..300).map(|k| k as f64 * l / 300.0).collect();
//! let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, l)).collect();
//! let out = fit_protocol(&x, &y, None, l)?;
//! assert_eq!(out.choice, ModelChoice::Exp2);
//! let fit = &out.exp2;
//! println!("ell = {} +- {} ({} points in {:?})",
//!          fit.params.ell, fit.stderr.ell, fit.n_points, fit.range);
//! assert!((fit.params.xi - 3.0).abs() < 1e-8);
//! # Ok::<(), jam_fit::FitError>(())
//! ```

// `!(a > b)` is used on purpose throughout: it is true for NaN, so a NaN
// never passes a check.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod error;
mod params;
mod power;
mod protocol;
mod report;
mod stats;
mod symexp;
pub mod table;
mod validate;

pub use error::FitError;
pub use params::{
    Exp1Params, Exp2Params, FitParams, PowerParams, exp1_model, exp2_model, power_model,
};
pub use power::fit_power;
pub use protocol::{
    EXP1_CUTOFF_OF_L, EXP1_CUTOFF_OF_MINIMUM, Exp1Cutoff, MAX_START_ITERATIONS,
    MINIMUM_SIGNIFICANCE, ModelChoice, Protocol, ProtocolOutcome, START_XI_MULTIPLE, StartOutcome,
    StartRule, fit_protocol, fit_protocol_with, shifted_fit_counts, start_systematic,
};
pub use report::{
    ELL_MAX_OVER_L, ErrorSource, FitReport, FitStatus, IllDetermination, IllReason,
    MAX_RELATIVE_ERROR, MAX_XI_OVER_ELL, MIN_B_OVER_A, ParamName, SINGULAR_RCOND,
};
pub use stats::{
    MIN_POINTS_FOR_TAU, integrated_autocorrelation_time, jackknife_error, jackknife_params,
};
pub use symexp::{DEFAULT_X_MIN, MIN_TERM_DELTA_CHI2, fit_exp1, fit_exp2};
pub use table::{Table, TableError, read_table};
