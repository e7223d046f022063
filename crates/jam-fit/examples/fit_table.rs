//! Accuracy, error-bar coverage, ill-determined fraction and speed of the fits
//! on synthetic data with known truth; prints the Markdown table of
//! `docs/fitting.md`.
//!
//! Run with `cargo run --release -p jam-fit --example fit_table`.
#![allow(missing_docs, clippy::unwrap_used, clippy::expect_used)]

use jam_fit::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;

const L: f64 = 150.0;
const SEEDS: u64 = 200;

fn gauss(r: &mut impl Rng) -> f64 {
    let u1: f64 = r.random::<f64>().max(1e-300);
    let u2: f64 = r.random();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

struct Row {
    rel_err: Vec<Vec<f64>>,
    inside: usize,
    total: usize,
    ill: usize,
    seconds: f64,
}

impl Row {
    fn new(p: usize) -> Self {
        Row {
            rel_err: vec![Vec::new(); p],
            inside: 0,
            total: 0,
            ill: 0,
            seconds: 0.0,
        }
    }
    fn add(&mut self, ok: bool, p: &[f64], se: &[f64], t: &[f64]) {
        for k in 0..t.len() {
            self.rel_err[k].push(((p[k] - t[k]) / t[k]).abs());
        }
        if ok {
            for k in 0..t.len() {
                self.total += 1;
                self.inside += usize::from(((p[k] - t[k]) / se[k]).abs() < 2.0);
            }
        } else {
            self.ill += 1;
        }
    }
    fn print(&mut self, model: &str, names: &[&str], noise: f64) {
        let med: Vec<String> = self
            .rel_err
            .iter_mut()
            .zip(names)
            .map(|(v, n)| {
                v.sort_by(f64::total_cmp);
                format!("{n} {:.1e}", v[v.len() / 2])
            })
            .collect();
        let cov = if self.total > 0 {
            format!("{:.3}", self.inside as f64 / self.total as f64)
        } else {
            "–".into()
        };
        println!(
            "| {model} | {noise:.0e} | {} | {cov} | {:.2} | {:.0} |",
            med.join(", "),
            self.ill as f64 / SEEDS as f64,
            1e6 * self.seconds / SEEDS as f64
        );
    }
}

fn main() {
    let n = 1200;
    let h = L / n as f64;
    let x: Vec<f64> = (1..n).map(|k| k as f64 * h).collect();
    let noises = [1e-4, 1e-3, 1e-2, 2e-2];
    println!(
        "| model (truth) | noise | median relative error | coverage (2σ) | ill-determined | µs per fit |"
    );
    println!("|---|---|---|---|---|---|");
    let exp2_cases = [
        (
            "exp2 (xi 3, ell 15, b/a 0.3)",
            Exp2Params {
                a: 1.0,
                xi: 3.0,
                b: 0.3,
                ell: 15.0,
            },
        ),
        (
            "exp2 (xi 5, ell 40, b/a 0.1)",
            Exp2Params {
                a: 1.0,
                xi: 5.0,
                b: 0.1,
                ell: 40.0,
            },
        ),
        (
            "exp2 (xi 12, ell 30, b/a 0.1)",
            Exp2Params {
                a: 1.0,
                xi: 12.0,
                b: 0.1,
                ell: 30.0,
            },
        ),
    ];
    for (name, truth) in exp2_cases {
        for &noise in &noises {
            let mut row = Row::new(4);
            for s in 0..SEEDS {
                let mut r = Xoshiro256PlusPlus::seed_from_u64(s);
                let y: Vec<f64> = x
                    .iter()
                    .map(|&x| exp2_model(x, &truth, L) + noise * gauss(&mut r))
                    .collect();
                let sig = vec![noise; x.len()];
                let t0 = Instant::now();
                let f = fit_exp2(&x, &y, Some(&sig), L, None).unwrap();
                row.seconds += t0.elapsed().as_secs_f64();
                row.add(
                    f.status.is_ok(),
                    &f.params.to_vec(),
                    &f.stderr.to_vec(),
                    &truth.to_vec(),
                );
            }
            row.print(name, Exp2Params::NAMES, noise);
        }
    }
    let truth = Exp1Params {
        a: 1.0,
        xi: 3.0,
        b_bar: 0.01,
    };
    for &noise in &noises {
        let mut row = Row::new(3);
        for s in 0..SEEDS {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(s);
            let y: Vec<f64> = x
                .iter()
                .map(|&x| exp1_model(x, &truth, L) + noise * gauss(&mut r))
                .collect();
            let sig = vec![noise; x.len()];
            let t0 = Instant::now();
            let f = fit_exp1(&x, &y, Some(&sig), L, Some((2.0, L / 4.0))).unwrap();
            row.seconds += t0.elapsed().as_secs_f64();
            row.add(
                f.status.is_ok(),
                &f.params.to_vec(),
                &f.stderr.to_vec(),
                &truth.to_vec(),
            );
        }
        row.print(
            "exp1 (xi 3, b_bar 0.01) on [2, L/4]",
            Exp1Params::NAMES,
            noise,
        );
    }
    let (c, a) = (2.0, -0.415);
    let xp: Vec<f64> = (0..8).map(|k| 1e-4 * 100f64.powf(k as f64 / 7.0)).collect();
    for &noise in &noises {
        let mut row = Row::new(2);
        for s in 0..SEEDS {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(s);
            let yt: Vec<f64> = xp.iter().map(|&x: &f64| c * x.powf(a)).collect();
            let y: Vec<f64> = yt
                .iter()
                .map(|y| y * (1.0 + noise * gauss(&mut r)))
                .collect();
            let sig: Vec<f64> = yt.iter().map(|y| noise * y).collect();
            let t0 = Instant::now();
            let f = fit_power(&xp, &y, Some(&sig)).unwrap();
            row.seconds += t0.elapsed().as_secs_f64();
            row.add(
                f.status.is_ok(),
                &f.params.to_vec(),
                &f.stderr.to_vec(),
                &[c, a],
            );
        }
        row.print(
            "power (a -0.415, 8 points, relative noise)",
            PowerParams::NAMES,
            noise,
        );
    }
    // correlated noise, no sigmas: inflated versus uninflated errors
    let truth = Exp2Params {
        a: 1.0,
        xi: 3.0,
        b: 0.3,
        ell: 15.0,
    };
    let phi = (-1.0f64 / 5.0).exp();
    println!();
    println!(
        "| AR(1) noise, corr. length 5 points, no sigmas | noise | median tau | ill-determined | coverage inflated | coverage uninflated |"
    );
    println!("|---|---|---|---|---|---|");
    for &noise in &noises {
        let (mut inf_in, mut raw_in, mut tot, mut ill) = (0, 0, 0, 0);
        let mut taus = Vec::new();
        for s in 0..SEEDS {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(s);
            let innov = noise * (1.0 - phi * phi).sqrt();
            let mut e = noise * gauss(&mut r);
            let y: Vec<f64> = x
                .iter()
                .map(|&x| {
                    let v = exp2_model(x, &truth, L) + e;
                    e = phi * e + innov * gauss(&mut r);
                    v
                })
                .collect();
            let f = fit_exp2(&x, &y, None, L, None).unwrap();
            taus.push(f.residual_autocorrelation_time.unwrap_or(f64::NAN));
            let factor = match f.error_source {
                ErrorSource::CovarianceInflated { factor } => factor,
                _ => 1.0,
            };
            if !f.status.is_ok() {
                ill += 1;
                continue;
            }
            for ((p, se), t) in f
                .params
                .to_vec()
                .iter()
                .zip(f.stderr.to_vec())
                .zip(truth.to_vec())
            {
                tot += 1;
                inf_in += usize::from(((p - t) / se).abs() < 2.0);
                raw_in += usize::from(((p - t) / (se / factor)).abs() < 2.0);
            }
        }
        taus.sort_by(f64::total_cmp);
        println!(
            "| exp2 (xi 3, ell 15, b/a 0.3) | {noise:.0e} | {:.2} | {:.2} | {:.3} | {:.3} |",
            taus[taus.len() / 2],
            ill as f64 / SEEDS as f64,
            inf_in as f64 / tot as f64,
            raw_in as f64 / tot as f64
        );
    }
    // the protocol on b = 0 data (exp1 truth): which model is used
    let truth = Exp1Params {
        a: 1.0,
        xi: 3.0,
        b_bar: 0.0,
    };
    println!();
    println!("| protocol on b = 0 data | noise | exp1 chosen | exp1 ok | ms per protocol |");
    println!("|---|---|---|---|---|");
    for &noise in &noises {
        let (mut chosen, mut ok, mut secs) = (0, 0, 0.0);
        for s in 0..SEEDS {
            let mut r = Xoshiro256PlusPlus::seed_from_u64(s);
            let y: Vec<f64> = x
                .iter()
                .map(|&x| exp1_model(x, &truth, L) + noise * gauss(&mut r))
                .collect();
            let sig = vec![noise; x.len()];
            let t0 = Instant::now();
            let out = fit_protocol(&x, &y, Some(&sig), L).unwrap();
            secs += t0.elapsed().as_secs_f64();
            if let Some(e1) = &out.exp1 {
                chosen += 1;
                ok += usize::from(e1.status.is_ok());
            }
        }
        println!(
            "| exp1 truth (xi 3) | {noise:.0e} | {:.2} | {:.2} | {:.2} |",
            chosen as f64 / SEEDS as f64,
            ok as f64 / SEEDS as f64,
            1e3 * secs / SEEDS as f64
        );
    }
}
