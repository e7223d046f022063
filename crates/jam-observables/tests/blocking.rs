//! Blocking error bars: hand-computed levels, calibration against AR(1) series
//! with known autocorrelation time (error size, coverage, autocorrelation
//! time), white noise, too-short series, scale invariance and bad input.
#![allow(clippy::unwrap_used)]

use jam_observables::blocking::{
    BlockingEstimate, MIN_PLATEAU_BLOCKS, MIN_SAMPLES, StatsError, block_average,
};
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;

/// Standard normal by Box–Muller.
fn gauss(rng: &mut Xoshiro256PlusPlus) -> f64 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Stationary AR(1): x_t = a x_{t-1} + unit-variance Gaussian noise, started
/// from the stationary distribution N(0, 1/(1 - a^2)).
fn ar1(a: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let mut x = gauss(&mut rng) / (1.0 - a * a).sqrt();
    (0..n)
        .map(|_| {
            let v = x;
            x = a * x + gauss(&mut rng);
            v
        })
        .collect()
}

/// Asymptotic standard error of the mean of n AR(1) samples:
/// sqrt(sigma^2 / n * (1 + a) / (1 - a)), sigma^2 = 1 / (1 - a^2).
fn ar1_error(a: f64, n: usize) -> f64 {
    (1.0 / (1.0 - a * a) / n as f64 * (1.0 + a) / (1.0 - a)).sqrt()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    let m = v.len() / 2;
    if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    }
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

#[test]
fn hand_computed_levels() {
    let est = block_average(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0]).unwrap();
    assert_eq!(est.mean, 4.5);
    assert_eq!(est.n_samples, 8);
    let sizes: Vec<_> = est
        .levels
        .iter()
        .map(|l| (l.block_size, l.n_blocks))
        .collect();
    assert_eq!(sizes, vec![(1, 8), (2, 4), (4, 2)]);
    // Level 0: sample variance 6, error sqrt(6/8).
    // Level 1: means 1.5 3.5 5.5 7.5, variance 20/3, error sqrt(5/3).
    // Level 2: means 2.5 6.5, variance 8, error 2.
    let expect = [(6.0_f64 / 8.0).sqrt(), (5.0_f64 / 3.0).sqrt(), 2.0];
    for (l, e) in est.levels.iter().zip(expect) {
        approx::assert_relative_eq!(l.std_error, e, max_relative = 1e-14);
        let u = e / (2.0 * (l.n_blocks as f64 - 1.0)).sqrt();
        approx::assert_relative_eq!(l.std_error_uncertainty, u, max_relative = 1e-14);
    }
    approx::assert_relative_eq!(est.naive_std_error, expect[0], max_relative = 1e-14);
    // Too short for a plateau: the largest level with >= 4 blocks is level 1.
    assert!(!est.plateau);
    assert_eq!(est.chosen_level, 1);
    approx::assert_relative_eq!(est.std_error, expect[1], max_relative = 1e-14);
    approx::assert_relative_eq!(est.tau_int, 0.5 * (5.0 / 3.0) / 0.75, max_relative = 1e-12);
    approx::assert_relative_eq!(est.independent_blocks, 8.0 / (2.0 * est.tau_int));
    let warning = est.warning().unwrap();
    assert!(warning.contains("lower bound"), "{warning}");
}

#[test]
fn odd_length_drops_trailing_sample_per_level() {
    let est = block_average(&ar1(0.3, 1001, 7)).unwrap();
    let mut n = 1001;
    for (k, l) in est.levels.iter().enumerate() {
        assert_eq!(l.block_size, 1 << k);
        assert_eq!(l.n_blocks, n);
        n /= 2;
    }
    assert_eq!(est.levels.last().unwrap().n_blocks, 3); // 1001 >> 8 = 3, 1001 >> 9 = 1
}

struct Calibration {
    rms_ratio: f64,
    median_ratio: f64,
    coverage: f64,
    spread: f64,
    median_tau: f64,
    plateau_fraction: f64,
}

fn calibrate(a: f64, n: usize, seeds: u64) -> Calibration {
    let exact = ar1_error(a, n);
    let mut ratios = Vec::new();
    let mut pulls = Vec::new();
    let mut taus = Vec::new();
    let mut plateaus = 0;
    for seed in 0..seeds {
        let est = block_average(&ar1(a, n, 1000 * seed + 17)).unwrap();
        ratios.push(est.std_error / exact);
        pulls.push(est.mean / est.std_error); // the true mean is 0
        taus.push(est.tau_int);
        plateaus += usize::from(est.plateau);
        approx::assert_relative_eq!(
            est.independent_blocks,
            n as f64 / (2.0 * est.tau_int),
            max_relative = 1e-12
        );
    }
    let coverage = pulls.iter().filter(|p| p.abs() < 1.0).count() as f64 / pulls.len() as f64;
    Calibration {
        rms_ratio: rms(&ratios),
        median_ratio: median(ratios),
        coverage,
        spread: rms(&pulls),
        median_tau: median(taus),
        plateau_fraction: plateaus as f64 / seeds as f64,
    }
}

#[test]
fn ar1_error_bars_are_calibrated() {
    let n = 1 << 15;
    for a in [0.5, 0.9, 0.98] {
        let c = calibrate(a, n, 200);
        let tau_exact = (1.0 + a) / (2.0 * (1.0 - a));
        let report = format!(
            "a = {a}: rms ratio {:.3}, median ratio {:.3}, coverage {:.3}, pull spread {:.3}, \
             median tau {:.2} (exact {tau_exact:.2}), plateau fraction {:.3}",
            c.rms_ratio, c.median_ratio, c.coverage, c.spread, c.median_tau, c.plateau_fraction
        );
        println!("{report}");
        assert!((c.rms_ratio - 1.0).abs() < 0.2, "{report}");
        assert!((c.median_ratio - 1.0).abs() < 0.2, "{report}");
        assert!((0.55..=0.80).contains(&c.coverage), "{report}");
        assert!((0.8..=1.25).contains(&c.spread), "{report}");
        assert!((c.median_tau / tau_exact - 1.0).abs() < 0.3, "{report}");
        assert_eq!(c.plateau_fraction, 1.0, "{report}");
    }
}

#[test]
fn white_noise_gives_naive_error() {
    let n = 1 << 14;
    let mut ratios = Vec::new();
    for seed in 0..50 {
        let est = block_average(&ar1(0.0, n, seed)).unwrap();
        assert!(est.plateau);
        assert!(est.warning().is_none());
        ratios.push(est.std_error / est.naive_std_error);
        // The naive error is s / sqrt(n) with s close to 1.
        approx::assert_relative_eq!(est.naive_std_error, ar1_error(0.0, n), max_relative = 0.03);
    }
    let within = ratios.iter().filter(|r| (*r - 1.0).abs() < 0.05).count();
    assert!(within >= 45, "only {within}/50 within 5%: {ratios:?}");
    let m = median(ratios);
    assert!((m - 1.0).abs() < 0.02, "median ratio {m}");
}

#[test]
fn too_short_correlated_series_has_no_plateau() {
    let (a, n) = (0.99, 200);
    let mut ratios = Vec::new();
    for seed in 0..100 {
        let est = block_average(&ar1(a, n, seed)).unwrap();
        assert!(!est.plateau, "seed {seed}: {est:?}");
        let warning = est.warning().unwrap();
        assert!(warning.contains("no plateau"), "{warning}");
        assert!(est.levels[est.chosen_level].n_blocks >= 4);
        ratios.push(est.std_error / ar1_error(a, n));
    }
    // A lower bound indeed: far below the true error.
    assert!(median(ratios) < 0.5);
}

#[test]
fn anticorrelated_series_beats_naive_error() {
    // Alternating +/-1: every pair of samples averages to exactly 0, so the
    // mean is known far better than independent samples would allow.
    let series: Vec<f64> = (0..64)
        .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
        .collect();
    let est = block_average(&series).unwrap();
    assert_eq!(est.mean, 0.0);
    assert!(est.naive_std_error > 0.1);
    assert!(est.plateau);
    assert_eq!(est.std_error, 0.0);
    assert_eq!(est.tau_int, 0.0);
    assert!(est.levels[est.chosen_level].n_blocks >= MIN_PLATEAU_BLOCKS);
}

#[test]
fn shift_and_scale_invariance() {
    let x = ar1(0.9, 1 << 12, 3);
    let base = block_average(&x).unwrap();

    let shifted: Vec<f64> = x.iter().map(|v| v + 1.0e6).collect();
    let s = block_average(&shifted).unwrap();
    approx::assert_relative_eq!(s.mean, base.mean + 1.0e6, max_relative = 1e-15);
    approx::assert_relative_eq!(s.std_error, base.std_error, max_relative = 1e-6);
    assert_eq!(s.chosen_level, base.chosen_level);

    // Values whose squares would underflow or overflow.
    for scale in [1.0e-200, 1.0e200] {
        let scaled: Vec<f64> = x.iter().map(|v| v * scale).collect();
        let s = block_average(&scaled).unwrap();
        approx::assert_relative_eq!(s.std_error / scale, base.std_error, max_relative = 1e-12);
        approx::assert_relative_eq!(s.tau_int, base.tau_int, max_relative = 1e-12);
        assert_eq!(s.chosen_level, base.chosen_level);
    }
}

#[test]
fn constant_series_has_zero_error() {
    let est: BlockingEstimate = block_average(&[0.25; 100]).unwrap();
    assert_eq!(est.mean, 0.25);
    assert_eq!(est.std_error, 0.0);
    assert_eq!(est.naive_std_error, 0.0);
    assert_eq!(est.tau_int, 0.5);
    assert!(est.plateau);
    assert!(est.warning().is_none());
    assert!(est.levels.iter().all(|l| l.std_error == 0.0));
    assert_eq!(est.levels.len(), 6); // 100, 50, 25, 12, 6, 3 blocks
    let m = est.measurement();
    assert_eq!((m.value, m.error), (0.25, 0.0));
}

#[test]
fn bad_input_is_an_error() {
    assert_eq!(block_average(&[]), Err(StatsError::EmptySeries));
    assert_eq!(
        block_average(&[1.0, 2.0, 3.0]),
        Err(StatsError::TooFewSamples {
            n: 3,
            min: MIN_SAMPLES
        })
    );
    assert!(block_average(&[1.0, 2.0, 3.0, 4.0]).is_ok());

    let mut x = vec![1.0; 20];
    x[5] = f64::NAN;
    x[9] = f64::INFINITY;
    match block_average(&x) {
        Err(StatsError::NonFiniteSample { index, value }) => {
            assert_eq!(index, 5);
            assert!(value.is_nan());
        }
        other => panic!("expected NonFiniteSample, got {other:?}"),
    }
    x[5] = 1.0;
    let err = block_average(&x).unwrap_err();
    assert_eq!(
        err,
        StatsError::NonFiniteSample {
            index: 9,
            value: f64::INFINITY
        }
    );
    assert!(err.to_string().contains("sample 9"), "{err}");
    // A non-finite sample is reported even in a too-short series.
    assert!(matches!(
        block_average(&[f64::NEG_INFINITY]),
        Err(StatsError::NonFiniteSample { index: 0, .. })
    ));
}
