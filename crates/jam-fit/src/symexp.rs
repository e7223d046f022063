//! Fits of sums of periodic exponentials (exp2, exp1): start-value scan with
//! the amplitudes solved linearly, refinement by variable projection
//! (`varpro`), covariance and verdict.

use crate::error::FitError;
use crate::params::{Exp1Params, Exp2Params, FitParams};
use crate::report::{
    ErrorSource, FitReport, FitStatus, IllDetermination, IllReason, MAX_XI_OVER_ELL,
};
use crate::stats::{covariance_from_jacobian, inflation};
use crate::validate::{check_box, check_range, check_xy, select};
use nalgebra::{DMatrix, DVector, Dyn, OMatrix, OVector};
use varpro::prelude::SeparableNonlinearModel;
use varpro::problem::SeparableProblemBuilder;
use varpro::solvers::levmar::LevMarSolver;

/// Default lower end of the fit range for `g(x)`: past the first neighbour
/// shell (docs/analysis.md, "Fit models"). The default upper end is `L/2`.
pub const DEFAULT_X_MIN: f64 = 2.0;

/// Step (in standard errors) of the check that chi^2 is quadratic.
const NONLINEARITY_STEP: f64 = 3.0;
/// Smallest allowed ratio of the profile chi^2 rise at ±2 sigma to the
/// quadratic prediction 4 (flatter than quadratic: errors understated).
const NONLINEARITY_LOW: f64 = 0.5;
/// A term whose removal raises chi^2 by less than this (in units of the
/// error variance) is not supported by the data: the 99.73 % ("3 sigma")
/// quantile of chi^2 with 2 degrees of freedom (its amplitude and length).
pub const MIN_TERM_DELTA_CHI2: f64 = 11.83;
/// Gauss–Newton iterations of a profile minimisation.
const PROFILE_ITERATIONS: usize = 10;

/// Most points used by the start-value scan (the data are thinned to this).
const SCAN_POINTS: usize = 300;
/// Number of decay lengths in the log-spaced start-value grid.
const GRID_POINTS: usize = 40;

/// `exp(-t)` and `t exp(-t)`, with underflow to exact zeros.
#[inline]
fn e_te(t: f64) -> (f64, f64) {
    if t > 700.0 {
        (0.0, 0.0)
    } else {
        let e = (-t).exp();
        (e, t * e)
    }
}

/// A decay length with `exp(-L/λ)` precomputed.
#[derive(Debug, Clone, Copy)]
struct Len {
    lambda: f64,
    /// `exp(-L/λ)` (0 on underflow).
    el: f64,
}

impl Len {
    fn new(lambda: f64, l: f64) -> Self {
        Self {
            lambda,
            el: e_te(l / lambda).0,
        }
    }
}

/// `phi = e^{-x/λ} + e^{-(L-x)/λ}` and `dphi/d ln λ`. The image term is
/// `e^{-L/λ} / e^{-x/λ}` (one `exp` per point) unless that under- or
/// overflows.
#[inline]
fn phi_dphi(x: f64, len: Len, l: f64) -> (f64, f64) {
    let t1 = x / len.lambda;
    let t2 = (l - x) / len.lambda;
    let (e1, d1) = e_te(t1);
    let e2 = if len.el > 0.0 && e1 > 1e-250 {
        len.el / e1
    } else {
        e_te(t2).0
    };
    (e1 + e2, d1 + t2 * e2)
}

/// One basis function of the separable model.
#[derive(Debug, Clone, Copy)]
enum Basis {
    /// `sign * phi(x; exp(u[param]))`.
    Decay { param: usize, sign: f64 },
    /// `sign` (a constant).
    Const { sign: f64 },
}

const EXP2_BASES: [Basis; 2] = [
    Basis::Decay {
        param: 0,
        sign: 1.0,
    },
    Basis::Decay {
        param: 1,
        sign: -1.0,
    },
];
/// exp2 with `b = 0`: `a phi(xi)`.
const EXP2_B0_BASES: [Basis; 1] = [Basis::Decay {
    param: 0,
    sign: 1.0,
}];
/// exp2 with `a = 0`: `-b phi(ell)`.
const EXP2_A0_BASES: [Basis; 1] = [Basis::Decay {
    param: 0,
    sign: -1.0,
}];
/// exp1 with `a = 0`: `-b_bar`.
const EXP1_A0_BASES: [Basis; 1] = [Basis::Const { sign: -1.0 }];

const EXP1_BASES: [Basis; 2] = [
    Basis::Decay {
        param: 0,
        sign: 1.0,
    },
    Basis::Const { sign: -1.0 },
];

/// Error of the varpro model: non-finite nonlinear parameters.
#[derive(Debug, thiserror::Error)]
#[error("non-finite or wrong number of nonlinear parameters")]
pub(crate) struct ModelError;

/// The separable model for varpro. Nonlinear parameters are `u = ln λ`, which
/// keeps every decay length positive without bounds.
struct SymExpModel {
    x: DVector<f64>,
    l: f64,
    bases: &'static [Basis],
    u: DVector<f64>,
}

impl SeparableNonlinearModel for SymExpModel {
    type ScalarType = f64;
    type Error = ModelError;

    fn parameter_count(&self) -> usize {
        self.u.len()
    }
    fn base_function_count(&self) -> usize {
        self.bases.len()
    }
    fn output_len(&self) -> usize {
        self.x.len()
    }
    fn set_params(&mut self, u: OVector<f64, Dyn>) -> Result<(), ModelError> {
        if u.len() != self.u.len() || !u.iter().all(|v| v.is_finite()) {
            return Err(ModelError);
        }
        self.u = u;
        Ok(())
    }
    fn params(&self) -> OVector<f64, Dyn> {
        self.u.clone()
    }
    fn eval(&self) -> Result<OMatrix<f64, Dyn, Dyn>, ModelError> {
        let n = self.x.len();
        let mut m = DMatrix::zeros(n, self.bases.len());
        for (j, b) in self.bases.iter().enumerate() {
            match *b {
                Basis::Decay { param, sign } => {
                    let len = Len::new(self.u[param].exp(), self.l);
                    for i in 0..n {
                        m[(i, j)] = sign * phi_dphi(self.x[i], len, self.l).0;
                    }
                }
                Basis::Const { sign } => m.column_mut(j).fill(sign),
            }
        }
        Ok(m)
    }
    fn eval_partial_deriv(&self, k: usize) -> Result<OMatrix<f64, Dyn, Dyn>, ModelError> {
        if k >= self.u.len() {
            return Err(ModelError);
        }
        let n = self.x.len();
        let mut m = DMatrix::zeros(n, self.bases.len());
        for (j, b) in self.bases.iter().enumerate() {
            if let Basis::Decay { param, sign } = *b
                && param == k
            {
                let len = Len::new(self.u[param].exp(), self.l);
                for i in 0..n {
                    m[(i, j)] = sign * phi_dphi(self.x[i], len, self.l).1;
                }
            }
        }
        Ok(m)
    }
}

/// Selected, weighted data of one fit.
struct Data<'a> {
    x: &'a [f64],
    y: &'a [f64],
    /// `1/sigma`, or `None` for unit weights.
    w: Option<Vec<f64>>,
    l: f64,
}

impl Data<'_> {
    fn w(&self, i: usize) -> f64 {
        self.w.as_ref().map_or(1.0, |w| w[i])
    }
    fn n(&self) -> usize {
        self.x.len()
    }
}

/// Model value of basis set `bases` at `x` with coefficients `c` and lengths `lam`.
fn model_value(bases: &[Basis], c: &[f64], lam: &[Len], x: f64, l: f64) -> f64 {
    bases
        .iter()
        .zip(c)
        .map(|(b, c)| match *b {
            Basis::Decay { param, sign } => c * sign * phi_dphi(x, lam[param], l).0,
            Basis::Const { sign } => c * sign,
        })
        .sum()
}

/// Log-spaced grid of decay lengths from half the smallest spacing (or
/// `1e-3 L`) to `2 L`.
fn length_grid(d: &Data<'_>) -> Vec<f64> {
    let min_dx =
        d.x.windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
    let lo = (0.5 * min_dx).max(1e-3 * d.l).min(0.1 * d.l);
    let hi = 2.0 * d.l;
    let r = (hi / lo).ln() / (GRID_POINTS - 1) as f64;
    (0..GRID_POINTS)
        .map(|k| lo * (r * k as f64).exp())
        .collect()
}

/// Start values `ln λ` for the refinement: the grid point(s) of least chi^2
/// with the amplitudes solved exactly (2x2 normal equations) and required to
/// be physical (`a, b > 0`); the unconstrained best if none is physical.
fn scan(d: &Data<'_>, bases: &[Basis]) -> Vec<f64> {
    let grid = length_grid(d);
    // a start value needs no more than a few hundred points
    let stride = d.n().div_ceil(SCAN_POINTS).max(1);
    let idx: Vec<usize> = (0..d.n()).step_by(stride).collect();
    let wy: Vec<f64> = idx.iter().map(|&i| d.w(i) * d.y[i]).collect();
    let p: Vec<Vec<f64>> = grid
        .iter()
        .map(|&lam| {
            let len = Len::new(lam, d.l);
            idx.iter()
                .map(|&i| d.w(i) * phi_dphi(d.x[i], len, d.l).0)
                .collect()
        })
        .collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
    let bp: Vec<f64> = p.iter().map(|pk| dot(pk, &wy)).collect();
    let gdiag: Vec<f64> = p.iter().map(|pk| dot(pk, pk)).collect();
    let gram = |i: usize, j: usize| dot(&p[i], &p[j]);
    // Solve the 2x2 normal equations for columns (s1 q1, s2 q2); returns
    // (c1, c2, chi2 reduction).
    let solve2 = |g11: f64, g12: f64, g22: f64, b1: f64, b2: f64| -> Option<(f64, f64, f64)> {
        let det = g11 * g22 - g12 * g12;
        if !(det > 1e-12 * g11 * g22) {
            return None;
        }
        let c1 = (b1 * g22 - g12 * b2) / det;
        let c2 = (g11 * b2 - g12 * b1) / det;
        Some((c1, c2, c1 * b1 + c2 * b2))
    };
    let mut best_phys: Option<(f64, Vec<f64>)> = None;
    let mut best_any: Option<(f64, Vec<f64>)> = None;
    let mut consider = |gain: f64, physical: bool, u: Vec<f64>| {
        if physical && best_phys.as_ref().is_none_or(|(g, _)| gain > *g) {
            best_phys = Some((gain, u.clone()));
        }
        if best_any.as_ref().is_none_or(|(g, _)| gain > *g) {
            best_any = Some((gain, u));
        }
    };
    match bases {
        [Basis::Decay { sign: s1, .. }, Basis::Decay { sign: s2, .. }] => {
            let k = grid.len();
            let mut g = vec![0.0; k * k];
            for i in 0..k {
                for j in i + 1..k {
                    g[i * k + j] = gram(i, j);
                    g[j * k + i] = g[i * k + j];
                }
            }
            for i in 0..k {
                for j in 0..k {
                    // nearly equal lengths start in the degenerate valley
                    // (a, b -> infinity, xi -> ell); such fits are flagged anyway
                    let (lo, hi) = (grid[i].min(grid[j]), grid[i].max(grid[j]));
                    if hi * MAX_XI_OVER_ELL < lo {
                        continue;
                    }
                    let g12 = s1 * s2 * g[i * k + j];
                    if let Some((c1, c2, gain)) =
                        solve2(gdiag[i], g12, gdiag[j], s1 * bp[i], s2 * bp[j])
                    {
                        consider(gain, c1 > 0.0 && c2 > 0.0, vec![grid[i].ln(), grid[j].ln()]);
                    }
                }
            }
        }
        [Basis::Decay { sign: s1, .. }, Basis::Const { sign: s2 }] => {
            let q: Vec<f64> = idx.iter().map(|&i| s2 * d.w(i)).collect();
            let gqq = dot(&q, &q);
            let bq = dot(&q, &wy);
            for i in 0..grid.len() {
                let g12 = s1 * dot(&p[i], &q);
                if let Some((c1, _c2, gain)) = solve2(gdiag[i], g12, gqq, s1 * bp[i], bq) {
                    consider(gain, c1 > 0.0, vec![grid[i].ln()]);
                }
            }
        }
        [Basis::Decay { sign: s1, .. }] => {
            for i in 0..grid.len() {
                if gdiag[i] > 0.0 {
                    let c1 = s1 * bp[i] / gdiag[i];
                    consider(c1 * s1 * bp[i], c1 > 0.0, vec![grid[i].ln()]);
                }
            }
        }
        _ => {}
    }
    best_phys.or(best_any).map(|(_, u)| u).unwrap_or_else(|| {
        vec![
            (0.1 * d.l).ln();
            bases
                .iter()
                .filter(|b| matches!(b, Basis::Decay { .. }))
                .count()
        ]
    })
}

/// A model and the sign constraints on its coefficients.
struct Spec {
    bases: &'static [Basis],
    /// Coefficient `j` must be `>= 0`.
    nonneg: &'static [bool],
    /// Faces of the constraint region: the model with one amplitude at its
    /// bound 0.
    faces: &'static [Face],
    /// Test the term missing from face `.0` (amplitude named `.1`) for
    /// significance against that face.
    significance: Option<(usize, &'static str)>,
}

/// A face of the constraint region: a reduced model keeping some
/// coefficients and lengths of the full one (full indices).
struct Face {
    bases: &'static [Basis],
    coeffs: &'static [usize],
    lengths: &'static [usize],
}

const EXP2_MODEL: Spec = Spec {
    bases: &EXP2_BASES,
    nonneg: &[true, true],
    faces: &[
        Face {
            bases: &EXP2_B0_BASES,
            coeffs: &[0],
            lengths: &[0],
        },
        Face {
            bases: &EXP2_A0_BASES,
            coeffs: &[1],
            lengths: &[1],
        },
    ],
    significance: Some((0, "b")),
};
const EXP1_MODEL: Spec = Spec {
    bases: &EXP1_BASES,
    nonneg: &[true, false],
    faces: &[Face {
        bases: &EXP1_A0_BASES,
        coeffs: &[1],
        lengths: &[],
    }],
    // Without this test a constant series gets an Ok exp1 with a decay term
    // of amplitude ~1e-8 that the data do not support.
    significance: Some((0, "a")),
};

/// Result of the refinement: coefficients and lengths.
struct Refined {
    coeffs: Vec<f64>,
    lengths: Vec<f64>,
    iterations: usize,
    converged: bool,
}

/// Least-squares coefficients for fixed lengths.
fn linear_coeffs(d: &Data<'_>, bases: &[Basis], lengths: &[f64]) -> Option<Vec<f64>> {
    let lengths: Vec<Len> = lengths.iter().map(|&v| Len::new(v, d.l)).collect();
    let n = d.n();
    let m = bases.len();
    let mut a = DMatrix::zeros(n, m);
    for j in 0..m {
        let mut one = vec![0.0; m];
        one[j] = 1.0;
        for i in 0..n {
            a[(i, j)] = d.w(i) * model_value(bases, &one, &lengths, d.x[i], d.l);
        }
    }
    let wy = DVector::from_iterator(n, (0..n).map(|i| d.w(i) * d.y[i]));
    let c = a.svd(true, true).solve(&wy, 1e-14).ok()?;
    Some(c.iter().copied().collect())
}

/// Refine from `start` (`ln λ`) by variable projection (varpro's
/// Levenberg–Marquardt with the coefficients projected out).
fn refine(d: &Data<'_>, bases: &'static [Basis], start: Vec<f64>) -> Refined {
    let start_lengths: Vec<f64> = start.iter().map(|u| u.exp()).collect();
    let fallback = |iterations, converged| Refined {
        coeffs: linear_coeffs(d, bases, &start_lengths).unwrap_or_else(|| vec![0.0; bases.len()]),
        lengths: start_lengths.clone(),
        iterations,
        converged,
    };
    if start.is_empty() {
        // purely linear model: nothing to refine
        return fallback(0, true);
    }
    let model = SymExpModel {
        x: DVector::from_column_slice(d.x),
        l: d.l,
        bases,
        u: DVector::from_vec(start),
    };
    let mut builder =
        SeparableProblemBuilder::new(model).observations(DVector::from_column_slice(d.y));
    if let Some(w) = &d.w {
        builder = builder.weights(DVector::from_column_slice(w));
    }
    let Ok(problem) = builder.build() else {
        return fallback(0, false);
    };
    let (fit, converged) = match LevMarSolver::default().solve(problem) {
        Ok(f) => (f, true),
        Err(f) => (f, false),
    };
    let iterations = fit.minimization_report.number_of_evaluations;
    let lengths: Vec<f64> = fit.nonlinear_parameters().iter().map(|u| u.exp()).collect();
    if !lengths.iter().all(|v| v.is_finite() && *v > 0.0) {
        return fallback(iterations, false);
    }
    let coeffs: Option<Vec<f64>> = fit
        .linear_coefficients()
        .map(|c| c.iter().copied().collect())
        .filter(|c: &Vec<f64>| c.iter().all(|v| v.is_finite()))
        .or_else(|| linear_coeffs(d, bases, &lengths));
    match coeffs {
        Some(coeffs) => Refined {
            coeffs,
            lengths,
            iterations,
            converged,
        },
        None => fallback(iterations, false),
    }
}

/// Weighted residuals `w (y - model)` and Jacobian of the model (weighted)
/// with respect to the internal parameters `theta = (c..., ln λ...)`.
fn residuals_jacobian(d: &Data<'_>, bases: &[Basis], theta: &[f64]) -> (Vec<f64>, DMatrix<f64>) {
    let n = d.n();
    let m = bases.len();
    let (c, u) = theta.split_at(m);
    let lam: Vec<Len> = u.iter().map(|u| Len::new(u.exp(), d.l)).collect();
    let mut resid = Vec::with_capacity(n);
    let mut jac = DMatrix::zeros(n, theta.len());
    for i in 0..n {
        let (x, w) = (d.x[i], d.w(i));
        let mut f = 0.0;
        for (j, b) in bases.iter().enumerate() {
            match *b {
                Basis::Decay { param, sign } => {
                    let (phi, dphi) = phi_dphi(x, lam[param], d.l);
                    f += c[j] * sign * phi;
                    jac[(i, j)] = w * sign * phi;
                    jac[(i, m + param)] += w * c[j] * sign * dphi;
                }
                Basis::Const { sign } => {
                    f += c[j] * sign;
                    jac[(i, j)] = w * sign;
                }
            }
        }
        resid.push(w * (d.y[i] - f));
    }
    (resid, jac)
}

/// Weighted residuals only (see [`residuals_jacobian`]).
fn residuals(d: &Data<'_>, bases: &[Basis], theta: &[f64]) -> Vec<f64> {
    let m = bases.len();
    let (c, u) = theta.split_at(m);
    let lam: Vec<Len> = u.iter().map(|u| Len::new(u.exp(), d.l)).collect();
    (0..d.n())
        .map(|i| d.w(i) * (d.y[i] - model_value(bases, c, &lam, d.x[i], d.l)))
        .collect()
}

fn sum_sq(r: &[f64]) -> f64 {
    r.iter().map(|v| v * v).sum()
}

/// Profile chi^2: minimum over all internal parameters but `fixed` (held at
/// `theta[fixed]`), by damped Gauss–Newton from `theta`.
fn profile_chi2(d: &Data<'_>, bases: &[Basis], mut theta: Vec<f64>, fixed: usize, tol: f64) -> f64 {
    let (mut r, mut jac) = residuals_jacobian(d, bases, &theta);
    let mut chi2 = sum_sq(&r);
    let free: Vec<usize> = (0..theta.len()).filter(|&k| k != fixed).collect();
    if free.is_empty() {
        return chi2;
    }
    let mut mu = 1e-6;
    'outer: for _ in 0..PROFILE_ITERATIONS {
        let jf = jac.select_columns(&free);
        let a = jf.transpose() * &jf;
        let g = jf.transpose() * DVector::from_column_slice(&r);
        for _ in 0..8 {
            let mut am = a.clone();
            for k in 0..free.len() {
                am[(k, k)] += mu * a[(k, k)].max(1e-300);
            }
            let Some(step) = am.cholesky().map(|ch| ch.solve(&g)) else {
                mu *= 10.0;
                continue;
            };
            // predicted decrease of chi^2 is about g . step
            if !(step.dot(&g) > tol) {
                break 'outer;
            }
            let mut trial = theta.clone();
            for (k, &idx) in free.iter().enumerate() {
                trial[idx] += step[k];
            }
            let rt = residuals(d, bases, &trial);
            let ct = sum_sq(&rt);
            if ct.is_finite() && ct < chi2 {
                theta = trial;
                (r, jac) = residuals_jacobian(d, bases, &theta);
                chi2 = ct;
                mu = (mu * 0.1).max(1e-9);
                continue 'outer;
            }
            mu *= 10.0;
        }
        break;
    }
    chi2
}

/// Error analysis of a solution `theta` (internal parameters) of `bases`.
struct Analysis {
    chi2: f64,
    dof: usize,
    /// chi^2 per dof (the variance estimate without sigmas).
    chi2_per_dof: f64,
    /// Covariance of `theta` in the reported units (scaled, inflated), or
    /// `None` when the Jacobian is singular.
    cov: Option<DMatrix<f64>>,
    tau: Option<f64>,
    factor: Option<f64>,
    /// Variance unit: errors are `sqrt(unit (J^T W J)^-1)`.
    unit: f64,
    /// Internal indices whose profile chi^2 is too flat, with the ratio.
    non_quadratic: Vec<(usize, f64)>,
}

/// chi^2 below this is rounding noise of the data (a model that fits
/// noise-free data exactly); changes below it are not resolved.
fn chi2_resolution(d: &Data<'_>) -> f64 {
    1e-12 * (0..d.n()).map(|i| (d.w(i) * d.y[i]).powi(2)).sum::<f64>()
}

fn analyse(d: &Data<'_>, bases: &[Basis], theta: &[f64]) -> Analysis {
    let n = d.n();
    let np = theta.len();
    let m = bases.len();
    let (resid, jac) = residuals_jacobian(d, bases, theta);
    let chi2 = sum_sq(&resid);
    let dof = n - np;
    let chi2_per_dof = chi2 / dof as f64;
    let scale = if d.w.is_none() { chi2_per_dof } else { 1.0 };
    let (tau, factor) = inflation(&resid);
    // variance unit: the errors are sqrt(unit * (J^T J)^-1)
    let unit = scale * factor.map_or(1.0, |f| f * f);
    let cov = covariance_from_jacobian(&jac).map(|c| c * unit);
    let mut non_quadratic = Vec::new();
    let chi2_resolution = chi2_resolution(d);
    if let Some(c) = &cov
        && NONLINEARITY_STEP * NONLINEARITY_STEP * unit > chi2_resolution
    {
        // Is chi^2 quadratic on the scale of the errors? Profile each
        // parameter at +-3 sigma (in the reported, physical
        // parametrisation) and compare the rise with 9.
        let tol = 1e-3 * unit;
        for j in 0..np {
            let is_len = j >= m;
            let value = if is_len { theta[j].exp() } else { theta[j] };
            let se = if is_len {
                value * c[(j, j)].sqrt()
            } else {
                c[(j, j)].sqrt()
            };
            for t in [-NONLINEARITY_STEP, NONLINEARITY_STEP] {
                let target = value + t * se;
                let ratio = if is_len && !(target > 0.0) {
                    0.0
                } else {
                    let target_int = if is_len { target.ln() } else { target };
                    let delta = target_int - theta[j];
                    // first-order optimum of the other parameters as start
                    let start: Vec<f64> = (0..np)
                        .map(|a| theta[a] + c[(a, j)] / c[(j, j)] * delta)
                        .collect();
                    (profile_chi2(d, bases, start, j, tol) - chi2) / unit / (t * t)
                };
                if !(ratio >= NONLINEARITY_LOW) {
                    non_quadratic.push((j, ratio));
                    break;
                }
            }
        }
    }
    Analysis {
        chi2,
        dof,
        chi2_per_dof,
        cov,
        tau,
        factor,
        unit,
        non_quadratic,
    }
}

/// A constrained solution: its basis set, internal parameters, map from
/// its parameter index to the full one, refinement record, and the bound
/// reasons.
type Candidate = (
    &'static [Basis],
    Vec<f64>,
    Vec<usize>,
    Refined,
    Vec<IllReason>,
);

/// Scan for a start and refine.
fn solve(d: &Data<'_>, bases: &'static [Basis]) -> (Refined, Vec<f64>) {
    let start = scan(d, bases);
    (refine(d, bases, start.clone()), start)
}

/// Fit, covariance and verdict for one model. `layout` maps each field of
/// `P` to a full internal index (coefficients first, then lengths) and says
/// whether it is a length (internally `ln λ`).
///
/// Constraints: lengths are positive by construction. Amplitudes are free in
/// the variable projection; if the optimum has a negative amplitude that
/// must be `>= 0`, the constrained optimum lies on a face of the
/// constraint region, so each face (the model with that amplitude fixed at
/// 0) is fitted and the best physical one reported.
fn fit_generic<P: IllDetermination>(
    d: &Data<'_>,
    spec: &Spec,
    layout: &[(usize, bool)],
    range: (f64, f64),
) -> FitReport<P> {
    let m = spec.bases.len();
    let (full, full_start) = solve(d, spec.bases);
    let q = full.lengths.len();
    let (candidate, interior, face_chi2) = select_fit::<P>(d, spec, layout, full);
    let (bases, theta, map, refined, mut reasons) = candidate;
    let an = analyse(d, bases, &theta);
    // full internal values: parameters not in the face keep 0 (amplitudes)
    // or the start value of the scan (lengths, undetermined)
    let mut internal: Vec<f64> = (0..m)
        .map(|_| 0.0)
        .chain(full_start.iter().map(|u| u.exp()))
        .collect();
    let mut var_full = vec![f64::INFINITY; m + q];
    for (r, &f) in map.iter().enumerate() {
        let is_len = f >= m;
        internal[f] = if is_len { theta[r].exp() } else { theta[r] };
        if let Some(c) = &an.cov {
            let t = if is_len { internal[f] } else { 1.0 };
            var_full[f] = t * t * c[(r, r)];
        }
    }
    let covariance = layout_covariance(an.cov.as_ref(), map.len() == m + q, layout, &internal);
    let params = P::from_fn(|k| internal[layout[k].0]);
    let stderr = P::from_fn(|k| var_full[layout[k].0].max(0.0).sqrt());
    let name_of =
        |full_idx: usize| P::NAMES[layout.iter().position(|l| l.0 == full_idx).unwrap_or(0)];
    for &(r, ratio) in &an.non_quadratic {
        reasons.push(IllReason::NonQuadraticChi2 {
            param: name_of(map[r]),
            ratio,
        });
    }
    if an.cov.is_none() {
        reasons.push(IllReason::SingularJacobian);
    }
    if !refined.converged {
        reasons.push(IllReason::NotConverged);
    }
    if let (true, Some((k, param))) = (interior, spec.significance) {
        let delta_chi2 = (face_chi2[k] - an.chi2) / an.unit;
        // Where the model without the term already fits to rounding
        // (noise-free data), both chi^2 are rounding noise and their ratio
        // means nothing (or is 0/0): the term is not needed.
        if face_chi2[k] <= chi2_resolution(d) || !(delta_chi2 >= MIN_TERM_DELTA_CHI2) {
            reasons.push(IllReason::TermNotSignificant { param, delta_chi2 });
        }
    }
    reasons.extend(params.ill_reasons(&stderr, Some(d.l)));
    debug_assert!(an.chi2.is_finite());
    FitReport {
        params,
        stderr,
        covariance,
        chi2_per_dof: an.chi2_per_dof,
        dof: an.dof,
        n_points: d.n(),
        range,
        box_length: Some(d.l),
        iterations: refined.iterations,
        converged: refined.converged,
        scaled_by_chi2: d.w.is_none(),
        error_source: an.factor.map_or(ErrorSource::Covariance, |factor| {
            ErrorSource::CovarianceInflated { factor }
        }),
        residual_autocorrelation_time: an.tau,
        status: FitStatus::from_reasons(reasons),
    }
}

/// The fit to report: the unconstrained optimum when every amplitude that
/// must be `>= 0` is, else the best physical fit on a face (one amplitude
/// fixed at 0, reported as [`IllReason::AmplitudeAtBound`]); with whether
/// it is interior and the chi^2 of every face (for the significance test).
fn select_fit<P: IllDetermination>(
    d: &Data<'_>,
    spec: &Spec,
    layout: &[(usize, bool)],
    full: Refined,
) -> (Candidate, bool, Vec<f64>) {
    let m = spec.bases.len();
    let q = full.lengths.len();
    let violated: Vec<usize> = (0..m)
        .filter(|&j| spec.nonneg[j] && full.coeffs[j] < 0.0)
        .collect();
    // fits on the faces (one amplitude fixed at 0), with their chi^2
    let face_fits: Vec<(Refined, Vec<f64>, f64)> = spec
        .faces
        .iter()
        .map(|face| {
            let (r, _) = solve(d, face.bases);
            let theta: Vec<f64> = r
                .coeffs
                .iter()
                .copied()
                .chain(r.lengths.iter().map(|v| v.ln()))
                .collect();
            let chi2 = sum_sq(&residuals(d, face.bases, &theta));
            (r, theta, chi2)
        })
        .collect();
    let face_chi2: Vec<f64> = face_fits.iter().map(|f| f.2).collect();
    let bound_reason = |j: usize| IllReason::AmplitudeAtBound {
        param: P::NAMES[layout.iter().position(|l| l.0 == j).unwrap_or(0)],
        unconstrained: full.coeffs[j],
    };
    // (bases, theta, map reduced index -> full index, refinement, reasons)
    let mut chosen: Option<Candidate> = None;
    if !violated.is_empty() {
        let mut best_chi2 = f64::INFINITY;
        for (face, (r, theta, chi2)) in spec.faces.iter().zip(face_fits) {
            let physical = face
                .coeffs
                .iter()
                .zip(&r.coeffs)
                .all(|(&j, &c)| !spec.nonneg[j] || c >= 0.0);
            if physical && chi2 < best_chi2 {
                best_chi2 = chi2;
                let map: Vec<usize> = face
                    .coeffs
                    .iter()
                    .copied()
                    .chain(face.lengths.iter().map(|&k| m + k))
                    .collect();
                let bound = (0..m)
                    .filter(|j| !face.coeffs.contains(j))
                    .map(bound_reason)
                    .collect();
                chosen = Some((face.bases, theta, map, r, bound));
            }
        }
    }
    let interior = chosen.is_none() && violated.is_empty();
    let candidate = match chosen {
        Some(c) => c,
        None => {
            let theta: Vec<f64> = full
                .coeffs
                .iter()
                .copied()
                .chain(full.lengths.iter().map(|v| v.ln()))
                .collect();
            let map = (0..m + q).collect();
            let reasons = violated.iter().map(|&j| bound_reason(j)).collect();
            (spec.bases, theta, map, full, reasons)
        }
    };
    (candidate, interior, face_chi2)
}

/// The covariance in the layout of `P` (lengths, fitted as logs, scaled
/// back), when every parameter was free and the Jacobian not singular.
fn layout_covariance(
    cov: Option<&DMatrix<f64>>,
    all_free: bool,
    layout: &[(usize, bool)],
    internal: &[f64],
) -> Option<Vec<Vec<f64>>> {
    match (cov, all_free) {
        (Some(c), true) => {
            let t = |k: usize| {
                if layout[k].1 {
                    internal[layout[k].0]
                } else {
                    1.0
                }
            };
            Some(
                (0..layout.len())
                    .map(|a| {
                        (0..layout.len())
                            .map(|b| t(a) * t(b) * c[(layout[a].0, layout[b].0)])
                            .collect()
                    })
                    .collect(),
            )
        }
        _ => None,
    }
}

/// Validate, select the range and build the weighted data.
fn prepare<'a>(
    model: &'static str,
    params: usize,
    x: &'a [f64],
    y: &'a [f64],
    sigma: Option<&[f64]>,
    l: f64,
    range: Option<(f64, f64)>,
) -> Result<(Data<'a>, (f64, f64)), FitError> {
    check_xy(x, y, sigma)?;
    check_box(l)?;
    let range = range.unwrap_or((DEFAULT_X_MIN, 0.5 * l));
    check_range(range)?;
    if !(range.0 >= 0.0 && range.1 <= l) {
        // g(x) is defined on [0, L]
        return Err(FitError::InvalidRange {
            lo: range.0,
            hi: range.1,
        });
    }
    let (i0, i1) = select(x, range);
    let got = i1 - i0;
    if got < params + 1 {
        return Err(FitError::TooFewPoints {
            model,
            params,
            needed: params + 1,
            got,
            range,
        });
    }
    let w = sigma.map(|s| s[i0..i1].iter().map(|v| 1.0 / v).collect());
    Ok((
        Data {
            x: &x[i0..i1],
            y: &y[i0..i1],
            w,
            l,
        },
        range,
    ))
}

/// Fit **exp2**, `g(x) = f(x) + f(L-x)`, `f(x) = a e^{-x/xi} - b e^{-x/ell}`
/// (docs/analysis.md, "Fit models"), to the points with `range.0 <= x <= range.1`.
///
/// * `x`: strictly increasing distances (units of length); `y`: `g(x)`.
/// * `sigma`: standard deviations of `y` (then the covariance is used as it
///   is), or `None` (unit weights; the covariance is scaled by `chi^2/dof`).
/// * `l`: box length `L`; `range`: default `(2, L/2)`.
///
/// No starting guess is needed: the decay lengths are scanned on a log grid
/// with `a, b` solved linearly, then refined by variable projection. The
/// errors are inflated when the residuals are autocorrelated. The verdict in
/// [`FitReport::status`] applies the criteria of docs/analysis.md ("Fit models") (`ell > 0.4 L`,
/// `b/a < 0.01`, `xi/ell > 0.8`, relative error of `ell` above 50 %, singular
/// Jacobian) plus negative amplitudes and non-convergence.
///
/// # Errors
/// [`FitError`] for mismatched lengths, NaN/infinite values, `x` not
/// strictly increasing, non-positive sigmas, invalid `L` or range, or fewer
/// than 5 points in the range.
///
/// ```
/// use jam_fit::{exp2_model, fit_exp2, Exp2Params};
/// let l = 150.0;
/// let truth = Exp2Params { a: 1.0, xi: 3.0, b: 0.3, ell: 15.0 };
/// let x: Vec<f64> = (1..300).map(|k| k as f64 * 0.5).collect();
/// let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, l)).collect();
/// let fit = fit_exp2(&x, &y, None, l, None)?;
/// assert!(fit.status.is_ok());
/// assert!((fit.params.ell - 15.0).abs() < 1e-6);
/// assert_eq!(fit.range, (2.0, 75.0));
/// # Ok::<(), jam_fit::FitError>(())
/// ```
pub fn fit_exp2(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
    range: Option<(f64, f64)>,
) -> Result<FitReport<Exp2Params>, FitError> {
    let (d, range) = prepare("exp2", Exp2Params::NAMES.len(), x, y, sigma, l, range)?;
    // internal order: a, b, ln xi, ln ell -> fields a, xi, b, ell
    Ok(fit_generic(
        &d,
        &EXP2_MODEL,
        &[(0, false), (2, true), (1, false), (3, true)],
        range,
    ))
}

/// Fit **exp1**, `g(x) = a [e^{-x/xi} + e^{-(L-x)/xi}] - b_bar` (docs/analysis.md, "Fit models"), to
/// the points with `range.0 <= x <= range.1` (default `(2, L/2)`).
///
/// Arguments, errors and error treatment as [`fit_exp2`] (at least 4 points).
/// The verdict flags `a < 0`, `xi > 0.4 L`, relative error of `xi` above 50 %,
/// a singular Jacobian and non-convergence.
///
/// ```
/// use jam_fit::{exp1_model, fit_exp1, Exp1Params};
/// let truth = Exp1Params { a: 1.0, xi: 3.0, b_bar: 0.01 };
/// let x: Vec<f64> = (1..300).map(|k| k as f64 * 0.5).collect();
/// let y: Vec<f64> = x.iter().map(|&x| exp1_model(x, &truth, 150.0)).collect();
/// let fit = fit_exp1(&x, &y, None, 150.0, Some((2.0, 30.0)))?;
/// assert!((fit.params.xi - 3.0).abs() < 1e-6);
/// # Ok::<(), jam_fit::FitError>(())
/// ```
pub fn fit_exp1(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    l: f64,
    range: Option<(f64, f64)>,
) -> Result<FitReport<Exp1Params>, FitError> {
    let (d, range) = prepare("exp1", Exp1Params::NAMES.len(), x, y, sigma, l, range)?;
    // internal order: a, b_bar, ln xi -> fields a, xi, b_bar
    Ok(fit_generic(
        &d,
        &EXP1_MODEL,
        &[(0, false), (2, true), (1, false)],
        range,
    ))
}
