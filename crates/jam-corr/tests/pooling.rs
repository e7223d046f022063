//! Pooling: frame by frame and merged equals all at once; jackknife sets.
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator,
    WindowSpec,
};

type Frame = (Vec<DVec2>, Vec<DVec2>, LeesEdwardsBox);

fn frames() -> Vec<Frame> {
    let (n, length) = (30, 15.0);
    let mut r = common::rng(3);
    (0..5)
        .map(|f| {
            let (pos, _) = common::one_per_box(n, length, 500 + 37 * f, &mut r);
            let dv = (0..pos.len())
                .map(|_| common::normal2(&mut r) * (1.0 + f as f64))
                .collect();
            (pos, dv, LeesEdwardsBox::new(length, 0.1 * f as f64))
        })
        .collect()
}

fn close(a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(b) {
        assert!(
            (x.is_nan() && y.is_nan()) || (x - y).abs() <= tol * x.abs().max(1.0),
            "{x} vs {y}"
        );
    }
}

fn close_line(a: &LineAccumulator, b: &LineAccumulator, tol: f64) {
    assert_eq!(a.frames(), b.frames());
    assert_eq!(a.pairs(), b.pairs());
    assert_eq!(a.occupied(), b.occupied());
    let (ra, rb) = (a.result().unwrap(), b.result().unwrap());
    for (x, y) in [
        (&ra.g, &rb.g),
        (&ra.g_x, &rb.g_x),
        (&ra.g_y, &rb.g_y),
        (&ra.c_ne_se, &rb.c_ne_se),
        (&ra.c_se_ne, &rb.c_se_ne),
    ] {
        close(x, y, tol);
    }
}

fn close_window(a: &WindowAccumulator, b: &WindowAccumulator, tol: f64) {
    assert_eq!(a.frames(), b.frames());
    assert_eq!(a.windows(), b.windows());
    assert_eq!(a.particles(), b.particles());
    let (ra, rb) = (a.result().unwrap(), b.result().unwrap());
    close(&ra.c_rot, &rb.c_rot, tol);
    close(&ra.c_div, &rb.c_div, tol);
}

#[test]
fn line_pooling_and_jackknife() {
    let fr = frames();
    let mut corr = LineCorrelator::new(GridSpec::default());
    let mut together = LineAccumulator::new();
    let mut singles = Vec::new();
    for (pos, dv, bx) in &fr {
        corr.add_frame(&mut together, pos, dv, bx).unwrap();
        singles.push(corr.frame(pos, dv, bx).unwrap());
    }
    // Merging single frames in order reproduces the bits of adding them in turn.
    let mut merged = LineAccumulator::new();
    for s in &singles {
        merged.merge(s).unwrap();
    }
    assert_eq!(merged, together);
    // In another grouping, to round-off.
    let mut grouped = singles[4].clone();
    let mut rest = singles[2].clone();
    rest.merge(&singles[0]).unwrap();
    rest.merge(&singles[3]).unwrap();
    grouped.merge(&rest).unwrap();
    grouped.merge(&singles[1]).unwrap();
    close_line(&grouped, &together, 1e-12);
    // The pooled value is a ratio of pooled sums, not a mean of per-frame ratios.
    let lc = together.result().unwrap();
    for k in 0..lc.n {
        let s: f64 = singles.iter().map(|a| a.s_xx()[k]).sum();
        let m: u64 = singles.iter().map(|a| a.pairs()[k]).sum();
        assert!((lc.c_xx[k] - s / m as f64).abs() < 1e-12 * lc.c_xx[0]);
    }
    let mean_of_ratios: f64 = singles
        .iter()
        .map(|a| a.result().unwrap().g[1])
        .sum::<f64>()
        / 5.0;
    assert!((mean_of_ratios - lc.g[1]).abs() > 1e-6);
    // Jackknife: all but block b, by merging and by subtracting.
    let loo = LineAccumulator::leave_one_out(&singles).unwrap();
    assert_eq!(loo.len(), 5);
    for b in 0..5 {
        let mut direct = LineAccumulator::new();
        for (i, s) in singles.iter().enumerate() {
            if i != b {
                direct.merge(s).unwrap();
            }
        }
        close_line(&loo[b], &direct, 1e-12);
        let sub = together.minus(&singles[b]).unwrap();
        close_line(&sub, &direct, 1e-10);
    }
    assert!(LineAccumulator::leave_one_out(&[]).unwrap().is_empty());
}

#[test]
fn window_pooling_and_jackknife() {
    let fr = frames();
    let spec = WindowSpec {
        dr: 0.75,
        centres: Centres::Grid(6),
    };
    let mut corr = WindowCorrelator::new(spec).unwrap();
    let mut together = WindowAccumulator::new();
    let mut singles = Vec::new();
    for (pos, dv, bx) in &fr {
        corr.add_frame(&mut together, pos, dv, bx).unwrap();
        singles.push(corr.frame(pos, dv, bx).unwrap());
    }
    let mut merged = WindowAccumulator::new();
    for s in &singles {
        merged.merge(s).unwrap();
    }
    assert_eq!(merged, together);
    let mut grouped = singles[3].clone();
    for i in [1, 4, 0, 2] {
        grouped.merge(&singles[i]).unwrap();
    }
    close_window(&grouped, &together, 1e-12);
    let wc = together.result().unwrap();
    for k in 0..wc.r.len() {
        let s: f64 = singles.iter().map(|a| a.sum_rot()[k]).sum();
        let w: u64 = singles.iter().map(|a| a.windows()[k]).sum();
        let d2: f64 = singles.iter().map(|a| a.sum_dv2()).sum();
        let p: u64 = singles.iter().map(|a| a.particles()).sum();
        assert!((wc.c_rot[k] - s / w as f64 / (d2 / p as f64 / 2.0)).abs() < 1e-12);
    }
    let loo = WindowAccumulator::leave_one_out(&singles).unwrap();
    for b in 0..5 {
        let mut direct = WindowAccumulator::new();
        for (i, s) in singles.iter().enumerate() {
            if i != b {
                direct.merge(s).unwrap();
            }
        }
        close_window(&loo[b], &direct, 1e-12);
        close_window(&together.minus(&singles[b]).unwrap(), &direct, 1e-10);
    }
}
