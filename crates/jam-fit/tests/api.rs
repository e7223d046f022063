//! Jackknife helper, external errors, report bookkeeping.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

#[test]
fn jackknife_of_block_means_is_standard_error_of_mean() {
    // theta_i = mean of all blocks but i; the jackknife error of the mean is
    // the ordinary standard error s / sqrt(n)
    let z = [1.3, -0.4, 2.2, 0.9, 0.1, 1.7, -1.1, 0.6];
    let n = z.len() as f64;
    let total: f64 = z.iter().sum();
    let deleted: Vec<f64> = z.iter().map(|zi| (total - zi) / (n - 1.0)).collect();
    let mean = total / n;
    let s = (z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let jk = jackknife_error(&deleted).unwrap();
    assert!(
        (jk - s / n.sqrt()).abs() < 1e-14,
        "{jk} vs {}",
        s / n.sqrt()
    );
    // per-parameter version
    let params: Vec<PowerParams> = deleted
        .iter()
        .map(|&d| PowerParams { c: d, a: 2.0 * d })
        .collect();
    let e = jackknife_params(&params).unwrap();
    assert!((e.c - jk).abs() < 1e-14 && (e.a - 2.0 * jk).abs() < 1e-14);
}

#[test]
fn external_errors_replace_and_reevaluate_status() {
    let l = 150.0;
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let x = common::grid(l, 300);
    let mut r = common::rng(11);
    let y = common::noisy(&x, |x| exp2_model(x, &truth, l), 1e-3, &mut r);
    let f = fit_exp2(&x, &y, Some(&vec![1e-3; x.len()]), l, None).unwrap();
    assert!(f.status.is_ok());
    let small = Exp2Params {
        a: 0.01,
        xi: 0.05,
        b: 0.01,
        ell: 1.0,
    };
    let g = f.clone().with_external_errors(small).unwrap();
    assert_eq!(g.error_source, ErrorSource::External);
    assert_eq!(g.stderr, small);
    assert_eq!(g.params, f.params);
    assert!(g.status.is_ok());
    // an external error of 60 % on ell makes the fit ill-determined
    let big = Exp2Params {
        ell: 0.6 * f.params.ell,
        ..small
    };
    let h = f.with_external_errors(big).unwrap();
    assert_eq!(h.status.reasons().len(), 1);
    assert!(matches!(
        h.status.reasons()[0],
        IllReason::LargeRelativeError { param: "ell", relative_error } if (relative_error - 0.6).abs() < 1e-12
    ));
}

#[test]
fn sigmas_are_used_unscaled_and_absence_scales() {
    // doubling the sigmas doubles the errors when given; without sigmas the
    // errors follow the scatter
    let l = 150.0;
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let x = common::grid(l, 300);
    let mut r = common::rng(12);
    let y = common::noisy(&x, |x| exp2_model(x, &truth, l), 1e-3, &mut r);
    let f1 = fit_exp2(&x, &y, Some(&vec![1e-3; x.len()]), l, None).unwrap();
    let f2 = fit_exp2(&x, &y, Some(&vec![2e-3; x.len()]), l, None).unwrap();
    let f0 = fit_exp2(&x, &y, None, l, None).unwrap();
    assert!(!f1.scaled_by_chi2 && f0.scaled_by_chi2);
    assert!((f2.stderr.ell / f1.stderr.ell - 2.0).abs() < 1e-6);
    assert!((f2.chi2_per_dof * 4.0 / f1.chi2_per_dof - 1.0).abs() < 1e-6);
    // no sigmas: chi2/dof estimates sigma^2 = 1e-6
    assert!(
        (f0.chi2_per_dof / 1e-6 - 1.0).abs() < 0.25,
        "{}",
        f0.chi2_per_dof
    );
    let ratio = f0.stderr.ell / f1.stderr.ell;
    assert!((ratio - f1.chi2_per_dof.sqrt()).abs() < 1e-3 * ratio);
}

#[test]
fn autocorrelation_time_of_known_sequences() {
    let mut r = common::rng(5);
    let white: Vec<f64> = (0..20_000).map(|_| common::gauss(&mut r)).collect();
    let (tau, _) = integrated_autocorrelation_time(&white).unwrap();
    assert!((tau - 0.5).abs() < 0.05, "{tau}");
    let phi: f64 = 0.8;
    let ar = common::ar1(20_000, phi, 1.0, &mut r);
    let (tau, m) = integrated_autocorrelation_time(&ar).unwrap();
    let want = (1.0 + phi) / (2.0 * (1.0 - phi)); // 4.5
    assert!(
        (tau - want).abs() < 0.1 * want,
        "{tau} vs {want} (window {m})"
    );
    assert_eq!(integrated_autocorrelation_time(&white[..19]), None);
}

/// The verdicts are typed in JSON: a status is the list of its reasons,
/// each tagged by name, and reads back to the same value; a parameter name
/// that no model has is refused.
#[test]
fn verdicts_round_trip_through_json_as_tagged_reasons() {
    use jam_fit::{FitStatus, IllReason};
    let status = FitStatus::IllDetermined(vec![
        IllReason::SmallBOverA { ratio: 0.004 },
        IllReason::NonQuadraticChi2 {
            param: "b",
            ratio: 0.31,
        },
        IllReason::SingularJacobian,
    ]);
    let text = serde_json::to_string(&status).unwrap();
    assert_eq!(
        text,
        r#"[{"reason":"SmallBOverA","ratio":0.004},{"reason":"NonQuadraticChi2","param":"b","ratio":0.31},{"reason":"SingularJacobian"}]"#
    );
    let back: FitStatus = serde_json::from_str(&text).unwrap();
    assert_eq!(back, status);
    assert_eq!(serde_json::to_string(&FitStatus::Ok).unwrap(), "[]");
    assert_eq!(
        serde_json::from_str::<FitStatus>("[]").unwrap(),
        FitStatus::Ok
    );
    // An infinite relative error is written as null and read back as NaN.
    let inf = FitStatus::IllDetermined(vec![IllReason::LargeRelativeError {
        param: "ell",
        relative_error: f64::INFINITY,
    }]);
    let text = serde_json::to_string(&inf).unwrap();
    assert!(text.contains(r#""relative_error":null"#), "{text}");
    match serde_json::from_str::<FitStatus>(&text).unwrap().reasons() {
        [
            IllReason::LargeRelativeError {
                param: "ell",
                relative_error,
            },
        ] => {
            assert!(relative_error.is_nan())
        }
        other => panic!("{other:?}"),
    }
    let unknown = r#"[{"reason":"NonQuadraticChi2","param":"zeta","ratio":0.3}]"#;
    let err = serde_json::from_str::<FitStatus>(unknown).unwrap_err();
    assert!(err.to_string().contains("unknown fit parameter"), "{err}");
}
