//! exp2 on synthetic data with known parameters over a grid of cases, with
//! independent Gaussian noise of known sigma passed as sigmas. Every fit is
//! either flagged ill-determined or recovers its parameters within its
//! errors; the error bars have the nominal coverage.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

const L: f64 = 150.0;
const N: usize = 300; // h = 0.5

fn fit_case(truth: &Exp2Params, noise: f64, seed: u64) -> FitReport<Exp2Params> {
    let x = common::grid(L, N);
    let mut r = common::rng(seed);
    let y = common::noisy(&x, |x| exp2_model(x, truth, L), noise, &mut r);
    let s = vec![noise; x.len()];
    fit_exp2(&x, &y, Some(&s), L, None).unwrap()
}

/// Largest |z| over the parameters that have a truth (ell has none when b = 0).
fn max_z(f: &FitReport<Exp2Params>, truth: &Exp2Params) -> f64 {
    let (p, se, t) = (f.params.to_vec(), f.stderr.to_vec(), truth.to_vec());
    (0..4)
        .filter(|&k| !(truth.b == 0.0 && k == 3))
        .map(|k| common::z(p[k], t[k], se[k]))
        .fold(0.0, f64::max)
}

/// Cases whose truth passes every rule of the verdict with a wide margin
/// and whose noise leaves the relative error of ell far below 50 %:
/// ell <= 30 = 0.2 L (rule: 0.4 L), b/a >= 0.1 (rule: 0.01), xi/ell <= 0.5
/// (rule: 0.8), noise <= 1e-3 of a (so b e^{-x/ell} >= 0.1 e^{-1} stands
/// 30 noise levels above the noise over a decay length of tens of points).
fn determined(t: &Exp2Params, noise: f64) -> bool {
    t.ell <= 30.0 && t.b / t.a >= 0.1 && t.xi / t.ell <= 0.5 && noise <= 1e-3
}

#[test]
fn grid_flagged_or_within_errors() {
    let ells = [15.0, 30.0, 60.0, 0.45 * L];
    let b_over_a = [0.3, 0.1, 0.03, 0.01, 0.0];
    let xi_over_ell = [0.2, 0.5, 0.8];
    let noises = [1e-4, 1e-3, 1e-2, 2e-2];
    let seeds = 10;
    // cases that a good fit must determine: short ell, sizeable b, well separated lengths
    let (mut easy_total, mut easy_ok) = (0usize, 0usize);
    let (mut unflagged, mut beyond3, mut flagged, mut worst) = (0usize, 0usize, 0usize, 0.0f64);
    let (mut z_count, mut z_in2) = (0usize, 0usize);
    let (mut det_total, mut det_ok, mut beyond_total, mut beyond_ok) = (0usize, 0, 0usize, 0);
    let mut case = 0u64;
    for &ell in &ells {
        for &ba in &b_over_a {
            for &q in &xi_over_ell {
                for &noise in &noises {
                    case += 1;
                    let truth = Exp2Params {
                        a: 1.0,
                        xi: q * ell,
                        b: ba,
                        ell,
                    };
                    let easy = ell <= 30.0 && ba >= 0.1 && q == 0.2 && noise <= 1e-2;
                    for s in 0..seeds {
                        let f = fit_case(&truth, noise, case * 1000 + s);
                        if easy {
                            easy_total += 1;
                            easy_ok += usize::from(f.status.is_ok());
                        }
                        assert!(
                            f.params.to_vec().iter().all(|v| v.is_finite()),
                            "NaN/inf parameter for {truth:?}, noise {noise}: {f:?}"
                        );
                        assert!(f.stderr.to_vec().iter().all(|v| !v.is_nan()));
                        assert!(f.chi2_per_dof.is_finite());
                        if f.stderr.to_vec().iter().any(|v| v.is_infinite()) {
                            assert!(f.status.reasons().iter().any(|r| matches!(
                                r,
                                IllReason::SingularJacobian | IllReason::AmplitudeAtBound { .. }
                            )));
                        }
                        if determined(&truth, noise) {
                            det_total += 1;
                            det_ok += usize::from(f.status.is_ok());
                        }
                        if ell > ELL_MAX_OVER_L * L {
                            beyond_total += 1;
                            beyond_ok += usize::from(f.status.is_ok());
                        }
                        if !f.status.is_ok() {
                            flagged += 1;
                            continue;
                        }
                        unflagged += 1;
                        let zmax = max_z(&f, &truth);
                        assert!(
                            zmax < 5.0,
                            "confident wrong answer: {truth:?} noise {noise}: {:?} +- {:?}",
                            f.params,
                            f.stderr
                        );
                        worst = worst.max(zmax);
                        if zmax > 3.0 {
                            beyond3 += 1;
                        }
                        let (p, se, t) = (f.params.to_vec(), f.stderr.to_vec(), truth.to_vec());
                        for k in (0..4).filter(|&k| !(ba == 0.0 && k == 3)) {
                            z_count += 1;
                            if common::z(p[k], t[k], se[k]) < 2.0 {
                                z_in2 += 1;
                            }
                        }
                    }
                }
            }
        }
    }
    println!(
        "determined class: {det_ok}/{det_total} ok; ell > 0.4 L: {beyond_ok}/{beyond_total} ok"
    );
    let frac3 = beyond3 as f64 / unflagged as f64;
    let cov2 = z_in2 as f64 / z_count as f64;
    println!(
        "{} fits: {flagged} flagged, {unflagged} not; {beyond3} beyond 3 sigma ({frac3:.4}), \
         worst {worst:.2}; coverage(2 sigma) of unflagged {cov2:.3}",
        flagged + unflagged
    );
    // a calibrated Gaussian estimator of 4 parameters has P(max |z| > 3) <~ 1 %
    assert!(
        frac3 < 0.025,
        "{beyond3} of {unflagged} unflagged fits beyond 3 sigma"
    );
    assert!((0.9..=0.99).contains(&cov2), "coverage {cov2}");
    // Not a count of the whole grid (most of it is built to be flagged:
    // b/a = 0 and 0.01, xi/ell = 0.8, ell = 0.45 L, noise up to 2e-2), but
    // per class: the cases the data determine (see `determined`) must come
    // out determined. Measured: 147 of 160; the other 13 carry only
    // NonQuadraticChi2 (the chi^2 surface at +-2 sigma, which noise can
    // bend), which the bound allows at up to 15 %.
    assert!(
        det_ok * 100 >= det_total * 85,
        "only {det_ok}/{det_total} determined cases were not flagged"
    );
    // ell = 0.45 L is beyond the rule's 0.4 L: a fit that reports it
    // unflagged has put ell below 0.4 L with an error that hides the truth,
    // which the 3-sigma count above bounds; measured 1 of 600, bound 1 %.
    assert!(
        beyond_ok * 100 <= beyond_total,
        "{beyond_ok}/{beyond_total} fits with ell = 0.45 L not flagged"
    );
    assert!(
        easy_ok * 10 >= easy_total * 9,
        "only {easy_ok}/{easy_total} easy cases determined"
    );
}

#[test]
fn b_zero_is_never_a_confident_b() {
    // pure exponential + image: the negative term is absent
    for (k, &noise) in [1e-4, 1e-3, 1e-2, 2e-2].iter().enumerate() {
        for &xi in &[3.0, 10.0] {
            let truth = Exp2Params {
                a: 1.0,
                xi,
                b: 0.0,
                ell: 30.0,
            };
            for s in 0..10 {
                let f = fit_case(&truth, noise, 50_000 + 100 * k as u64 + s + xi as u64 * 7);
                let consistent = (f.params.b / f.stderr.b).abs() < 3.0;
                assert!(
                    !f.status.is_ok() || consistent,
                    "b = 0 data, noise {noise}: {f:?}"
                );
            }
        }
    }
}

#[test]
fn easy_case_coverage_and_never_flagged() {
    // xi = 3, ell = 15, B/A = 0.3, L = 150, noise 1e-3 (and 1e-2)
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    for (noise, seeds) in [(1e-3, 300u64), (1e-2, 200)] {
        let mut inside = [0usize; 4];
        for s in 0..seeds {
            let f = fit_case(&truth, noise, 90_000 + s);
            assert!(f.status.is_ok(), "easy case flagged: {:?}", f.status);
            assert!(f.converged);
            assert_eq!(f.error_source, ErrorSource::Covariance);
            assert!(!f.scaled_by_chi2);
            let (p, se, t) = (f.params.to_vec(), f.stderr.to_vec(), truth.to_vec());
            for k in 0..4 {
                if common::z(p[k], t[k], se[k]) < 2.0 {
                    inside[k] += 1;
                }
            }
        }
        for (k, name) in Exp2Params::NAMES.iter().enumerate() {
            let c = inside[k] as f64 / seeds as f64;
            println!("noise {noise}: coverage of {name} within 2 sigma: {c:.3}");
            assert!(
                (0.88..=0.99).contains(&c),
                "{name}: coverage {c} at noise {noise}"
            );
        }
    }
}

#[test]
fn errors_scale_with_noise_and_match_spread() {
    // The reported error must match the actual scatter of estimates over seeds.
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let seeds = 200;
    let mut ells = Vec::new();
    let mut ses = Vec::new();
    for s in 0..seeds {
        let f = fit_case(&truth, 2e-3, 120_000 + s);
        ells.push(f.params.ell);
        ses.push(f.stderr.ell);
    }
    let mean = ells.iter().sum::<f64>() / seeds as f64;
    let sd = (ells.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (seeds - 1) as f64).sqrt();
    let se_mean = ses.iter().sum::<f64>() / seeds as f64;
    println!("ell: scatter {sd:.4}, mean reported error {se_mean:.4}");
    assert!(
        (sd / se_mean - 1.0).abs() < 0.15,
        "scatter {sd} vs reported {se_mean}"
    );
    assert!((mean - 15.0).abs() < 3.0 * sd / (seeds as f64).sqrt() + 0.01);
}

#[test]
fn exp1_coverage() {
    let x = common::grid(L, N);
    for (truth, noise) in [
        (
            Exp1Params {
                a: 1.0,
                xi: 3.0,
                b_bar: 0.01,
            },
            1e-3,
        ),
        (
            Exp1Params {
                a: 0.5,
                xi: 8.0,
                b_bar: -0.02,
            },
            1e-2,
        ),
    ] {
        let seeds = 200;
        let mut inside = [0usize; 3];
        for s in 0..seeds {
            let mut r = common::rng(130_000 + s);
            let y = common::noisy(&x, |x| exp1_model(x, &truth, L), noise, &mut r);
            let f = fit_exp1(&x, &y, Some(&vec![noise; x.len()]), L, Some((2.0, L / 4.0))).unwrap();
            assert!(f.status.is_ok(), "{:?}", f.status);
            let (p, se, t) = (f.params.to_vec(), f.stderr.to_vec(), truth.to_vec());
            for k in 0..3 {
                inside[k] += usize::from(common::z(p[k], t[k], se[k]) < 2.0);
            }
        }
        for (k, name) in Exp1Params::NAMES.iter().enumerate() {
            let c = inside[k] as f64 / seeds as f64;
            println!("exp1 {truth:?}: coverage of {name} {c:.3}");
            assert!((0.88..=0.99).contains(&c), "{name}: coverage {c}");
        }
    }
}
