//! Shared helpers of the jam-corr tests and benches: seeded random numbers
//! and configurations with at most one particle centre per grid box.
#![allow(dead_code, clippy::unwrap_used, missing_docs)]

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// A standard normal deviate (Box–Muller).
pub fn normal(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// A vector of two independent standard normals.
pub fn normal2(rng: &mut Xoshiro256PlusPlus) -> DVec2 {
    DVec2::new(normal(rng), normal(rng))
}

/// One particle in each of `count` distinct boxes of an `n x n` grid of side
/// `length`, chosen at random, placed uniformly in the middle 90% of its box
/// (so rounding never moves it to a neighbour). Returns the positions and the
/// `(ix, iy)` of each particle's box.
pub fn one_per_box(
    n: usize,
    length: f64,
    count: usize,
    rng: &mut Xoshiro256PlusPlus,
) -> (Vec<DVec2>, Vec<(usize, usize)>) {
    assert!(count <= n * n);
    let h = length / n as f64;
    let mut boxes: Vec<u32> = (0..(n * n) as u32).collect();
    // Partial Fisher–Yates: the first `count` entries are a random subset.
    for i in 0..count {
        let j = rng.random_range(i..boxes.len());
        boxes.swap(i, j);
    }
    let mut pos = Vec::with_capacity(count);
    let mut cells = Vec::with_capacity(count);
    for &b in &boxes[..count] {
        let (ix, iy) = (b as usize % n, b as usize / n);
        let x = (ix as f64 + 0.05 + 0.9 * rng.random::<f64>()) * h;
        let y = (iy as f64 + 0.05 + 0.9 * rng.random::<f64>()) * h;
        pos.push(DVec2::new(x, y));
        cells.push((ix, iy));
    }
    (pos, cells)
}

/// Box side of `n` bidisperse disks (diameters 1 and 1.4, half each) at
/// packing fraction `phi`: `L = sqrt(pi * 1.48 * N / (4 phi))`.
pub fn box_side(n: usize, phi: f64) -> f64 {
    (std::f64::consts::PI * 1.48 * n as f64 / (4.0 * phi)).sqrt()
}

/// A bench-like frame: `n` particles at `phi = 0.8433`, one per box of the
/// default `h_max = 0.5` grid, with normal random `dv`.
pub fn jammed_like(n: usize, seed: u64) -> (Vec<DVec2>, Vec<DVec2>, f64) {
    let length = box_side(n, 0.8433);
    let grid = (length / 0.5).ceil() as usize;
    let mut r = rng(seed);
    let (pos, _) = one_per_box(grid, length, n, &mut r);
    let dv = (0..n).map(|_| normal2(&mut r)).collect();
    (pos, dv, length)
}
