//! The paper's protocol: exp2, falling back to exp1 when ill-determined.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

const L: f64 = 150.0;

#[test]
fn clean_two_exponential_uses_exp2() {
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let x = common::grid(L, 300);
    for s in 0..20 {
        let mut r = common::rng(300 + s);
        let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 1e-3, &mut r);
        let sig = vec![1e-3; x.len()];
        let out = fit_protocol(&x, &y, Some(&sig), L).unwrap();
        assert_eq!(out.choice, ModelChoice::Exp2);
        assert!(out.exp1.is_none());
        assert!(out.exp2.status.is_ok());
        assert_eq!(out.exp2.range, (2.0, 75.0));
        assert!(common::z(out.exp2.params.ell, 15.0, out.exp2.stderr.ell) < 4.0);
    }
}

#[test]
fn b_zero_falls_back_to_exp1_on_quarter_box() {
    // pure exponential with its periodic image, optionally minus a constant tail
    let x = common::grid(L, 300);
    for b_bar in [0.0, 2e-3] {
        let truth = Exp1Params {
            a: 1.0,
            xi: 3.0,
            b_bar,
        };
        let mut unsupported = 0;
        for s in 0..20 {
            let mut r = common::rng(500 + s);
            let y = common::noisy(&x, |x| exp1_model(x, &truth, L), 1e-3, &mut r);
            let sig = vec![1e-3; x.len()];
            let out = fit_protocol(&x, &y, Some(&sig), L).unwrap();
            let ModelChoice::Exp1 { reasons, cutoff } = &out.choice else {
                panic!("exp2 accepted for b = 0 data: {:?}", out.exp2);
            };
            assert_eq!(reasons.as_slice(), out.exp2.status.reasons());
            // the B term is not supported by the data
            let b_unsupported = reasons.iter().any(|r| {
                matches!(
                    r,
                    IllReason::SmallBOverA { .. }
                        | IllReason::AmplitudeAtBound { param: "b", .. }
                        | IllReason::TermNotSignificant { param: "b", .. }
                )
            });
            unsupported += usize::from(b_unsupported);
            // g decreases monotonically to L/2: no interior minimum -> x < L/4
            assert_eq!(*cutoff, Exp1Cutoff::NoInteriorMinimum);
            let e1 = out.exp1.as_ref().unwrap();
            assert_eq!(e1.range, (2.0, L / 4.0));
            assert_eq!(e1.n_points, 72); // x = k/2, k = 4..=75
            assert!(e1.status.is_ok(), "{:?}", e1.status);
            for ((p, se), t) in e1
                .params
                .to_vec()
                .iter()
                .zip(e1.stderr.to_vec())
                .zip(truth.to_vec())
            {
                assert!(
                    common::z(*p, t, se) < 4.0,
                    "{:?} +- {:?} vs {truth:?}",
                    e1.params,
                    e1.stderr
                );
            }
        }
        // noise can mimic a weak short-range B term now and then; it is then
        // flagged for other reasons (checked above: exp1 was used)
        assert!(
            unsupported >= 16,
            "B term judged unsupported in only {unsupported}/20"
        );
    }
}

#[test]
fn long_ell_with_interior_minimum_uses_exp1_below_minimum() {
    // ell = 0.45 L: exp2 flagged (ell > 0.4 L or otherwise), g has a clear minimum
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 0.45 * L,
    };
    // the true minimum of g on [2, L/2], on a fine grid
    let fine: Vec<f64> = (0..=73_000).map(|k| 2.0 + k as f64 * 1e-3).collect();
    let x_true = fine
        .iter()
        .copied()
        .min_by(|a, b| exp2_model(*a, &truth, L).total_cmp(&exp2_model(*b, &truth, L)))
        .unwrap();
    assert!(x_true > 10.0 && x_true < 20.0, "{x_true}");
    let x = common::grid(L, 300);
    for s in 0..20 {
        let mut r = common::rng(800 + s);
        let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 1e-4, &mut r);
        let out = fit_protocol(&x, &y, None, L).unwrap();
        let ModelChoice::Exp1 {
            cutoff: Exp1Cutoff::BelowMinimum { x_min },
            ..
        } = out.choice
        else {
            panic!("expected exp1 below the minimum, got {:?}", out.choice);
        };
        assert!(
            (x_min - x_true).abs() < 1.0,
            "x_min {x_min} vs true {x_true}"
        );
        let e1 = out.exp1.unwrap();
        assert_eq!(e1.range, (2.0, 0.8 * x_min));
        let expected_points = x
            .iter()
            .filter(|&&v| (2.0..=0.8 * x_min).contains(&v))
            .count();
        assert_eq!(e1.n_points, expected_points);
    }
}

/// The xi start: on exact exp2 data the iteration stops at the first grid
/// point at or above `xi`, and the reported fit is the plain exp2 fit on that
/// range (a second, direct fit).
#[test]
fn xi_start_converges_to_the_first_point_past_three_xi() {
    let l = 150.0;
    for xi in [1.5, 3.1, 5.3, 8.7] {
        let truth = Exp2Params {
            a: 1.0,
            xi,
            b: 0.05,
            ell: 4.0 * xi,
        };
        let x = common::grid(l, 300);
        let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, l)).collect();
        let out = fit_protocol_with(&x, &y, None, l, &Protocol::PAPER).unwrap();
        assert_eq!(out.choice, ModelChoice::Exp2, "xi = {xi}");
        let expected = (START_XI_MULTIPLE * xi).max(DEFAULT_X_MIN);
        assert!(out.start.converged);
        // one fit at the floor, and at least a second one when 3 xi lies above it
        assert!(out.start.iterations > usize::from(expected > 2.0));
        // the start is a fixed point: the points from it are those from xi
        assert_eq!(
            x.partition_point(|&v| v < out.start.start),
            x.partition_point(|&v| v < expected),
            "xi = {xi}: start {}",
            out.start.start
        );
        let direct = fit_exp2(&x, &y, None, l, Some((out.start.start, 0.5 * l))).unwrap();
        assert_eq!(direct.params, out.exp2.params);
        assert!((out.exp2.params.xi - xi).abs() < 1e-6 * xi);
        // the paper's comparison is always there
        assert!(out.exp1.is_some());
    }
}

/// An exp2 that is acceptable from every start, but whose start rule is
/// never met below L/4 (`factor xi` beyond it), is not the result: the
/// protocol falls back to exp1 (docs/analysis.md, "The fit range and its
/// systematic error").
#[test]
fn unconverged_start_falls_back_to_exp1() {
    let l = 150.0;
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.05,
        ell: 12.0,
    };
    let x = common::grid(l, 300);
    let y: Vec<f64> = x.iter().map(|&x| exp2_model(x, &truth, l)).collect();
    // The floor's fit is acceptable (the exact model, the truth recovered).
    let from_floor = fit_exp2(&x, &y, None, l, Some((DEFAULT_X_MIN, 0.5 * l))).unwrap();
    assert!(from_floor.status.is_ok(), "{:?}", from_floor.status);
    let protocol = Protocol {
        start: StartRule::MultipleOfXi {
            factor: 20.0, // 20 xi = 60 > L/4 = 37.5: never met
            floor: DEFAULT_X_MIN,
        },
        ..Protocol::PAPER
    };
    let out = fit_protocol_with(&x, &y, None, l, &protocol).unwrap();
    assert!(!out.start.converged);
    assert!(
        matches!(out.choice, ModelChoice::Exp1 { ref reasons, .. } if reasons.is_empty()),
        "{:?}",
        out.choice
    );
    // With a factor the data meet (3 xi = 9 < L/4), exp2 from there.
    let protocol = Protocol {
        start: StartRule::MultipleOfXi {
            factor: 3.0,
            floor: DEFAULT_X_MIN,
        },
        ..Protocol::PAPER
    };
    let out = fit_protocol_with(&x, &y, None, l, &protocol).unwrap();
    assert!(out.start.converged);
    assert_eq!(out.choice, ModelChoice::Exp2);
    assert!(out.start.start >= 9.0 - 1e-9 && out.start.start < 9.0 + 0.5 + 1e-9);
}

/// A fixed start reproduces `fit_protocol` exactly.
#[test]
fn fixed_start_protocol_is_fit_protocol() {
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let x = common::grid(L, 300);
    let mut r = common::rng(77);
    let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 1e-3, &mut r);
    let a = fit_protocol(&x, &y, None, L).unwrap();
    let b = fit_protocol_with(&x, &y, None, L, &Protocol::FIXED_START).unwrap();
    assert_eq!(a, b);
    assert_eq!(a.start.start, DEFAULT_X_MIN);
    assert!(a.exp2_shifted.is_empty() && !a.non_quadratic);
}

/// The start systematic is the largest change of the refits from
/// `0.5 start` and `1.5 start`, computed here by direct fits.
#[test]
fn start_systematic_is_the_largest_shifted_change() {
    let truth = Exp2Params {
        a: 1.0,
        xi: 4.0,
        b: 0.1,
        ell: 20.0,
    };
    let x = common::grid(L, 300);
    let mut r = common::rng(5);
    let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 2e-3, &mut r);
    let out = fit_protocol_with(&x, &y, None, L, &Protocol::PAPER).unwrap();
    assert_eq!(out.choice, ModelChoice::Exp2);
    let s = out.start.start;
    let lo = fit_exp2(&x, &y, None, L, Some((0.5 * s, 0.5 * L))).unwrap();
    let hi = fit_exp2(&x, &y, None, L, Some((1.5 * s, 0.5 * L))).unwrap();
    let c = out.exp2.params.ell;
    let want = (lo.params.ell - c).abs().max((hi.params.ell - c).abs());
    let got = start_systematic(&out.exp2, &out.exp2_shifted, |p| p.ell).unwrap();
    assert_eq!(got, want);
    assert!(got > 0.0, "noisy data move with the start");
}

/// A chi^2 that is not quadratic does not reject exp2 under the paper's
/// protocol, and only that verdict is let through.
#[test]
fn non_quadratic_alone_does_not_reject_exp2() {
    let x = common::grid(L, 300);
    let mut seen = 0;
    let only_nq = Protocol {
        start: StartRule::Fixed(DEFAULT_X_MIN),
        ..Protocol::PAPER
    };
    for s in 0..40 {
        let truth = Exp2Params {
            a: 1.0,
            xi: 3.0,
            b: 0.1,
            ell: 15.0,
        };
        let mut r = common::rng(900 + s);
        let y = common::noisy(&x, |x| exp2_model(x, &truth, L), 1e-2, &mut r);
        let fixed = fit_protocol(&x, &y, None, L).unwrap();
        let paper = fit_protocol_with(&x, &y, None, L, &only_nq).unwrap();
        let reasons = fixed.exp2.status.reasons();
        let all_nq = !reasons.is_empty()
            && reasons
                .iter()
                .all(|r| matches!(r, IllReason::NonQuadraticChi2 { .. }));
        if all_nq {
            seen += 1;
            assert_eq!(paper.choice, ModelChoice::Exp2);
            assert!(paper.non_quadratic);
        } else if reasons.is_empty() {
            assert_eq!(paper.choice, ModelChoice::Exp2);
            assert!(!paper.non_quadratic);
        } else {
            assert!(matches!(paper.choice, ModelChoice::Exp1 { .. }));
        }
        assert_eq!(fixed.exp2, paper.exp2);
    }
    assert!(
        seen > 0,
        "no case with NonQuadraticChi2 alone: the test saw nothing"
    );
}

/// A shifted fit that is ill-determined does not count for the systematic.
#[test]
fn ill_determined_shifted_fits_do_not_count() {
    let x = common::grid(L, 300);
    let two = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let y2: Vec<f64> = x.iter().map(|&x| exp2_model(x, &two, L)).collect();
    let central = fit_exp2(&x, &y2, None, L, None).unwrap();
    let good = fit_exp2(&x, &y2, None, L, Some((4.0, 0.5 * L))).unwrap();
    assert!(shifted_fit_counts(&good));
    // exp1 data (no B term): exp2 on them is ill-determined
    let one = Exp1Params {
        a: 1.0,
        xi: 6.0,
        b_bar: 0.0,
    };
    let y1: Vec<f64> = x.iter().map(|&x| exp1_model(x, &one, L)).collect();
    let ill = fit_exp2(&x, &y1, None, L, None).unwrap();
    assert!(!shifted_fit_counts(&ill));
    assert_eq!(
        start_systematic(&central, &[Some(ill.clone())], |p| p.xi),
        None
    );
    let sys = start_systematic(&central, &[Some(ill), None, Some(good.clone())], |p| p.xi);
    assert_eq!(sys, Some((good.params.xi - central.params.xi).abs()));
}

/// The start rule on a measured g(x) (N = 65536 at 1e-4, docs/data): exp2
/// from x = 2 is degenerate there, so the scan must move on, and the start it
/// returns is the first point where a direct exp2 fit is acceptable with
/// `3 xi <= start`, every earlier point failing that by direct fits.
#[test]
fn start_rule_on_a_measured_g_is_the_first_acceptable_point() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../docs/data/chain-65536/rate-1e-4/corr.csv"
    );
    let t = read_table(&std::fs::read_to_string(path).unwrap(), "g").unwrap();
    let (x, y): (Vec<f64>, Vec<f64>) =
        t.x.iter()
            .zip(&t.y)
            .filter(|(x, y)| **x > 0.0 && y.is_finite())
            .map(|(x, y)| (*x, *y))
            .unzip();
    let l = 300.5555233927277;
    let out = fit_protocol_with(&x, &y, None, l, &Protocol::PAPER).unwrap();
    assert!(out.start.converged);
    assert_eq!(out.choice, ModelChoice::Exp2);
    let ok = |r: &FitReport<Exp2Params>| shifted_fit_counts(r);
    let s = out.start.start;
    assert!(x.contains(&s), "the start is a data point");
    assert!(ok(&out.exp2) && START_XI_MULTIPLE * out.exp2.params.xi <= s);
    let from_two = fit_exp2(&x, &y, None, l, None).unwrap();
    assert!(
        !ok(&from_two),
        "exp2 from x = 2 is acceptable: the test sees no scan"
    );
    for &x0 in x.iter().filter(|&&v| v >= DEFAULT_X_MIN && v < s) {
        let f = fit_exp2(&x, &y, None, l, Some((x0, 0.5 * l))).unwrap();
        assert!(
            !(ok(&f) && START_XI_MULTIPLE * f.params.xi <= x0),
            "x = {x0} already qualifies"
        );
    }
}
