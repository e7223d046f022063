//! Uncorrelated random dv: g(x > 0) vanishes and C_rot = C_div = 1, within
//! their statistical errors.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator,
    WindowSpec,
};
use rand::Rng;

#[test]
fn line_correlations_of_uncorrelated_dv_vanish() {
    // 128 x 128 boxes of side 0.5, 60% occupied, unit normal dv, 4 frames.
    let (n, length) = (128, 64.0);
    let bx = LeesEdwardsBox::new(length, 0.61);
    let mut corr = LineCorrelator::new(GridSpec::default());
    let mut acc = LineAccumulator::new();
    let mut r = common::rng(5);
    for _ in 0..4 {
        let (pos, _) = common::one_per_box(n, length, (0.6 * (n * n) as f64) as usize, &mut r);
        let dv: Vec<DVec2> = (0..pos.len()).map(|_| common::normal2(&mut r)).collect();
        corr.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
    }
    let lc = acc.result().unwrap();
    assert_eq!(lc.n, n);
    assert_eq!(lc.g_x[0], 1.0);
    assert_eq!(lc.g_y[0], 1.0);
    assert!((lc.mean_dv2 - 2.0).abs() < 5.0 * (4.0 / lc.occupied as f64).sqrt() * 2.0);
    let mut worst: f64 = 0.0;
    for k in 1..n {
        // The M(k) products dv_a(i) dv_b(i+k) are pairwise uncorrelated with
        // variance 1 each; at k = n/2 each pair is counted twice.
        let m = lc.pairs[k] as f64;
        assert!(m > 20000.0, "pairs {m}");
        let double = if 2 * k == n { 2.0 } else { 1.0 };
        let sigma_c = (double / m).sqrt(); // of C_xx(k), C_yy(k), C_ne,se(k)
        let half = lc.mean_dv2 / 2.0;
        let checks = [
            (lc.g_x[k], sigma_c / lc.c_xx[0]),
            (lc.g_y[k], sigma_c / lc.c_yy[0]),
            (lc.g[k], 2f64.sqrt() * sigma_c / half),
            (lc.c_ne_se[k], sigma_c / half),
            (lc.c_se_ne[k], sigma_c / half),
        ];
        for (value, sigma) in checks {
            assert!(
                value.abs() < 5.0 * sigma,
                "k = {k}: {value} vs sigma {sigma}"
            );
            worst = worst.max(value.abs() / sigma);
        }
    }
    // The bound is not vacuous: the largest deviation is of order a few sigma.
    assert!(worst > 1.5 && worst < 5.0, "worst deviation {worst} sigma");
}

#[test]
fn window_correlations_of_uncorrelated_dv_are_one() {
    let length = 40.0;
    let n_part = 1600;
    let bx = LeesEdwardsBox::new(length, 0.83);
    let spec = WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(16),
    };
    let mut corr = WindowCorrelator::new(spec).unwrap();
    let mut pooled = WindowAccumulator::new();
    let mut per_frame = Vec::new();
    let mut r = common::rng(9);
    let frames = 24;
    for _ in 0..frames {
        let pos: Vec<DVec2> = (0..n_part)
            .map(|_| DVec2::new(r.random::<f64>() * length, r.random::<f64>() * length))
            .collect();
        let dv: Vec<DVec2> = (0..n_part).map(|_| common::normal2(&mut r)).collect();
        let f = corr.frame(&pos, &dv, &bx).unwrap();
        pooled.merge(&f).unwrap();
        per_frame.push(f.result().unwrap());
    }
    let wc = pooled.result().unwrap();
    assert_eq!(wc.r.len(), 20);
    let mut worst: f64 = 0.0;
    for k in 1..wc.r.len() {
        for (value, series) in [
            (
                wc.c_rot[k],
                per_frame.iter().map(|f| f.c_rot[k]).collect::<Vec<_>>(),
            ),
            (
                wc.c_div[k],
                per_frame.iter().map(|f| f.c_div[k]).collect::<Vec<_>>(),
            ),
        ] {
            // Error of the mean from the frame-to-frame scatter.
            let mean = series.iter().sum::<f64>() / frames as f64;
            let var = series.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (frames - 1) as f64;
            let sigma = (var / frames as f64).sqrt();
            assert!(sigma > 0.0 && sigma < 0.2, "sigma {sigma}");
            assert!(
                (value - 1.0).abs() < 5.0 * sigma,
                "r = {}: {value} vs 1 +- {sigma}",
                wc.r[k]
            );
            worst = worst.max((value - 1.0).abs() / sigma);
        }
    }
    assert!(worst > 1.0, "worst deviation {worst} sigma");
}
