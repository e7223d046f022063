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
        check(&fit_exp2(&x, &y, sig, l, None));
        check(&fit_exp1(&x, &y, sig, l, None));
        if let Ok(o) = fit_protocol(&x, &y, sig, l) {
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
        check(&fit_power(&x, &ys, None));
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
        check(&fit_exp2(&x, &y, None, l, None));
        check(&fit_exp1(&x, &y, None, l, None));
        let o = fit_protocol(&x, &y, None, l);
        if let Ok(o) = o {
            check(&Ok(o.exp2));
        }
    }
}
