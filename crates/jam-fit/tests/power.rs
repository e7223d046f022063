//! Power-law exponent and its error on 5–8 noisy points.
#![allow(clippy::unwrap_used, clippy::expect_used)]
mod common;

use jam_fit::*;

fn points(n: usize) -> Vec<f64> {
    // log-spaced, e.g. shear rates 1e-4 .. 1e-2
    (0..n)
        .map(|k| 1e-4 * 100f64.powf(k as f64 / (n - 1) as f64))
        .collect()
}

#[test]
fn exponent_coverage_with_sigmas() {
    for (a, c) in [(-0.27, 2.0), (-0.415, 0.5)] {
        for n in [5, 8] {
            for rel in [0.01, 0.05, 0.1] {
                let x = points(n);
                let seeds = 300;
                let (mut in_a, mut in_c) = (0, 0);
                for s in 0..seeds {
                    let mut r = common::rng(
                        s + 1000 * n as u64 + (rel * 1e4) as u64 + (-a * 1e3) as u64 * 7919,
                    );
                    let yt: Vec<f64> = x.iter().map(|&x: &f64| c * x.powf(a)).collect();
                    let y: Vec<f64> = yt
                        .iter()
                        .map(|y| y * (1.0 + rel * common::gauss(&mut r)))
                        .collect();
                    let sig: Vec<f64> = yt.iter().map(|y| rel * y).collect();
                    let f = fit_power(&x, &y, Some(&sig)).unwrap();
                    assert!(f.status.is_ok() && f.converged && !f.scaled_by_chi2);
                    assert_eq!(f.residual_autocorrelation_time, None); // too few points
                    assert_eq!(f.error_source, ErrorSource::Covariance);
                    in_a += usize::from(common::z(f.params.a, a, f.stderr.a) < 2.0);
                    in_c += usize::from(common::z(f.params.c, c, f.stderr.c) < 2.0);
                }
                let (ca, cc) = (in_a as f64 / seeds as f64, in_c as f64 / seeds as f64);
                println!("a={a} n={n} rel={rel}: coverage a {ca:.3}, c {cc:.3}");
                assert!((0.88..=0.99).contains(&ca), "exponent coverage {ca}");
                assert!((0.86..=0.99).contains(&cc), "prefactor coverage {cc}");
            }
        }
    }
}

#[test]
fn exponent_error_matches_analytic_formula() {
    // equal relative errors r: sigma_a = r / sqrt(sum (u - ubar)^2), u = ln x
    let x = points(6);
    let y: Vec<f64> = x.iter().map(|&x: &f64| 3.0 * x.powf(-0.415)).collect();
    let sig: Vec<f64> = y.iter().map(|y| 0.05 * y).collect();
    let f = fit_power(&x, &y, Some(&sig)).unwrap();
    let u: Vec<f64> = x.iter().map(|x| x.ln()).collect();
    let ubar = u.iter().sum::<f64>() / 6.0;
    let suu: f64 = u.iter().map(|u| (u - ubar).powi(2)).sum();
    assert!((f.stderr.a - 0.05 / suu.sqrt()).abs() < 1e-12);
    assert!((f.params.a + 0.415).abs() < 1e-12);
}

#[test]
fn without_sigmas_errors_are_scaled_student_t_coverage() {
    // with chi2/dof scaling and 6 dof, |t| < 2 has probability 0.908
    let x = points(8);
    let seeds = 400;
    let mut inside = 0;
    for s in 0..seeds {
        let mut r = common::rng(77_000 + s);
        let y: Vec<f64> = x
            .iter()
            .map(|&x: &f64| 2.0 * x.powf(-0.27) * (1.0 + 0.03 * common::gauss(&mut r)))
            .collect();
        let f = fit_power(&x, &y, None).unwrap();
        assert!(f.scaled_by_chi2);
        inside += usize::from(common::z(f.params.a, -0.27, f.stderr.a) < 2.0);
    }
    let c = inside as f64 / seeds as f64;
    println!("no sigmas, 8 points: coverage {c:.3}");
    assert!((0.86..=0.95).contains(&c), "coverage {c}");
}
