//! Speed against error: Euler and Heun at several dt against a Heun
//! dt = 0.0125 reference, at phi = 0.8433, N = 4096 (docs/accuracy.md).
//!
//!     cargo run --release --example accuracy -- RATE STRAIN [TRANSIENT] [N] [OUT.csv]
//!
//! Every run starts from the same sheared state (random start, relaxed, then
//! sheared with Heun dt = 0.2 to strain 0.5 at 1e-2 and `TRANSIENT` strain at
//! `RATE`), discards `TRANSIENT` strain again at its own dt, then samples
//! `p`, `sigma`, `E` every 0.01 strain over `STRAIN`. Errors of the means are
//! from 10 blocks. The short-time deviation is the RMS minimum-image distance
//! between the run's and the reference's particles after 0.012 strain from the
//! common state. Rows are appended to `OUT.csv` (default docs/accuracy.csv).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Write;
use std::time::Instant;

use jam::core::{Bidisperse, Harmonic, LeesEdwardsBox, Particles, Request, VerletList};
use jam::integrate::{
    Frame, NoObserver, Observer, ObserverError, ShearDriver, ShearParams, stepper_by_name,
};

const PHI: f64 = 0.8433;
const SKIN: f64 = 0.3;
const SAMPLE_STRAIN: f64 = 0.01;
/// Horizon of the short-time deviation (a whole number of steps at every dt).
const SHORT_STRAIN: f64 = 0.012;

fn driver(p: Particles, bx: LeesEdwardsBox, rate: f64, dt: f64, integ: &str) -> ShearDriver {
    ShearDriver::new(
        p,
        bx,
        ShearParams::new(rate).dt(dt),
        Box::new(VerletList::new(Harmonic::default(), SKIN).unwrap()),
        stepper_by_name(integ).unwrap(),
    )
    .unwrap()
}

struct Samples(Vec<[f64; 3]>);

impl Observer for Samples {
    fn request(&self) -> Request {
        Request {
            virial: true,
            energy: true,
            ..Request::FORCES
        }
    }
    fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let area = f.bx.area();
        let w = f.sums.virial;
        let p = 0.5 * (w[0][0] + w[1][1]) / area;
        let sigma = -w[0][1] / area;
        self.0
            .push([p, sigma, f.sums.energy / f.particles.len() as f64]);
        Ok(())
    }
}

/// Mean and the error of the mean from 10 contiguous blocks.
fn mean_err(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let nb = 10.min(xs.len());
    if nb < 2 {
        return (mean, f64::NAN);
    }
    let per = xs.len() / nb;
    let blocks: Vec<f64> = (0..nb)
        .map(|b| xs[b * per..(b + 1) * per].iter().sum::<f64>() / per as f64)
        .collect();
    let bm = blocks.iter().sum::<f64>() / nb as f64;
    let var = blocks.iter().map(|x| (x - bm).powi(2)).sum::<f64>() / (nb as f64 - 1.0);
    (mean, (var / nb as f64).sqrt())
}

fn rms_deviation(a: &Particles, b: &Particles, bx: &LeesEdwardsBox) -> f64 {
    let s: f64 = a
        .pos
        .iter()
        .zip(&b.pos)
        .map(|(p, q)| bx.minimum_image(*p - *q).length_squared())
        .sum();
    (s / a.len() as f64).sqrt()
}

struct Row {
    integ: String,
    dt: f64,
    ok: bool,
    wall_per_strain: f64,
    stats: [(f64, f64); 3],
    short: Particles,
}

fn run(
    start: &(Particles, LeesEdwardsBox),
    rate: f64,
    strain: f64,
    transient: f64,
    integ: &str,
    dt: f64,
) -> Row {
    let (p, bx) = start.clone();
    // Short-time trajectory from the common state.
    let mut d = driver(p.clone(), bx, rate, dt, integ);
    let short_ok = d
        .run_to_strain(bx.strain + SHORT_STRAIN, 0, &mut NoObserver)
        .is_ok();
    let short = d.snapshot();
    let mut d = driver(p, bx, rate, dt, integ);
    let every = ((SAMPLE_STRAIN / (rate * dt)).round() as u64).max(1);
    let mut samples = Samples(Vec::new());
    let t = Instant::now();
    let ok = short_ok
        && d.run_to_strain(bx.strain + transient, 0, &mut NoObserver)
            .is_ok()
        && d.run_to_strain(bx.strain + transient + strain, every, &mut samples)
            .is_ok();
    let wall = t.elapsed().as_secs_f64() / (transient + strain);
    let col = |k: usize| mean_err(&samples.0.iter().map(|s| s[k]).collect::<Vec<_>>());
    Row {
        integ: integ.into(),
        dt,
        ok,
        wall_per_strain: wall,
        stats: if ok {
            [col(0), col(1), col(2)]
        } else {
            [(f64::NAN, f64::NAN); 3]
        },
        short,
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rate: f64 = args.first().map_or(1e-3, |s| s.parse().unwrap());
    let strain: f64 = args.get(1).map_or(2.0, |s| s.parse().unwrap());
    let transient: f64 = args.get(2).map_or(0.3, |s| s.parse().unwrap());
    let n: usize = args.get(3).map_or(4096, |s| s.parse().unwrap());
    let out = args
        .get(4)
        .cloned()
        .unwrap_or_else(|| "docs/accuracy.csv".into());
    let dts: Vec<f64> = std::env::var("DTS")
        .map(|s| s.split(',').map(|x| x.parse().unwrap()).collect())
        .unwrap_or_else(|_| vec![0.025, 0.05, 0.1, 0.2, 0.3, 0.4]);

    // The common sheared state.
    let (p, bx) = Bidisperse::new(n, PHI).seed(1).build().unwrap();
    let mut d = driver(p, bx, 1e-2, 0.02, "heun");
    d.run_steps(200, 0, &mut NoObserver).unwrap();
    let bx = d.current_box();
    let mut d = driver(d.particles, bx, 1e-2, 0.2, "heun");
    d.run_to_strain(0.5, 0, &mut NoObserver).unwrap();
    d.set_shear_rate(rate).unwrap();
    d.run_to_strain(0.5 + transient, 0, &mut NoObserver)
        .unwrap();
    let start = (d.particles.clone(), d.current_box());

    let reference = run(&start, rate, strain, transient, "heun", 0.0125);
    let new_file = !std::path::Path::new(&out).exists();
    let mut f = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&out)
        .unwrap();
    if new_file {
        writeln!(
            f,
            "rate,n,integrator,dt,stable,strain,wall_s_per_strain,p,p_err,sigma,sigma_err,E,E_err,dp,dsigma,dE,short_rms_dev"
        )
        .unwrap();
    }
    let mut rows = vec![reference];
    for integ in ["euler", "heun"] {
        for &dt in &dts {
            let r = run(&start, rate, strain, transient, integ, dt);
            eprintln!(
                "{integ} dt={dt} ok={} wall/strain={:.1}s",
                r.ok, r.wall_per_strain
            );
            rows.push(r);
        }
    }
    let ref_stats = rows[0].stats;
    let ref_short = rows[0].short.clone();
    for r in &rows {
        let dev = rms_deviation(&r.short, &ref_short, &start.1);
        writeln!(
            f,
            "{rate:e},{n},{},{},{},{strain},{:.3},{:.6e},{:.2e},{:.6e},{:.2e},{:.6e},{:.2e},{:.2e},{:.2e},{:.2e},{:.2e}",
            r.integ,
            r.dt,
            r.ok,
            r.wall_per_strain,
            r.stats[0].0,
            r.stats[0].1,
            r.stats[1].0,
            r.stats[1].1,
            r.stats[2].0,
            r.stats[2].1,
            r.stats[0].0 - ref_stats[0].0,
            r.stats[1].0 - ref_stats[1].0,
            r.stats[2].0 - ref_stats[2].0,
            dev
        )
        .unwrap();
    }
}
