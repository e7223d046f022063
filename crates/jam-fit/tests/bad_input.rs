//! Every `FitError` variant is produced by the input it describes.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

fn data() -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let l = 150.0;
    let x = common::grid(l, 300);
    let p = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &p, l)).collect();
    let s = vec![1e-3; x.len()];
    (x, y, s)
}

#[test]
fn mismatched_lengths() {
    let (x, y, s) = data();
    let e = fit_exp2(&x, &y[1..], None, 150.0, None).unwrap_err();
    assert_eq!(
        e,
        FitError::LengthMismatch {
            what: "y",
            expected: x.len(),
            got: x.len() - 1
        }
    );
    let e = fit_exp1(&x, &y, Some(&s[2..]), 150.0, None).unwrap_err();
    assert_eq!(
        e,
        FitError::LengthMismatch {
            what: "sigma",
            expected: x.len(),
            got: x.len() - 2
        }
    );
    let e = fit_power(&[1.0, 2.0, 3.0], &[1.0, 2.0], None).unwrap_err();
    assert!(matches!(e, FitError::LengthMismatch { what: "y", .. }));
}

#[test]
fn nan_and_infinite_values() {
    let (x, y, s) = data();
    let mut yb = y.clone();
    yb[10] = f64::NAN;
    let e = fit_exp2(&x, &yb, None, 150.0, None).unwrap_err();
    assert!(
        matches!(
            e,
            FitError::NonFinite {
                what: "y",
                index: 10,
                ..
            }
        ),
        "{e}"
    );
    let mut xb = x.clone();
    xb[3] = f64::INFINITY;
    let e = fit_exp1(&xb, &y, None, 150.0, None).unwrap_err();
    assert!(matches!(
        e,
        FitError::NonFinite {
            what: "x",
            index: 3,
            ..
        }
    ));
    let mut sb = s.clone();
    sb[7] = f64::NAN;
    let e = fit_exp2(&x, &y, Some(&sb), 150.0, None).unwrap_err();
    assert!(matches!(
        e,
        FitError::NonFinite {
            what: "sigma",
            index: 7,
            ..
        }
    ));
    let e = fit_power(&[1.0, 2.0, 3.0], &[1.0, f64::NEG_INFINITY, 2.0], None).unwrap_err();
    assert!(matches!(
        e,
        FitError::NonFinite {
            what: "y",
            index: 1,
            ..
        }
    ));
    // messages name the argument and index
    assert_eq!(e.to_string(), "y[1] = -inf is not finite");
}

#[test]
fn x_not_increasing() {
    let (mut x, y, _) = data();
    x[20] = x[19];
    let e = fit_exp2(&x, &y, None, 150.0, None).unwrap_err();
    assert_eq!(
        e,
        FitError::NotIncreasing {
            index: 20,
            value: x[19],
            previous: x[19]
        }
    );
    let e = fit_power(&[1.0, 3.0, 2.0], &[1.0, 1.0, 1.0], None).unwrap_err();
    assert!(matches!(e, FitError::NotIncreasing { index: 2, .. }));
}

#[test]
fn zero_or_negative_sigmas() {
    let (x, y, mut s) = data();
    s[5] = 0.0;
    let e = fit_exp2(&x, &y, Some(&s), 150.0, None).unwrap_err();
    assert_eq!(
        e,
        FitError::NonPositiveSigma {
            index: 5,
            value: 0.0
        }
    );
    s[5] = 1e-3;
    s[6] = -1e-3;
    let e = fit_protocol(&x, &y, Some(&s), 150.0).unwrap_err();
    assert_eq!(
        e,
        FitError::NonPositiveSigma {
            index: 6,
            value: -1e-3
        }
    );
    let e = fit_power(&[1.0, 2.0, 3.0], &[1.0, 2.0, 3.0], Some(&[0.1, 0.0, 0.1])).unwrap_err();
    assert!(matches!(e, FitError::NonPositiveSigma { index: 1, .. }));
}

#[test]
fn non_positive_values_for_power_law() {
    let e = fit_power(&[0.0, 1.0, 2.0], &[1.0, 2.0, 3.0], None).unwrap_err();
    assert_eq!(
        e,
        FitError::NonPositiveForLog {
            what: "x",
            index: 0,
            value: 0.0
        }
    );
    let e = fit_power(&[1.0, 2.0, 3.0], &[1.0, -2.0, 3.0], None).unwrap_err();
    assert_eq!(
        e,
        FitError::NonPositiveForLog {
            what: "y",
            index: 1,
            value: -2.0
        }
    );
}

#[test]
fn non_positive_box_length() {
    let (x, y, _) = data();
    for l in [0.0, -150.0, f64::NAN, f64::INFINITY] {
        let e = fit_exp2(&x, &y, None, l, None).unwrap_err();
        assert!(matches!(e, FitError::InvalidBoxLength { .. }), "{e}");
        let e = fit_exp1(&x, &y, None, l, None).unwrap_err();
        assert!(matches!(e, FitError::InvalidBoxLength { .. }));
    }
}

#[test]
fn invalid_range() {
    let (x, y, _) = data();
    let e = fit_exp2(&x, &y, None, 150.0, Some((30.0, 10.0))).unwrap_err();
    assert_eq!(e, FitError::InvalidRange { lo: 30.0, hi: 10.0 });
    let e = fit_exp1(&x, &y, None, 150.0, Some((f64::NAN, 10.0))).unwrap_err();
    assert!(matches!(e, FitError::InvalidRange { .. }));
    // outside [0, L]
    let e = fit_exp2(&x, &y, None, 150.0, Some((2.0, 151.0))).unwrap_err();
    assert_eq!(e, FitError::InvalidRange { lo: 2.0, hi: 151.0 });
    assert!(fit_exp1(&x, &y, None, 150.0, Some((-1.0, 10.0))).is_err());
    // L/2 <= 2: the default range is empty
    let e = fit_exp2(&[0.5, 1.0, 1.5], &[1.0, 0.5, 0.2], None, 3.0, None).unwrap_err();
    assert!(matches!(e, FitError::InvalidRange { .. }));
}

#[test]
fn fewer_points_than_parameters() {
    let (x, y, _) = data();
    // [2, 3.5] holds x = 2, 2.5, 3, 3.5: 4 points, exp2 needs 5
    let e = fit_exp2(&x, &y, None, 150.0, Some((2.0, 3.5))).unwrap_err();
    assert_eq!(
        e,
        FitError::TooFewPoints {
            model: "exp2",
            params: 4,
            needed: 5,
            got: 4,
            range: (2.0, 3.5)
        }
    );
    // exp1 with 4 points is fine (3 parameters + 1), with 3 not
    assert!(fit_exp1(&x, &y, None, 150.0, Some((2.0, 3.5))).is_ok());
    let e = fit_exp1(&x, &y, None, 150.0, Some((2.0, 3.0))).unwrap_err();
    assert!(matches!(
        e,
        FitError::TooFewPoints {
            model: "exp1",
            got: 3,
            ..
        }
    ));
    let e = fit_power(&[1.0, 2.0], &[1.0, 2.0], None).unwrap_err();
    assert!(matches!(
        e,
        FitError::TooFewPoints {
            model: "power",
            got: 2,
            needed: 3,
            ..
        }
    ));
    let e = fit_exp2(&[], &[], None, 150.0, None).unwrap_err();
    assert!(matches!(e, FitError::TooFewPoints { got: 0, .. }));
}

#[test]
fn invalid_external_errors_and_jackknife_input() {
    let (x, y, _) = data();
    let f = fit_exp2(&x, &y, None, 150.0, None).unwrap();
    let bad = Exp2Params {
        a: 0.1,
        xi: -0.1,
        b: 0.1,
        ell: 1.0,
    };
    let e = f.clone().with_external_errors(bad).unwrap_err();
    assert_eq!(
        e,
        FitError::InvalidExternalError {
            param: "xi",
            value: -0.1
        }
    );
    let bad = Exp2Params {
        a: 0.1,
        xi: 0.1,
        b: 0.1,
        ell: f64::NAN,
    };
    assert!(matches!(
        f.with_external_errors(bad).unwrap_err(),
        FitError::InvalidExternalError { param: "ell", .. }
    ));
    assert_eq!(
        jackknife_error(&[1.0]).unwrap_err(),
        FitError::TooFewJackknifeSamples { got: 1 }
    );
    assert!(matches!(
        jackknife_error(&[1.0, f64::NAN]).unwrap_err(),
        FitError::NonFinite {
            what: "estimates",
            index: 1,
            ..
        }
    ));
    let one = [PowerParams { c: 1.0, a: 1.0 }];
    assert!(matches!(
        jackknife_params(&one),
        Err(FitError::TooFewJackknifeSamples { got: 1 })
    ));
}
