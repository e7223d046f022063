//! Shared helpers for jam-core's tests (included with `mod common;`).
#![allow(dead_code)]

use glam::DVec2;
use jam_core::{Bidisperse, LeesEdwardsBox, Particles};

/// A random packing with its box at `strain`.
pub fn packing(n: usize, phi: f64, seed: u64, strain: f64) -> (Particles, LeesEdwardsBox) {
    try_packing(n, phi, seed, strain).unwrap()
}

/// As [`packing`], or `None` when the box would be too small (`L < 2 d_max`).
pub fn try_packing(
    n: usize,
    phi: f64,
    seed: u64,
    strain: f64,
) -> Option<(Particles, LeesEdwardsBox)> {
    let (p, bx) = Bidisperse::new(n, phi).seed(seed).build().ok()?;
    Some((p, LeesEdwardsBox::new(bx.length, strain)))
}

/// Strains that exercise the Lees–Edwards bookkeeping.
pub const EDGE_STRAINS: [f64; 7] = [0.0, 0.5, 1.0 - 1e-15, 0.999_999_999, 1e3 + 1e-9, -0.3, 0.25];

/// Total force.
pub fn net(forces: &[DVec2]) -> DVec2 {
    forces.iter().sum()
}

/// Largest componentwise difference.
pub fn max_diff(a: &[DVec2], b: &[DVec2]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (*x - *y).abs().max_element())
        .fold(0.0, f64::max)
}
