//! Smooth synthetic fields: a divergence-free one has C_div << C_rot, a
//! curl-free one C_rot << C_div, beyond the field's length scale.
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{Centres, WindowAccumulator, WindowCorrelations, WindowCorrelator, WindowSpec};
use rand::Rng;

/// A random smooth scalar field of the longest box modes,
/// `f = sum_q a_q cos(q.r) + b_q sin(q.r)` with `q = 2 pi (1, 0)/L, 2 pi (0, 1)/L`;
/// returns its gradient at `p`.
struct Field {
    modes: Vec<(DVec2, f64, f64)>,
}

impl Field {
    fn random(length: f64, rng: &mut rand_xoshiro::Xoshiro256PlusPlus) -> Self {
        let q = std::f64::consts::TAU / length;
        let modes = [DVec2::new(q, 0.0), DVec2::new(0.0, q)]
            .into_iter()
            .map(|k| (k, common::normal(rng), common::normal(rng)))
            .collect();
        Self { modes }
    }

    fn grad(&self, p: DVec2) -> DVec2 {
        self.modes
            .iter()
            .map(|&(q, a, b)| {
                let phase = q.dot(p);
                q * (-a * phase.sin() + b * phase.cos())
            })
            .sum()
    }
}

fn correlate(curl_free: bool) -> WindowCorrelations {
    let length = 48.0;
    let n_part = 2304;
    let bx = LeesEdwardsBox::new(length, 0.0);
    let spec = WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(12),
    };
    let mut corr = WindowCorrelator::new(spec).unwrap();
    let mut acc = WindowAccumulator::new();
    let mut r = common::rng(if curl_free { 21 } else { 22 });
    for _ in 0..6 {
        let field = Field::random(length, &mut r);
        let pos: Vec<DVec2> = (0..n_part)
            .map(|_| DVec2::new(r.random::<f64>() * length, r.random::<f64>() * length))
            .collect();
        let dv: Vec<DVec2> = pos
            .iter()
            .map(|&p| {
                let g = field.grad(p);
                // grad(phi) is curl-free; curl(psi z) = (d_y psi, -d_x psi) is divergence-free.
                if curl_free { g } else { DVec2::new(g.y, -g.x) }
            })
            .collect();
        corr.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
    }
    acc.result().unwrap()
}

#[test]
fn divergence_free_field_rotates() {
    let wc = correlate(false);
    for k in 5..wc.r.len() {
        assert!(
            wc.c_rot[k] > 5.0 * wc.c_div[k],
            "r = {}: C_rot {} vs C_div {}",
            wc.r[k],
            wc.c_rot[k],
            wc.c_div[k]
        );
    }
}

#[test]
fn curl_free_field_diverges() {
    let wc = correlate(true);
    for k in 5..wc.r.len() {
        assert!(
            wc.c_div[k] > 5.0 * wc.c_rot[k],
            "r = {}: C_rot {} vs C_div {}",
            wc.r[k],
            wc.c_rot[k],
            wc.c_div[k]
        );
    }
}
