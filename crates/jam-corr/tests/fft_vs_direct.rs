//! The FFT line correlations against a plain O(n^3) sum over the grid.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{GridSpec, LineAccumulator, LineCorrelator};
use proptest::prelude::*;
use rand::Rng;

/// Direct sums over an n x n grid: S_xx, S_yy, S_xy, S_ne,se, S_se,ne and M.
#[derive(Default)]
struct Direct {
    s_xx: Vec<f64>,
    s_yy: Vec<f64>,
    s_xy: Vec<f64>,
    s_nese: Vec<f64>,
    s_sene: Vec<f64>,
    m: Vec<u64>,
    occupied: u64,
    sum_dv2: f64,
}

impl Direct {
    fn new(n: usize) -> Self {
        Self {
            s_xx: vec![0.0; n],
            s_yy: vec![0.0; n],
            s_xy: vec![0.0; n],
            s_nese: vec![0.0; n],
            s_sene: vec![0.0; n],
            m: vec![0; n],
            occupied: 0,
            sum_dv2: 0.0,
        }
    }

    /// Add one frame given each particle's box and dv.
    fn add(&mut self, n: usize, cells: &[(usize, usize)], dv: &[DVec2]) {
        let mut occ = vec![vec![false; n]; n];
        let mut vx = vec![vec![0.0; n]; n];
        let mut vy = vec![vec![0.0; n]; n];
        for (&(ix, iy), v) in cells.iter().zip(dv) {
            assert!(!occ[iy][ix]);
            occ[iy][ix] = true;
            vx[iy][ix] = v.x;
            vy[iy][ix] = v.y;
            self.occupied += 1;
            self.sum_dv2 += v.x * v.x + v.y * v.y;
        }
        let r2 = std::f64::consts::FRAC_1_SQRT_2;
        for j in 0..n {
            for k in 0..n {
                for i in 0..n {
                    let i2 = (i + k) % n;
                    if occ[j][i] && occ[j][i2] {
                        let (x1, y1, x2, y2) = (vx[j][i], vy[j][i], vx[j][i2], vy[j][i2]);
                        self.m[k] += 1;
                        self.s_xx[k] += x1 * x2;
                        self.s_yy[k] += y1 * y2;
                        self.s_xy[k] += x1 * y2;
                        let (ne1, se1) = ((x1 + y1) * r2, (x1 - y1) * r2);
                        let (ne2, se2) = ((x2 + y2) * r2, (x2 - y2) * r2);
                        self.s_nese[k] += ne1 * se2;
                        self.s_sene[k] += se1 * ne2;
                    }
                }
            }
        }
    }
}

fn close(a: f64, b: f64, scale: f64, what: &str, k: usize) {
    assert!(
        (a - b).abs() <= 1e-12 * scale.max(1.0),
        "{what}[{k}]: fft {a} vs direct {b} (scale {scale})"
    );
}

/// Compare an accumulator and its result with the direct sums.
fn compare(acc: &LineAccumulator, d: &Direct, n: usize) {
    assert_eq!(acc.pairs(), &d.m[..], "pair counts");
    assert_eq!(acc.occupied(), d.occupied);
    close(acc.sum_dv2(), d.sum_dv2, d.sum_dv2, "sum_dv2", 0);
    let scale = d.sum_dv2;
    for k in 0..n {
        close(acc.s_xx()[k], d.s_xx[k], scale, "s_xx", k);
        close(acc.s_yy()[k], d.s_yy[k], scale, "s_yy", k);
        close(acc.s_xy()[k], d.s_xy[k], scale, "s_xy", k);
    }
    if d.occupied == 0 || d.sum_dv2 == 0.0 {
        assert!(acc.result().is_err());
        return;
    }
    let lc = acc.result().unwrap();
    let half = d.sum_dv2 / d.occupied as f64 / 2.0;
    let cxx0 = d.s_xx[0] / d.m[0] as f64;
    let cyy0 = d.s_yy[0] / d.m[0] as f64;
    for k in 0..n {
        assert!((lc.x[k] - k as f64 * lc.h).abs() < 1e-15 * n as f64);
        if d.m[k] == 0 {
            assert!(lc.g[k].is_nan() && lc.g_x[k].is_nan() && lc.c_ne_se[k].is_nan());
            continue;
        }
        let m = d.m[k] as f64;
        let (cxx, cyy) = (d.s_xx[k] / m, d.s_yy[k] / m);
        // Normalised quantities are O(1) (or O(1/C(0)) for g_x, g_y).
        let s = 1.0 / cxx0.abs().min(cyy0.abs()).min(half);
        close(lc.c_xx[k], cxx, scale, "c_xx", k);
        close(lc.c_yy[k], cyy, scale, "c_yy", k);
        close(lc.g_x[k], cxx / cxx0, s * scale, "g_x", k);
        close(lc.g_y[k], cyy / cyy0, s * scale, "g_y", k);
        close(lc.g[k], (cxx - cyy) / half, s * scale, "g", k);
        close(
            lc.c_ne_se[k],
            d.s_nese[k] / m / half,
            s * scale,
            "c_ne_se",
            k,
        );
        close(
            lc.c_se_ne[k],
            d.s_sene[k] / m / half,
            s * scale,
            "c_se_ne",
            k,
        );
        // The diagonal pair sums to g identically.
        close(
            lc.c_ne_se[k] + lc.c_se_ne[k],
            lc.g[k],
            s * scale,
            "ne_se + se_ne - g",
            k,
        );
    }
}

/// A frame on an n x n grid of side `length`, with some rows left empty.
fn frame(
    n: usize,
    length: f64,
    fill: f64,
    empty_rows: &[usize],
    seed: u64,
) -> (Vec<DVec2>, Vec<(usize, usize)>, Vec<DVec2>) {
    let mut r = common::rng(seed);
    let count = (fill * (n * n) as f64) as usize;
    let (pos, cells) = common::one_per_box(n, length, count, &mut r);
    let (pos, cells): (Vec<_>, Vec<_>) = pos
        .into_iter()
        .zip(cells)
        .filter(|(_, c)| !empty_rows.contains(&c.1))
        .unzip();
    let dv = (0..pos.len())
        .map(|_| common::normal2(&mut r) * (1.0 + r.random::<f64>()))
        .collect();
    (pos, cells, dv)
}

#[test]
fn fft_equals_direct_on_random_grids() {
    let cases: &[(usize, f64, f64, &[usize])] = &[
        (1, 0.4, 1.0, &[]),
        (2, 1.0, 0.75, &[]),
        (3, 1.3, 0.6, &[1]),
        (5, 2.5, 0.5, &[0, 3]),
        (8, 3.7, 0.4, &[2, 3, 7]),
        (13, 6.2, 0.7, &[12]),
        (16, 8.0, 0.3, &[0, 5, 6]),
        (31, 15.0, 0.5, &[4, 30]),
        (64, 30.5, 0.45, &[1, 2, 3, 40]),
    ];
    for (c, &(n, length, fill, empty)) in cases.iter().enumerate() {
        let strain = 0.17 * c as f64 - 0.4;
        let bx = LeesEdwardsBox::new(length, strain);
        let mut corr = LineCorrelator::new(GridSpec::with_n(n));
        let mut acc = LineAccumulator::new();
        let mut direct = Direct::new(n);
        // Pool three frames, each compared as it is added.
        for f in 0..3 {
            let (pos, cells, dv) = frame(n, length, fill, empty, 100 * c as u64 + f);
            for &(_, iy) in &cells {
                assert!(!empty.contains(&iy));
            }
            corr.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
            direct.add(n, &cells, &dv);
            compare(&acc, &direct, n);
        }
        assert_eq!(acc.frames(), 3);
        assert_eq!(acc.n(), Some(n));
    }
}

#[test]
fn default_grid_matches_direct() {
    // h_max = 0.5 picks n = ceil(L / 0.5); the test places particles on that grid.
    let length = 9.7;
    let n = (length / 0.5_f64).ceil() as usize;
    let (pos, cells, dv) = frame(n, length, 0.6, &[3], 11);
    let mut corr = LineCorrelator::new(GridSpec::default());
    let acc = corr
        .frame(&pos, &dv, &LeesEdwardsBox::new(length, 0.8))
        .unwrap();
    assert_eq!(acc.n(), Some(20));
    let mut direct = Direct::new(n);
    direct.add(n, &cells, &dv);
    compare(&acc, &direct, n);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]
    #[test]
    fn fft_equals_direct_proptest(
        n in 1usize..24,
        fill in 0.05f64..1.0,
        length in 0.5f64..40.0,
        strain in -3.0f64..3.0,
        seed in 0u64..1000,
        empty_row in 0usize..24,
    ) {
        let (pos, cells, dv) = frame(n, length, fill, &[empty_row], seed);
        let mut corr = LineCorrelator::new(GridSpec::with_n(n));
        let acc = corr.frame(&pos, &dv, &LeesEdwardsBox::new(length, strain)).unwrap();
        let mut direct = Direct::new(n);
        direct.add(n, &cells, &dv);
        compare(&acc, &direct, n);
    }
}
