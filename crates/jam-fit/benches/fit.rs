//! Timing of fit_exp2 and fit_protocol on 600 and 1200 points.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use jam_fit::{Exp2Params, exp2_model, fit_exp2, fit_protocol};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

fn gauss(r: &mut impl Rng) -> f64 {
    let u1: f64 = r.random::<f64>().max(1e-300);
    let u2: f64 = r.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// `n_half` points on (0, L/2]: the grid x = k L / (2 n_half).
fn data(n_half: usize, truth: &Exp2Params, noise: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let l = 150.0;
    let h = l / (2 * n_half) as f64;
    let mut r = Xoshiro256PlusPlus::seed_from_u64(1);
    let x: Vec<f64> = (1..=n_half).map(|k| k as f64 * h).collect();
    let y = x
        .iter()
        .map(|&x| exp2_model(x, truth, l) + noise * gauss(&mut r))
        .collect();
    (x, y, vec![noise; n_half])
}

fn bench(c: &mut Criterion) {
    let l = 150.0;
    let clean = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let no_b = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.0,
        ell: 15.0,
    };
    let mut g = c.benchmark_group("fit");
    for n in [600, 1200] {
        let (x, y, s) = data(n, &clean, 1e-3);
        g.bench_with_input(BenchmarkId::new("fit_exp2", n), &n, |b, _| {
            b.iter(|| fit_exp2(&x, &y, Some(&s), l, None).unwrap())
        });
        g.bench_with_input(BenchmarkId::new("fit_protocol_exp2", n), &n, |b, _| {
            b.iter(|| fit_protocol(&x, &y, None, l).unwrap())
        });
        let (x, y, s) = data(n, &no_b, 1e-3);
        g.bench_with_input(BenchmarkId::new("fit_protocol_fallback", n), &n, |b, _| {
            b.iter(|| fit_protocol(&x, &y, Some(&s), l).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
