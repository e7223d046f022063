//! Correlated noise along x (AR(1), correlation length 5 points) without
//! sigmas: the residual autocorrelation is detected and the inflated errors
//! cover the truth near the nominal rate, while the uninflated ones do not.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

#[test]
fn ar1_noise_is_detected_and_errors_inflated() {
    let l = 150.0;
    let x = common::grid(l, 1200); // h = 0.125, 585 points in [2, 75]
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let phi = (-1.0f64 / 5.0).exp();
    let tau_true = (1.0 + phi) / (2.0 * (1.0 - phi)); // 5.02 points
    let seeds = 200;
    let (mut inflated_in, mut raw_in, mut total, mut detected, mut flagged) = (0, 0, 0, 0, 0);
    let mut taus = Vec::new();
    for s in 0..seeds {
        let mut r = common::rng(7000 + s);
        let e = common::ar1(x.len(), phi, 1e-3, &mut r);
        let y: Vec<f64> = x
            .iter()
            .zip(&e)
            .map(|(&x, e)| exp2_model(x, &truth, l) + e)
            .collect();
        let f = fit_exp2(&x, &y, None, l, None).unwrap();
        taus.push(f.residual_autocorrelation_time.unwrap());
        let factor = match f.error_source {
            ErrorSource::CovarianceInflated { factor } => {
                detected += 1;
                factor
            }
            _ => 1.0,
        };
        if !f.status.is_ok() {
            flagged += 1;
            continue;
        }
        for ((p, se), t) in f
            .params
            .to_vec()
            .iter()
            .zip(f.stderr.to_vec())
            .zip(truth.to_vec())
        {
            total += 1;
            if common::z(*p, t, se) < 2.0 {
                inflated_in += 1;
            }
            if common::z(*p, t, se / factor) < 2.0 {
                raw_in += 1;
            }
        }
    }
    taus.sort_by(f64::total_cmp);
    let median_tau = taus[taus.len() / 2];
    let cov_inflated = inflated_in as f64 / total as f64;
    let cov_raw = raw_in as f64 / total as f64;
    println!(
        "tau true {tau_true:.2} median est {median_tau:.2}; detected {detected}/{seeds}; flagged \
         {flagged}; coverage(2 sigma) inflated {cov_inflated:.3}, uninflated {cov_raw:.3}"
    );
    assert!(
        detected >= seeds * 98 / 100,
        "detection fired only {detected}/{seeds}"
    );
    assert!(
        (0.6 * tau_true..1.2 * tau_true).contains(&median_tau),
        "median tau {median_tau}"
    );
    assert!(flagged <= seeds / 20, "{flagged} flagged");
    assert!(
        (0.88..=0.995).contains(&cov_inflated),
        "inflated coverage {cov_inflated}"
    );
    assert!(
        cov_raw < 0.75,
        "uninflated coverage {cov_raw} should be far below 95%"
    );
}

#[test]
fn independent_noise_is_not_inflated() {
    let l = 150.0;
    let x = common::grid(l, 1200);
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let seeds = 100;
    let mut detected = 0;
    let mut taus = Vec::new();
    for s in 0..seeds {
        let mut r = common::rng(9000 + s);
        let y = common::noisy(&x, |x| exp2_model(x, &truth, l), 1e-3, &mut r);
        let f = fit_exp2(&x, &y, None, l, None).unwrap();
        taus.push(f.residual_autocorrelation_time.unwrap());
        if matches!(f.error_source, ErrorSource::CovarianceInflated { .. }) {
            detected += 1;
        }
    }
    taus.sort_by(f64::total_cmp);
    let median_tau = taus[taus.len() / 2];
    println!("white noise: median tau {median_tau:.3}, inflated in {detected}/{seeds}");
    assert!((0.4..0.6).contains(&median_tau), "median tau {median_tau}");
    assert!(
        detected <= seeds / 10,
        "false detection in {detected}/{seeds}"
    );
}
