//! Numerical stress: the edges of the model each give documented behaviour
//! (a correct run or a clear error), never a NaN in an output.
#![allow(clippy::unwrap_used)]

use glam::DVec2;
use jam::core::{
    Bidisperse, BruteForce, ForceField, Harmonic, LeesEdwardsBox, Request, VerletList,
};
use jam::integrate::{
    Frame, Heun, NoObserver, ObserverError, RunError, ShearDriver, ShearParams, stepper_by_name,
};

fn driver(
    n: usize,
    phi: f64,
    ratio: f64,
    rate: f64,
    dt: f64,
    strain0: f64,
    integrator: &str,
) -> Result<ShearDriver, RunError> {
    let (p, bx) = Bidisperse::new(n, phi).ratio(ratio).seed(11).build()?;
    let bx = LeesEdwardsBox::new(bx.length, strain0);
    ShearDriver::new(
        p,
        bx,
        ShearParams::new(rate).dt(dt),
        Box::new(VerletList::new(Harmonic::default(), 0.3)?),
        stepper_by_name(integrator).unwrap(),
    )
}

/// Shear `steps` steps, checking every `every` steps that the fast forces
/// equal the brute force and everything is finite.
fn run_checked(d: &mut ShearDriver, steps: u64, every: u64) -> Result<(), RunError> {
    let mut reference = BruteForce::new(Harmonic::default());
    let mut check = |f: &Frame<'_>| -> Result<(), ObserverError> {
        let mut g = vec![DVec2::ZERO; f.particles.len()];
        let s = reference.compute(f.particles, f.positions, &f.bx, Request::ALL, &mut g)?;
        let diff = f
            .forces
            .iter()
            .zip(&g)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(diff < 1e-11, "strain {}: force mismatch {diff}", f.strain);
        assert!(s.energy.is_finite() && f.positions.iter().all(|p| p.is_finite()));
        Ok(())
    };
    d.run_steps(steps, every, &mut check).map(|_| ())
}

#[test]
fn densities_far_above_and_below_jamming() {
    for phi in [0.3, 0.95, 1.0] {
        let mut d = driver(400, phi, 1.4, 1e-3, 0.2, 0.0, "heun").unwrap();
        run_checked(&mut d, 600, 100).unwrap_or_else(|e| panic!("phi {phi}: {e}"));
    }
}

#[test]
fn rates_zero_negative_and_large() {
    for rate in [0.0, -1e-3, 1e-1] {
        let mut d = driver(300, 0.8433, 1.4, rate, 0.2, 0.0, "heun").unwrap();
        run_checked(&mut d, 500, 50).unwrap_or_else(|e| panic!("rate {rate}: {e}"));
        let expect = rate * 0.2 * 500.0;
        assert!((d.strain() - expect).abs() < 1e-12);
    }
}

#[test]
fn tiny_odd_and_unusual_systems() {
    // N = 2 and 3 need a dilute box (L >= 2 d_max); odd N has one more small disk.
    for (n, phi) in [(2usize, 0.05), (3, 0.2), (7, 0.5), (101, 0.85)] {
        let mut d = driver(n, phi, 1.4, 1e-2, 0.2, 0.0, "heun").unwrap();
        run_checked(&mut d, 300, 30).unwrap_or_else(|e| panic!("N {n}: {e}"));
    }
    assert!(driver(2, 0.8433, 1.4, 1e-3, 0.2, 0.0, "heun").is_err());
    for ratio in [1.0, 3.0] {
        let mut d = driver(300, 0.85, ratio, 1e-3, 0.2, 0.0, "euler").unwrap();
        run_checked(&mut d, 400, 50).unwrap_or_else(|e| panic!("ratio {ratio}: {e}"));
    }
}

#[test]
fn strains_past_ten_thousand_keep_exact_offsets() {
    let mut d = driver(300, 0.8433, 1.4, 1e-2, 0.2, 1e4 + 0.3, "heun").unwrap();
    run_checked(&mut d, 1000, 25).unwrap();
    let want = 1e4 + 0.3 + 1e-2 * 0.2 * 1000.0;
    assert!((d.strain() - want).abs() < 1e-11);
}

#[test]
fn dt_beyond_stability_is_caught_for_each_integrator() {
    // At phi = 0.9 the stiffest modes make dt ~ 0.5 unstable for both schemes.
    for integrator in ["euler", "heun"] {
        for dt in [0.8, 1.5, 4.0] {
            let mut d = driver(400, 0.9, 1.4, 1e-3, dt, 0.0, integrator).unwrap();
            let err = d.run_steps(5000, 0, &mut NoObserver).unwrap_err();
            assert!(
                matches!(err, RunError::Unstable { .. }),
                "{integrator} dt {dt}: {err}"
            );
            assert!(err.to_string().contains("smaller dt"));
            assert!(d.particles.pos.iter().all(|p| p.is_finite()));
        }
    }
    // And the paper's dt = 0.2 is stable with Heun.
    let mut d = driver(400, 0.9, 1.4, 1e-3, 0.2, 0.0, "heun").unwrap();
    d.run_steps(2000, 0, &mut NoObserver).unwrap();
    let _ = Heun::new();
}

/// Long-run soundness: N = 1024 through five strain units (five wraps of the
/// Lees–Edwards offset, dozens of rebuilds) with the fast neighbour path,
/// compared with the brute force every 250 steps, so that a stale list can
/// never go unnoticed.
#[test]
fn fast_path_equals_brute_force_over_many_strain_units() {
    let mut d = driver(1024, 0.8433, 1.4, 1e-2, 0.2, 0.0, "heun").unwrap();
    run_checked(&mut d, 2500, 250).unwrap();
    assert!(d.strain() >= 5.0 - 1e-12);
    assert!(d.rebuilds() > 50, "{} rebuilds", d.rebuilds());
}
