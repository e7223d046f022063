//! The window sums against a plain loop over all particles with
//! `LeesEdwardsBox::minimum_image`, written independently here.
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{Centres, WindowSpec, window_correlations};
use rand::Rng;

/// (C_rot, C_div, windows) per annulus by the definitions of docs/analysis.md ("Window correlations"), directly.
fn reference(
    pos: &[DVec2],
    dv: &[DVec2],
    bx: &LeesEdwardsBox,
    dr: f64,
    centres: &[DVec2],
) -> (Vec<f64>, Vec<f64>, Vec<u64>) {
    let k_max = (bx.length / 2.0 / dr).floor() as usize;
    let mut rot = vec![0.0; k_max];
    let mut div = vec![0.0; k_max];
    let mut win = vec![0u64; k_max];
    for &c in centres {
        let mut omega = vec![0.0; k_max];
        let mut d = vec![0.0; k_max];
        let mut n = vec![0u64; k_max];
        for (p, v) in pos.iter().zip(dv) {
            let s = bx.minimum_image(*p - c);
            let rho = s.length();
            if rho == 0.0 {
                continue;
            }
            let k = (rho / dr).floor() as usize;
            if k >= k_max {
                continue;
            }
            let nh = s / rho;
            let th = DVec2::new(-nh.y, nh.x);
            omega[k] += th.dot(*v);
            d[k] += nh.dot(*v);
            n[k] += 1;
        }
        for k in 0..k_max {
            if n[k] > 0 {
                rot[k] += omega[k] * omega[k] / n[k] as f64;
                div[k] += d[k] * d[k] / n[k] as f64;
                win[k] += 1;
            }
        }
    }
    let half = dv.iter().map(|v| v.length_squared()).sum::<f64>() / dv.len() as f64 / 2.0;
    for k in 0..k_max {
        rot[k] /= win[k] as f64 * half;
        div[k] /= win[k] as f64 * half;
    }
    (rot, div, win)
}

#[test]
fn windows_match_a_plain_minimum_image_loop() {
    let mut r = common::rng(31);
    // (L, strain, dr, N): K dr = L/2 exactly in the first two, so the cells
    // along |dx| = L/2 and |dy| = L/2 (the per-particle fallback) matter.
    for &(length, strain, dr, n) in &[
        (20.0, 0.37, 1.0, 400),
        (24.0, -2.81, 0.5, 700),
        (17.3, 0.999, 1.3, 300),
        (9.0, 0.0, 1.0, 90),
        (33.0, 4.5, 2.0, 1000),
    ] {
        let bx = LeesEdwardsBox::new(length, strain);
        // Unwrapped positions: the correlator wraps them.
        let pos: Vec<DVec2> = (0..n)
            .map(|_| {
                DVec2::new(
                    (r.random::<f64>() * 3.0 - 1.0) * length,
                    (r.random::<f64>() * 3.0 - 1.0) * length,
                )
            })
            .collect();
        let dv: Vec<DVec2> = (0..n).map(|_| common::normal2(&mut r)).collect();
        let mut list: Vec<DVec2> = (0..40)
            .map(|_| DVec2::new(r.random::<f64>() * length, r.random::<f64>() * length))
            .collect();
        // Centres on the box edges and corners, and on a particle.
        list.extend([
            DVec2::ZERO,
            DVec2::new(length * 0.5, 0.0),
            DVec2::new(0.0, length * 0.999_999),
            bx.wrap(pos[0]),
        ]);
        for spec in [
            WindowSpec {
                dr,
                centres: Centres::List(list.clone()),
            },
            WindowSpec {
                dr,
                centres: Centres::Grid(5),
            },
            // More than one chunk of 4096 centres.
            WindowSpec {
                dr,
                centres: Centres::Grid(if n < 500 { 70 } else { 3 }),
            },
        ] {
            let centres: Vec<DVec2> = match &spec.centres {
                Centres::List(l) => l.clone(),
                Centres::Grid(m) => (0..m * m)
                    .map(|c| {
                        let step = length / *m as f64;
                        DVec2::new(((c % m) as f64 + 0.5) * step, ((c / m) as f64 + 0.5) * step)
                    })
                    .collect(),
            };
            let wrapped: Vec<DVec2> = pos.iter().map(|&p| bx.wrap(p)).collect();
            let (rot, div, win) = reference(&wrapped, &dv, &bx, dr, &centres);
            let wc = window_correlations(&pos, &dv, &bx, spec).unwrap();
            assert_eq!(wc.windows, win, "L = {length}");
            for k in 0..win.len() {
                for (a, b) in [(wc.c_rot[k], rot[k]), (wc.c_div[k], div[k])] {
                    assert!(
                        (a.is_nan() && b.is_nan()) || (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                        "L = {length}, k = {k}: {a} vs {b}"
                    );
                }
            }
        }
    }
}
