//! The verdict rules at their edges: each threshold of docs/analysis.md
//! ("Fit models") just inside and just outside, with the exact verdict
//! asserted (not "some reason"), and each structural/parameter reason in the
//! place `with_external_errors` needs it.
//!
//! The reference for the rule tests is the text of the criteria itself
//! (`ell > 0.4 L`, `b/a < 0.01`, `xi/ell > 0.8`, `stderr/value > 0.5`,
//! `xi > 0.4 L`), evaluated on numbers chosen so that the edge value is
//! exact in binary floating point (e.g. `0.4 * 100` rounds to exactly 40,
//! `8 / 10` to the double nearest 0.8, the same double as the constant):
//! at the edge the rule must not fire, one step outside it must.
//! The fit tests use noiseless synthetic g(x) whose true parameters lie
//! well on either side of an edge, so that the verdict follows from the
//! truth and not from how the fit happens to come out.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::float_cmp)]

mod common;

use jam_fit::{
    ELL_MAX_OVER_L, ErrorSource, Exp1Params, Exp2Params, FitError, FitReport, FitStatus,
    IllDetermination, IllReason, MAX_RELATIVE_ERROR, MAX_XI_OVER_ELL, MIN_B_OVER_A,
    MIN_TERM_DELTA_CHI2, PowerParams, exp1_model, exp2_model, fit_exp1, fit_exp2, fit_power,
};

const L: f64 = 100.0;

/// A well-determined exp2 point: no rule fires.
const OK2: Exp2Params = Exp2Params {
    a: 1.0,
    xi: 2.0,
    b: 0.5,
    ell: 10.0,
};
/// Its errors: relative error of ell 0.1.
const SE2: Exp2Params = Exp2Params {
    a: 0.01,
    xi: 0.01,
    b: 0.01,
    ell: 1.0,
};

fn exp2_reasons(p: Exp2Params, se: Exp2Params) -> Vec<IllReason> {
    p.ill_reasons(&se, Some(L))
}

#[test]
fn the_edges_are_exact_doubles() {
    // The edge values below rely on these roundings.
    assert_eq!(ELL_MAX_OVER_L * L, 40.0);
    assert_eq!(0.02 / 2.0, MIN_B_OVER_A);
    assert_eq!(8.0 / 10.0, MAX_XI_OVER_ELL);
    assert_eq!(5.0 / 10.0, MAX_RELATIVE_ERROR);
}

#[test]
fn exp2_ok_point_has_no_reason() {
    assert_eq!(exp2_reasons(OK2, SE2), vec![]);
    assert_eq!(OK2.ill_reasons(&SE2, None), vec![]);
}

#[test]
fn ell_near_half_box_edge() {
    // ell = 0.4 L exactly: not "> 0.4 L".
    let edge = Exp2Params { ell: 40.0, ..OK2 };
    let se = Exp2Params { ell: 4.0, ..SE2 };
    assert_eq!(exp2_reasons(edge, se), vec![]);
    // Just outside.
    let out = Exp2Params {
        ell: 40.0 + 1e-9,
        ..OK2
    };
    assert_eq!(
        exp2_reasons(out, se),
        vec![IllReason::EllNearHalfBox {
            ell: 40.0 + 1e-9,
            l: L
        }]
    );
    // Without a box length the rule cannot be applied.
    assert_eq!(out.ill_reasons(&se, None), vec![]);
    // The rule scales with L: the same ell in a box of 2.5 * 40 + 1 passes,
    // in one of 2.5 * 40 - 1 does not.
    assert_eq!(out.ill_reasons(&se, Some(101.0)), vec![]);
    assert_eq!(out.ill_reasons(&se, Some(99.0)).len(), 1);
}

#[test]
fn small_b_over_a_edge() {
    // b / a = 0.01 exactly: supported.
    let edge = Exp2Params {
        a: 2.0,
        b: 0.02,
        ..OK2
    };
    assert_eq!(exp2_reasons(edge, SE2), vec![]);
    let out = Exp2Params {
        a: 2.0,
        b: 0.0199,
        ..OK2
    };
    assert_eq!(
        exp2_reasons(out, SE2),
        vec![IllReason::SmallBOverA {
            ratio: 0.0199 / 2.0
        }]
    );
    // b <= 0 is included, and so is an undefined ratio (NaN never passes).
    let neg = Exp2Params { b: -0.1, ..OK2 };
    assert_eq!(
        exp2_reasons(neg, SE2),
        vec![IllReason::SmallBOverA { ratio: -0.1 }]
    );
    let nan = exp2_reasons(
        Exp2Params {
            a: 0.0,
            b: 0.0,
            ..OK2
        },
        SE2,
    );
    assert!(matches!(nan[..], [IllReason::SmallBOverA { ratio }] if ratio.is_nan()));
}

#[test]
fn xi_over_ell_edge() {
    // xi / ell = 0.8 exactly: separable.
    let edge = Exp2Params { xi: 8.0, ..OK2 };
    assert_eq!(exp2_reasons(edge, SE2), vec![]);
    let out = Exp2Params { xi: 8.001, ..OK2 };
    assert_eq!(
        exp2_reasons(out, SE2),
        vec![IllReason::XiOverEllLarge {
            ratio: 8.001 / 10.0
        }]
    );
}

#[test]
fn exp2_relative_error_edge() {
    // stderr(ell) / ell = 0.5 exactly: determined.
    let se = Exp2Params { ell: 5.0, ..SE2 };
    assert_eq!(exp2_reasons(OK2, se), vec![]);
    let se = Exp2Params { ell: 5.001, ..SE2 };
    assert_eq!(
        exp2_reasons(OK2, se),
        vec![IllReason::LargeRelativeError {
            param: "ell",
            relative_error: 5.001 / 10.0
        }]
    );
    // An infinite error (singular Jacobian) fails, and so does a NaN.
    let se = Exp2Params {
        ell: f64::INFINITY,
        ..SE2
    };
    assert_eq!(exp2_reasons(OK2, se).len(), 1);
    let se = Exp2Params {
        ell: f64::NAN,
        ..SE2
    };
    assert_eq!(exp2_reasons(OK2, se).len(), 1);
    // Only ell's error counts: huge errors of the others do not.
    let se = Exp2Params {
        a: 1e9,
        xi: 1e9,
        b: 1e9,
        ell: 1.0,
    };
    assert_eq!(exp2_reasons(OK2, se), vec![]);
}

#[test]
fn exp2_reasons_come_in_rule_order() {
    let bad = Exp2Params {
        a: 1.0,
        xi: 45.0,
        b: 0.001,
        ell: 50.0,
    };
    let se = Exp2Params { ell: 30.0, ..SE2 };
    assert_eq!(
        exp2_reasons(bad, se),
        vec![
            IllReason::EllNearHalfBox { ell: 50.0, l: L },
            IllReason::SmallBOverA { ratio: 0.001 },
            IllReason::XiOverEllLarge { ratio: 0.9 },
            IllReason::LargeRelativeError {
                param: "ell",
                relative_error: 0.6
            },
        ]
    );
}

const OK1: Exp1Params = Exp1Params {
    a: 1.0,
    xi: 10.0,
    b_bar: 0.01,
};
const SE1: Exp1Params = Exp1Params {
    a: 0.01,
    xi: 1.0,
    b_bar: 0.01,
};

#[test]
fn exp1_edges() {
    assert_eq!(OK1.ill_reasons(&SE1, Some(L)), vec![]);
    // xi = 0.4 L exactly: not "> 0.4 L"; just above: XiNearHalfBox.
    let se = Exp1Params { xi: 4.0, ..SE1 };
    let edge = Exp1Params { xi: 40.0, ..OK1 };
    assert_eq!(edge.ill_reasons(&se, Some(L)), vec![]);
    let out = Exp1Params {
        xi: 40.0 + 1e-9,
        ..OK1
    };
    assert_eq!(
        out.ill_reasons(&se, Some(L)),
        vec![IllReason::XiNearHalfBox {
            xi: 40.0 + 1e-9,
            l: L
        }]
    );
    assert_eq!(out.ill_reasons(&se, None), vec![]);
    assert_eq!(out.ill_reasons(&se, Some(101.0)), vec![]);
    // Relative error of xi: 0.5 passes, above fails.
    let se = Exp1Params { xi: 5.0, ..SE1 };
    assert_eq!(OK1.ill_reasons(&se, Some(L)), vec![]);
    let se = Exp1Params { xi: 5.001, ..SE1 };
    assert_eq!(
        OK1.ill_reasons(&se, Some(L)),
        vec![IllReason::LargeRelativeError {
            param: "xi",
            relative_error: 5.001 / 10.0
        }]
    );
    let se = Exp1Params {
        xi: f64::NAN,
        ..SE1
    };
    assert_eq!(OK1.ill_reasons(&se, Some(L)).len(), 1);
    // The amplitudes' errors do not count.
    let se = Exp1Params {
        a: 1e9,
        xi: 1.0,
        b_bar: 1e9,
    };
    assert_eq!(OK1.ill_reasons(&se, Some(L)), vec![]);
}

#[test]
fn power_law_has_no_parameter_rule() {
    let p = PowerParams { c: 1.0, a: -0.5 };
    let se = PowerParams {
        c: 1e9,
        a: f64::INFINITY,
    };
    assert_eq!(p.ill_reasons(&se, Some(L)), vec![]);
}

#[test]
fn structural_reasons_are_exactly_the_fit_based_ones() {
    let structural = [
        IllReason::SingularJacobian,
        IllReason::NotConverged,
        IllReason::AmplitudeAtBound {
            param: "b",
            unconstrained: -0.1,
        },
        IllReason::NonQuadraticChi2 {
            param: "ell",
            ratio: 0.3,
        },
        IllReason::TermNotSignificant {
            param: "b",
            delta_chi2: 1.0,
        },
    ];
    let from_values = [
        IllReason::EllNearHalfBox { ell: 50.0, l: L },
        IllReason::SmallBOverA { ratio: 0.001 },
        IllReason::XiOverEllLarge { ratio: 0.9 },
        IllReason::LargeRelativeError {
            param: "ell",
            relative_error: 0.6,
        },
        IllReason::XiNearHalfBox { xi: 50.0, l: L },
    ];
    for r in structural {
        assert!(r.is_structural(), "{r:?}");
    }
    for r in from_values {
        assert!(!r.is_structural(), "{r:?}");
    }
}

/// A report as a fit would give it, with the given status.
fn report(status: FitStatus) -> FitReport<Exp2Params> {
    FitReport {
        params: OK2,
        stderr: Exp2Params { ell: 8.0, ..SE2 },
        covariance: None,
        chi2_per_dof: 1.0,
        dof: 10,
        n_points: 14,
        range: (2.0, 50.0),
        box_length: Some(L),
        iterations: 5,
        converged: true,
        scaled_by_chi2: true,
        error_source: ErrorSource::Covariance,
        residual_autocorrelation_time: None,
        status,
    }
}

#[test]
fn external_errors_keep_structural_reasons_and_redo_the_others() {
    let before = report(FitStatus::IllDetermined(vec![
        IllReason::SingularJacobian,
        IllReason::LargeRelativeError {
            param: "ell",
            relative_error: 0.8,
        },
        IllReason::TermNotSignificant {
            param: "b",
            delta_chi2: 3.0,
        },
    ]));
    // Small external errors: the parameter reason goes, the structural stay.
    let after = before.clone().with_external_errors(SE2).unwrap();
    assert_eq!(after.error_source, ErrorSource::External);
    assert_eq!(after.stderr, SE2);
    assert_eq!(
        after.status,
        FitStatus::IllDetermined(vec![
            IllReason::SingularJacobian,
            IllReason::TermNotSignificant {
                param: "b",
                delta_chi2: 3.0
            },
        ])
    );
    // A parameter reason on the old errors goes away entirely.
    let only_param = report(FitStatus::IllDetermined(vec![
        IllReason::LargeRelativeError {
            param: "ell",
            relative_error: 0.8,
        },
    ]));
    let after = only_param.with_external_errors(SE2).unwrap();
    assert_eq!(after.status, FitStatus::Ok);
    assert!(after.status.is_ok());
    // Large external errors add the reason, computed from the new errors.
    let ok = report(FitStatus::Ok);
    let after = ok
        .with_external_errors(Exp2Params { ell: 6.0, ..SE2 })
        .unwrap();
    assert_eq!(
        after.status.reasons(),
        &[IllReason::LargeRelativeError {
            param: "ell",
            relative_error: 0.6
        }]
    );
}

#[test]
fn external_errors_must_be_finite_and_non_negative() {
    // Zero is a valid error (a parameter every block agrees on).
    let zero = Exp2Params {
        a: 0.0,
        xi: 0.0,
        b: 0.0,
        ell: 0.0,
    };
    let after = report(FitStatus::Ok).with_external_errors(zero).unwrap();
    assert_eq!(after.stderr, zero);
    for (bad, name) in [
        (Exp2Params { a: -1e-300, ..SE2 }, "a"),
        (
            Exp2Params {
                xi: f64::NAN,
                ..SE2
            },
            "xi",
        ),
        (
            Exp2Params {
                b: f64::INFINITY,
                ..SE2
            },
            "b",
        ),
        (
            Exp2Params {
                ell: -f64::INFINITY,
                ..SE2
            },
            "ell",
        ),
    ] {
        match report(FitStatus::Ok).with_external_errors(bad) {
            Err(FitError::InvalidExternalError { param, .. }) => assert_eq!(param, name),
            other => panic!("{bad:?}: expected InvalidExternalError for {name}, got {other:?}"),
        }
    }
}

fn grid() -> Vec<f64> {
    common::grid(L, 400)
}

fn exp2_fit(truth: Exp2Params) -> FitReport<Exp2Params> {
    let x = grid();
    let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, L)).collect();
    fit_exp2(&x, &y, None, L, None).unwrap()
}

#[test]
fn fit_flags_ell_near_half_box_from_the_truth() {
    // Noiseless data: the fit recovers ell, and the verdict follows the truth
    // on either side of 0.4 L.
    let inside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 0.36 * L,
    });
    assert!((inside.params.ell / (0.36 * L) - 1.0).abs() < 1e-3);
    assert!(
        !inside
            .status
            .reasons()
            .iter()
            .any(|r| matches!(r, IllReason::EllNearHalfBox { .. })),
        "{:?}",
        inside.status
    );
    let outside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 0.44 * L,
    });
    assert!((outside.params.ell / (0.44 * L) - 1.0).abs() < 1e-3);
    assert!(
        outside
            .status
            .reasons()
            .iter()
            .any(|r| matches!(*r, IllReason::EllNearHalfBox { ell, l } if ell == outside.params.ell && l == L)),
        "{:?}",
        outside.status
    );
}

#[test]
fn fit_flags_xi_over_ell_from_the_truth() {
    let inside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 7.0,
        b: 0.5,
        ell: 10.0,
    });
    assert_eq!(inside.status, FitStatus::Ok, "xi/ell = 0.7");
    let outside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 9.0,
        b: 0.5,
        ell: 10.0,
    });
    let q = outside.params.xi / outside.params.ell;
    assert!((q - 0.9).abs() < 1e-3, "{q}");
    assert!(
        outside
            .status
            .reasons()
            .contains(&IllReason::XiOverEllLarge { ratio: q }),
        "{:?}",
        outside.status
    );
}

#[test]
fn fit_flags_small_b_over_a_from_the_truth() {
    // b/a = 0.02 (noiseless, so the term is significant): Ok.
    let inside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 2.0,
        b: 0.02,
        ell: 10.0,
    });
    assert_eq!(inside.status, FitStatus::Ok);
    // b/a = 0.005: SmallBOverA with the fitted ratio.
    let outside = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 2.0,
        b: 0.005,
        ell: 10.0,
    });
    let ratio = outside.params.b / outside.params.a;
    assert!((ratio - 0.005).abs() < 1e-5, "{ratio}");
    assert!(
        outside
            .status
            .reasons()
            .contains(&IllReason::SmallBOverA { ratio }),
        "{:?}",
        outside.status
    );
}

#[test]
fn fit_flags_amplitude_at_bound_for_a_positive_second_term() {
    // g = a e^{-x/xi} + |b| e^{-x/ell}: the unconstrained b is negative, so
    // b sits at its bound 0 and the reason names it with that value.
    let fit = exp2_fit(Exp2Params {
        a: 1.0,
        xi: 2.0,
        b: -0.3,
        ell: 10.0,
    });
    assert_eq!(fit.params.b, 0.0);
    assert!(fit.stderr.b.is_infinite());
    let bound: Vec<_> = fit
        .status
        .reasons()
        .iter()
        .filter_map(|r| match *r {
            IllReason::AmplitudeAtBound {
                param,
                unconstrained,
            } => Some((param, unconstrained)),
            _ => None,
        })
        .collect();
    assert_eq!(bound.len(), 1, "{:?}", fit.status);
    assert_eq!(bound[0].0, "b");
    // The unconstrained optimum is the truth (noiseless data, model exact).
    assert!((bound[0].1 + 0.3).abs() < 1e-6, "{}", bound[0].1);
}

#[test]
fn fit_flags_an_insignificant_second_term() {
    // Pure a e^{-x/xi} plus independent noise of known sigma: the b term
    // improves chi^2 only by what fitting noise gives (chi^2 with two extra
    // parameters, mean 2), far below 11.83; at the largest amplitude where
    // the term carries chi^2 ~ (b / sigma)^2 * (points it covers) >> 11.83
    // it is significant.
    let x = grid();
    let sigma = 1e-3;
    let s = vec![sigma; x.len()];
    let mut any_flagged = 0;
    for seed in 0..4 {
        let mut r = common::rng(100 + seed);
        let y = common::noisy(
            &x,
            |x| {
                exp2_model(
                    x,
                    &Exp2Params {
                        a: 1.0,
                        xi: 2.0,
                        b: 0.0,
                        ell: 10.0,
                    },
                    L,
                )
            },
            sigma,
            &mut r,
        );
        let fit = fit_exp2(&x, &y, Some(&s), L, None).unwrap();
        let flagged = fit.status.reasons().iter().any(|r| match *r {
            IllReason::TermNotSignificant { param, delta_chi2 } => {
                assert_eq!(param, "b");
                assert!((0.0..MIN_TERM_DELTA_CHI2).contains(&delta_chi2));
                true
            }
            IllReason::AmplitudeAtBound { param, .. } => {
                assert_eq!(param, "b");
                true
            }
            _ => false,
        });
        any_flagged += usize::from(flagged);
        assert!(!fit.status.is_ok(), "seed {seed}: {:?}", fit.status);
    }
    assert_eq!(any_flagged, 4);
    let mut r = common::rng(7);
    let y = common::noisy(
        &x,
        |x| {
            exp2_model(
                x,
                &Exp2Params {
                    a: 1.0,
                    xi: 2.0,
                    b: 0.05,
                    ell: 10.0,
                },
                L,
            )
        },
        sigma,
        &mut r,
    );
    let fit = fit_exp2(&x, &y, Some(&s), L, None).unwrap();
    assert_eq!(fit.status, FitStatus::Ok);
}

#[test]
fn exp1_flags_a_decay_term_the_data_do_not_support() {
    // A constant plus independent noise of known sigma: the exp1 decay term
    // improves chi^2 only by what fitting noise gives (two extra parameters,
    // mean 2), far below 11.83: flagged for every seed. A decay of amplitude
    // 50 sigma over a few points is significant: Ok.
    let x = grid();
    let sigma = 1e-3;
    let s = vec![sigma; x.len()];
    for seed in 0..4 {
        let mut r = common::rng(200 + seed);
        let y = common::noisy(&x, |_| 0.1, sigma, &mut r);
        let fit = fit_exp1(&x, &y, Some(&s), L, None).unwrap();
        let flagged = fit.status.reasons().iter().any(|r| match *r {
            IllReason::TermNotSignificant { param, delta_chi2 } => {
                assert_eq!(param, "a");
                assert!((0.0..MIN_TERM_DELTA_CHI2).contains(&delta_chi2));
                true
            }
            IllReason::AmplitudeAtBound { param, .. } => {
                assert_eq!(param, "a");
                true
            }
            _ => false,
        });
        assert!(flagged, "seed {seed}: {:?}", fit.status);
    }
    let mut r = common::rng(9);
    let truth = Exp1Params {
        a: 0.05,
        xi: 2.0,
        b_bar: -0.1,
    };
    let y = common::noisy(&x, |x| exp1_model(x, &truth, L), sigma, &mut r);
    let fit = fit_exp1(&x, &y, Some(&s), L, None).unwrap();
    assert_eq!(fit.status, FitStatus::Ok);
}

#[test]
fn fit_flags_xi_near_half_box_from_the_truth() {
    let x = grid();
    for (xi, flagged) in [(0.3 * L, false), (0.5 * L, true)] {
        let truth = Exp1Params {
            a: 1.0,
            xi,
            b_bar: 0.1,
        };
        let y: Vec<f64> = x.iter().map(|&x| exp1_model(x, &truth, L)).collect();
        let fit = fit_exp1(&x, &y, None, L, None).unwrap();
        assert!((fit.params.xi / xi - 1.0).abs() < 1e-3, "{xi}: {fit:?}");
        let has = fit.status.reasons().iter().any(
            |r| matches!(*r, IllReason::XiNearHalfBox { xi, l } if xi == fit.params.xi && l == L),
        );
        assert_eq!(has, flagged, "xi = {xi}: {:?}", fit.status);
    }
}

#[test]
fn power_fit_is_ok_on_a_power_law() {
    let x: Vec<f64> = (1..20).map(f64::from).collect();
    let y: Vec<f64> = x.iter().map(|&x| 3.0 * x.powf(-0.7)).collect();
    let fit = fit_power(&x, &y, None).unwrap();
    assert_eq!(fit.status, FitStatus::Ok);
}
