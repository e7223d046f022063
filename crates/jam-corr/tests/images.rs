//! One physical configuration through different periodic images and strain
//! representations gives the same correlations.
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{
    Centres, GridSpec, LineCorrelations, WindowCorrelations, WindowSpec, line_correlations,
    window_correlations,
};
use rand::Rng;

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn same_line(a: &LineCorrelations, b: &LineCorrelations) {
    assert_eq!(a.n, b.n);
    assert_eq!(a.pairs, b.pairs);
    for (x, y) in [
        (&a.g_x, &b.g_x),
        (&a.g_y, &b.g_y),
        (&a.g, &b.g),
        (&a.c_ne_se, &b.c_ne_se),
        (&a.c_se_ne, &b.c_se_ne),
        (&a.c_xx, &b.c_xx),
    ] {
        assert_eq!(bits(x), bits(y), "line correlations differ in their bits");
    }
    assert_eq!(a.mean_dv2.to_bits(), b.mean_dv2.to_bits());
}

fn close_windows(a: &WindowCorrelations, b: &WindowCorrelations) {
    assert_eq!(a.windows, b.windows);
    for (x, y) in a
        .c_rot
        .iter()
        .zip(&b.c_rot)
        .chain(a.c_div.iter().zip(&b.c_div))
    {
        assert!((x - y).abs() <= 1e-12 * x.abs().max(1.0), "{x} vs {y}");
    }
}

#[test]
fn images_and_strain_representations_agree() {
    let (n, length) = (40, 20.0);
    let mut r = common::rng(77);
    let (pos, _) = common::one_per_box(n, length, 900, &mut r);
    let dv: Vec<DVec2> = (0..pos.len()).map(|_| common::normal2(&mut r)).collect();
    let base = LeesEdwardsBox::new(length, 0.3);
    let (a, b) = base.lattice_vectors();
    // Every particle moved by its own lattice vector n_a a + n_b b.
    let shifted: Vec<DVec2> = pos
        .iter()
        .map(|&p| {
            let na = r.random_range(-3i32..=3) as f64;
            let nb = r.random_range(-3i32..=3) as f64;
            p + na * a + nb * b
        })
        .collect();
    let wspec = WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(8),
    };
    let line_ref = line_correlations(&pos, &dv, &base, GridSpec::default()).unwrap();
    let win_ref = window_correlations(&pos, &dv, &base, wspec.clone()).unwrap();
    assert_eq!(line_ref.n, n);
    for strain in [0.3, 1.3, -0.7, 5.3] {
        let bx = LeesEdwardsBox::new(length, strain);
        for p in [&pos, &shifted] {
            let lc = line_correlations(p, &dv, &bx, GridSpec::default()).unwrap();
            same_line(&line_ref, &lc);
            let wc = window_correlations(p, &dv, &bx, wspec.clone()).unwrap();
            close_windows(&win_ref, &wc);
        }
    }
    // The line correlations depend on the boxes only, not on the particle order.
    let mut order: Vec<usize> = (0..pos.len()).collect();
    for i in (1..order.len()).rev() {
        order.swap(i, r.random_range(0..=i));
    }
    let pos_p: Vec<DVec2> = order.iter().map(|&i| shifted[i]).collect();
    let dv_p: Vec<DVec2> = order.iter().map(|&i| dv[i]).collect();
    let lc = line_correlations(&pos_p, &dv_p, &base, GridSpec::default()).unwrap();
    same_line(&line_ref, &lc);
    let wc = window_correlations(&pos_p, &dv_p, &base, wspec.clone()).unwrap();
    close_windows(&win_ref, &wc);
    // A different offset is a different configuration: the test can fail.
    let other = LeesEdwardsBox::new(length, 0.55);
    let wc = window_correlations(&shifted, &dv, &other, wspec).unwrap();
    assert!(
        wc.c_rot
            .iter()
            .zip(&win_ref.c_rot)
            .any(|(x, y)| (x - y).abs() > 1e-6)
    );
}
