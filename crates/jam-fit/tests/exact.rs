//! Noise-free data: parameters recovered to 1e-8 relative.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

#[test]
fn exp2_exact_recovery() {
    let l = 150.0;
    let x = common::grid(l, 300);
    for truth in [
        Exp2Params {
            a: 1.0,
            xi: 3.0,
            b: 0.3,
            ell: 15.0,
        },
        Exp2Params {
            a: 2.5,
            xi: 1.5,
            b: 0.05,
            ell: 40.0,
        },
        Exp2Params {
            a: 0.7,
            xi: 6.0,
            b: 0.2,
            ell: 25.0,
        },
    ] {
        let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, l)).collect();
        for sigma in [None, Some(vec![1e-3; x.len()])] {
            let f = fit_exp2(&x, &y, sigma.as_deref(), l, None).unwrap();
            let p = f.params;
            for (got, want) in p.to_vec().iter().zip(truth.to_vec()) {
                assert!(rel(*got, want) < 1e-8, "{p:?} vs {truth:?}");
            }
            assert!(f.converged);
            assert!(f.status.is_ok(), "{:?}", f.status);
            assert_eq!(f.range, (2.0, 75.0));
            // x = k/2, 2 <= x <= 75 -> k = 4..=150
            assert_eq!(f.n_points, 147);
            assert_eq!(f.dof, 143);
            assert!(f.chi2_per_dof < 1e-12);
        }
    }
}

#[test]
fn exp1_exact_recovery() {
    let l = 100.0;
    let x = common::grid(l, 400);
    let truth = Exp1Params {
        a: 0.8,
        xi: 4.0,
        b_bar: 0.02,
    };
    let y: Vec<f64> = x.iter().map(|&x| exp1_model(x, &truth, l)).collect();
    let f = fit_exp1(&x, &y, None, l, Some((2.0, 30.0))).unwrap();
    for (got, want) in f.params.to_vec().iter().zip(truth.to_vec()) {
        assert!(rel(*got, want) < 1e-8, "{:?}", f.params);
    }
    assert_eq!(f.range, (2.0, 30.0));
    assert_eq!(f.n_points, 113); // x = k/4, k = 8..=120
    assert!(f.status.is_ok(), "{:?} {:?}", f.status, f.stderr);
}

#[test]
fn power_exact_recovery() {
    let x = [0.001, 0.002, 0.005, 0.01, 0.02, 0.05];
    for (c, a) in [(1.7, -0.27), (0.3, -0.415), (5.0, 1.2)] {
        let y: Vec<f64> = x.iter().map(|&x: &f64| c * x.powf(a)).collect();
        let f = fit_power(&x, &y, None).unwrap();
        assert!(
            rel(f.params.c, c) < 1e-8 && rel(f.params.a, a) < 1e-8,
            "{:?}",
            f.params
        );
        assert_eq!(f.n_points, 6);
        assert_eq!(f.range, (0.001, 0.05));
    }
}

#[test]
fn model_functions_match_formulas() {
    let p = Exp2Params {
        a: 1.3,
        xi: 2.0,
        b: 0.4,
        ell: 9.0,
    };
    let l = 50.0;
    let f = |x: f64| 1.3 * (-x / 2.0).exp() - 0.4 * (-x / 9.0).exp();
    for x in [0.0, 3.0, 25.0, 41.0] {
        assert!((exp2_model(x, &p, l) - (f(x) + f(l - x))).abs() < 1e-14);
    }
    let q = Exp1Params {
        a: 1.1,
        xi: 3.0,
        b_bar: 0.1,
    };
    let x: f64 = 7.0;
    let want = 1.1 * ((-x / 3.0).exp() + (-(l - x) / 3.0).exp()) - 0.1;
    assert!((exp1_model(x, &q, l) - want).abs() < 1e-15);
    assert!(
        (power_model(
            8.0,
            &PowerParams {
                c: 2.0,
                a: -1.0 / 3.0
            }
        ) - 1.0)
            .abs()
            < 1e-15
    );
}
