//! Shared helpers for the integration tests: synthetic data with known truth.
#![allow(dead_code, clippy::unwrap_used, clippy::expect_used)]

use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Deterministic generator for a test case.
pub fn rng(seed: u64) -> Xoshiro256PlusPlus {
    Xoshiro256PlusPlus::seed_from_u64(seed)
}

/// Standard normal deviate (Box–Muller).
pub fn gauss(r: &mut impl Rng) -> f64 {
    let u1: f64 = r.random::<f64>().max(1e-300);
    let u2: f64 = r.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// x = k h, h = L/n, k = 1..n-1 (the grid of a measured g(x)).
pub fn grid(l: f64, n: usize) -> Vec<f64> {
    let h = l / n as f64;
    (1..n).map(|k| k as f64 * h).collect()
}

/// `f(x_i) + sigma * N(0,1)`, independent.
pub fn noisy(x: &[f64], f: impl Fn(f64) -> f64, sigma: f64, r: &mut impl Rng) -> Vec<f64> {
    x.iter().map(|&x| f(x) + sigma * gauss(r)).collect()
}

/// AR(1) noise with coefficient `phi` and marginal standard deviation `sigma`.
pub fn ar1(n: usize, phi: f64, sigma: f64, r: &mut impl Rng) -> Vec<f64> {
    let innov = sigma * (1.0 - phi * phi).sqrt();
    let mut e = sigma * gauss(r);
    (0..n)
        .map(|_| {
            let v = e;
            e = phi * e + innov * gauss(r);
            v
        })
        .collect()
}

/// |estimate - truth| / stderr.
pub fn z(est: f64, truth: f64, se: f64) -> f64 {
    ((est - truth) / se).abs()
}
