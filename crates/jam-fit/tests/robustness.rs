//! Arbitrary finite input never panics and never gives NaN parameters.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use jam_fit::*;
use proptest::prelude::*;

fn check<P: FitParams>(r: &Result<FitReport<P>, FitError>) {
    if let Ok(f) = r {
        assert!(f.params.to_vec().iter().all(|v| v.is_finite()), "{f:?}");
        assert!(f.stderr.to_vec().iter().all(|v| !v.is_nan()), "{f:?}");
        assert!(!f.chi2_per_dof.is_nan());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn exp_fits_on_arbitrary_data(
        ys in proptest::collection::vec(-1.0e3f64..1.0e3, 60),
        scale in -6i32..3,
        l in 20.0f64..200.0,
        with_sigma in any::<bool>(),
    ) {
        let n = ys.len();
        let x: Vec<f64> = (1..=n).map(|k| k as f64 * l / (2 * n) as f64).collect();
        let y: Vec<f64> = ys.iter().map(|v| v * 10f64.powi(scale)).collect();
        let s = vec![10f64.powi(scale); n];
        let sig = with_sigma.then_some(s.as_slice());
        // The input is valid (finite, x increasing, sigmas positive, at
        // least 49 points in the default range (2, L/2)): every fit must
        // return a report, whatever the data look like; only its verdict
        // may say that the data do not determine the model.
        let e2 = fit_exp2(&x, &y, sig, l, None);
        prop_assert!(e2.is_ok(), "{:?}", e2.err());
        check(&e2);
        let e1 = fit_exp1(&x, &y, sig, l, None);
        prop_assert!(e1.is_ok(), "{:?}", e1.err());
        check(&e1);
        // The protocol's exp1 fall-back fits a range cut at the minimum of
        // g, which on arbitrary data may hold fewer than exp1's 4 points or
        // end below x = 2: those errors, and no other, are allowed.
        let o = fit_protocol(&x, &y, sig, l);
        prop_assert!(
            matches!(
                o,
                Ok(_)
                    | Err(FitError::TooFewPoints { model: "exp1", .. })
                    | Err(FitError::InvalidRange { .. })
            ),
            "{:?}",
            o.err()
        );
        if let Ok(o) = o {
            check(&Ok(o.exp2));
            if let Some(e1) = o.exp1 {
                check(&Ok(e1));
            }
        }
    }

    #[test]
    fn power_fit_on_arbitrary_positive_data(
        ys in proptest::collection::vec(1e-6f64..1e6, 3..12),
    ) {
        let x: Vec<f64> = (1..=ys.len()).map(|k| k as f64).collect();
        let r = fit_power(&x, &ys, None);
        prop_assert!(r.is_ok(), "{:?}", r.err());
        check(&r);
    }
}

#[test]
fn degenerate_inputs() {
    let l = 100.0;
    let x: Vec<f64> = (1..200).map(|k| k as f64 * 0.25).collect();
    for y in [
        vec![0.0; x.len()],
        vec![1.0; x.len()],
        x.iter().map(|v| -v).collect(),
    ] {
        // None of these has a decay length: zero, a constant and a ramp
        // must each get a report whose verdict is not Ok.
        let e2 = fit_exp2(&x, &y, None, l, None);
        check(&e2);
        let e2 = e2.unwrap();
        assert!(
            !e2.status.is_ok(),
            "exp2 on {:?}..: {:?}",
            &y[..3],
            e2.status
        );
        let o = fit_protocol(&x, &y, None, l).unwrap();
        check(&Ok(o.exp2.clone()));
        assert!(!o.exp2.status.is_ok());
    }
    // exp1 on zero: nothing decays, the Jacobian is singular. On the
    // constant 1 the decay term is not supported by the data (before the
    // significance test, exp1 reported Ok there with a = 1.7e-8 +- 9.4e-8).
    // (The ramp is not asserted: a e^{-x/xi} - b_bar with a large xi is a
    // ramp to first order.)
    let one = vec![1.0; x.len()];
    let e1 = fit_exp1(&x, &one, None, l, None).unwrap();
    assert!(
        e1.status
            .reasons()
            .iter()
            .any(|r| matches!(r, IllReason::TermNotSignificant { param: "a", .. })),
        "{:?}",
        e1.status
    );
    let zero = vec![0.0; x.len()];
    let e1 = fit_exp1(&x, &zero, None, l, None).unwrap();
    assert!(
        e1.status.reasons().contains(&IllReason::SingularJacobian),
        "{:?}",
        e1.status
    );
}
