//! The covariance computed by jam-fit agrees with the one varpro's own
//! `FitStatistics` computes for the same model (built independently with
//! varpro's model builder in the physical parameters).
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;
use nalgebra::DVector;
use varpro::prelude::*;
use varpro::problem::SeparableProblemBuilder;
use varpro::solvers::levmar::LevMarSolver;
use varpro::statistics::FitStatistics;

const L: f64 = 150.0;

fn per(x: &DVector<f64>, lam: f64) -> DVector<f64> {
    x.map(|x| (-x / lam).exp() + (-(L - x) / lam).exp())
}
fn dper(x: &DVector<f64>, lam: f64) -> DVector<f64> {
    x.map(|x| (x * (-x / lam).exp() + (L - x) * (-(L - x) / lam).exp()) / (lam * lam))
}

#[test]
fn covariance_matches_varpro_fit_statistics() {
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let x = common::grid(L, 300);
    let mut r = common::rng(4242);
    let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 2e-3, &mut r);
    let ours = fit_exp2(&x, &y, None, L, None).unwrap();
    assert_eq!(ours.error_source, ErrorSource::Covariance);
    assert!(ours.status.is_ok());

    let sel: Vec<usize> = (0..x.len())
        .filter(|&i| (2.0..=75.0).contains(&x[i]))
        .collect();
    let xs = DVector::from_iterator(sel.len(), sel.iter().map(|&i| x[i]));
    let ys = DVector::from_iterator(sel.len(), sel.iter().map(|&i| y[i]));
    let model = SeparableModelBuilder::<f64>::new(["xi", "ell"])
        .function(["xi"], per)
        .partial_deriv("xi", dper)
        .function(["ell"], |x: &DVector<f64>, ell: f64| -per(x, ell))
        .partial_deriv("ell", |x: &DVector<f64>, ell: f64| -dper(x, ell))
        .independent_variable(xs)
        .initial_parameters(vec![ours.params.xi * 1.01, ours.params.ell * 0.99])
        .build()
        .unwrap();
    let problem = SeparableProblemBuilder::new(model)
        .observations(ys)
        .build()
        .unwrap();
    let fit = LevMarSolver::default().solve(problem).unwrap();
    let alpha = fit.nonlinear_parameters();
    let c = fit.linear_coefficients().unwrap();
    let stats = FitStatistics::try_from(&fit).unwrap();
    let cov = stats.covariance_matrix(); // order: a, b, xi, ell

    let theirs = [c[0], alpha[0], c[1], alpha[1]];
    for (o, t) in ours.params.to_vec().iter().zip(theirs) {
        assert!(
            ((o - t) / t).abs() < 1e-6,
            "{:?} vs {theirs:?}",
            ours.params
        );
    }
    // map our order (a, xi, b, ell) to varpro's (a, b, xi, ell)
    let idx = [0, 2, 1, 3];
    let ocov = ours.covariance.as_ref().unwrap();
    for i in 0..4 {
        for j in 0..4 {
            let (o, t) = (ocov[i][j], cov[(idx[i], idx[j])]);
            let scale = (cov[(idx[i], idx[i])] * cov[(idx[j], idx[j])]).sqrt();
            assert!(
                (o - t).abs() < 1e-4 * scale,
                "cov[{i}][{j}]: ours {o}, varpro {t}"
            );
        }
    }
    assert!((stats.reduced_chi2() - ours.chi2_per_dof).abs() < 1e-6 * ours.chi2_per_dof);
}
