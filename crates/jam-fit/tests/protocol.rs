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
