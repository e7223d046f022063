//! The jackknife errors (`jackknife_error`, `jackknife_params`) against an
//! identity that does not use the jackknife formula: for the mean of `n`
//! blocks, the leave-one-out means `theta_i = (S - x_i) / (n - 1)` give a
//! jackknife error equal to the ordinary standard error of the mean,
//! `s / sqrt(n)` with `s^2 = sum (x_i - xbar)^2 / (n - 1)`.
#![allow(clippy::unwrap_used)]

use jam_fit::{FitError, PowerParams, jackknife_error, jackknife_params};

fn loo_means(x: &[f64]) -> Vec<f64> {
    let s: f64 = x.iter().sum();
    let n = x.len() as f64;
    x.iter().map(|xi| (s - xi) / (n - 1.0)).collect()
}

fn standard_error(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0) / n).sqrt()
}

#[test]
fn jackknife_of_the_mean_is_the_standard_error() {
    for x in [
        vec![1.0, 2.0],
        vec![0.3, -1.2, 4.5, 2.2, 0.0],
        (0..37)
            .map(|k| f64::from(k * k % 11) - 3.0)
            .collect::<Vec<_>>(),
    ] {
        let jk = jackknife_error(&loo_means(&x)).unwrap();
        let se = standard_error(&x);
        assert!((jk / se - 1.0).abs() < 1e-12, "{x:?}: {jk} vs {se}");
    }
    // All blocks equal: zero error.
    assert_eq!(jackknife_error(&[2.5; 4]).unwrap(), 0.0);
}

#[test]
fn jackknife_params_applies_it_per_parameter() {
    let c = [1.0, 1.5, 0.7, 1.1];
    let a = [-0.4, -0.45, -0.38, -0.41];
    let rows: Vec<PowerParams> = c
        .iter()
        .zip(&a)
        .map(|(&c, &a)| PowerParams { c, a })
        .collect();
    let e = jackknife_params(&rows).unwrap();
    // (n-1)/n * sum of squares, by hand: c mean 1.075, a mean -0.41.
    let ss_c: f64 = c.iter().map(|v| (v - 1.075) * (v - 1.075)).sum();
    let ss_a: f64 = a.iter().map(|v| (v + 0.41) * (v + 0.41)).sum();
    assert!((e.c - (0.75 * ss_c).sqrt()).abs() < 1e-12);
    assert!((e.a - (0.75 * ss_a).sqrt()).abs() < 1e-12);
}

#[test]
fn jackknife_refuses_too_few_or_non_finite_estimates() {
    assert!(matches!(
        jackknife_error(&[1.0]),
        Err(FitError::TooFewJackknifeSamples { got: 1 })
    ));
    assert!(matches!(
        jackknife_error(&[]),
        Err(FitError::TooFewJackknifeSamples { got: 0 })
    ));
    assert!(matches!(
        jackknife_error(&[1.0, f64::NAN, 2.0]),
        Err(FitError::NonFinite { index: 1, .. })
    ));
    assert!(matches!(
        jackknife_params(&[PowerParams { c: 1.0, a: 0.0 }]),
        Err(FitError::TooFewJackknifeSamples { got: 1 })
    ));
}
