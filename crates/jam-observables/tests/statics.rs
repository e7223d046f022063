//! Statics against finite differences of the energy and a brute-force count.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use glam::DVec2;
use jam_core::{
    Bidisperse, BruteForce, ForceField, Harmonic, LeesEdwardsBox, PairLaw, Particles, StepHint,
    VerletList,
};
use jam_observables::{STATICS_REQUEST, Statics};

fn energy(p: &Particles, bx: &LeesEdwardsBox) -> f64 {
    let mut f = vec![DVec2::ZERO; p.len()];
    BruteForce::new(Harmonic::default())
        .compute(p, &p.pos, bx, STATICS_REQUEST, &mut f)
        .unwrap()
        .energy
}

fn statics(p: &Particles, bx: &LeesEdwardsBox) -> Statics {
    let mut q = p.clone();
    let mut field = VerletList::new(Harmonic::default(), 0.3).unwrap();
    field.prepare(&mut q, bx, StepHint::default()).unwrap();
    let mut f = vec![DVec2::ZERO; q.len()];
    let pos = q.pos.clone();
    let sums = field
        .compute(&q, &pos, bx, STATICS_REQUEST, &mut f)
        .unwrap();
    Statics::from_sums(&sums, q.len(), bx.area()).unwrap()
}

/// Configurations jammed and unjammed, with strains that put the affine
/// shear across the Lees–Edwards boundary (strain just below an integer).
fn configurations() -> Vec<(Particles, LeesEdwardsBox)> {
    let mut out = Vec::new();
    for (seed, phi, strain) in [
        (1, 0.75, 0.999_999),
        (2, 0.8433, 0.3),
        (3, 0.9, 1.999_999_5),
        (4, 1.0, -0.4),
    ] {
        let (p, bx) = Bidisperse::new(150, phi).seed(seed).build().unwrap();
        out.push((p, LeesEdwardsBox::new(bx.length, strain)));
    }
    out
}

#[test]
fn shear_stress_is_the_strain_derivative_of_the_energy() {
    for (p, bx) in configurations() {
        let s = statics(&p, &bx);
        let h = 1e-7;
        let sheared = |eps: f64| {
            let mut q = p.clone();
            for r in &mut q.pos {
                r.x += eps * r.y;
            }
            energy(&q, &LeesEdwardsBox::new(bx.length, bx.strain + eps))
        };
        let du = (sheared(h) - sheared(-h)) / (2.0 * h);
        let sigma_fd = du / bx.area();
        assert!(
            (s.shear_stress - sigma_fd).abs() < 1e-6 * s.pressure.abs().max(1e-6),
            "sigma {} vs FD {}",
            s.shear_stress,
            sigma_fd
        );
    }
}

#[test]
fn pressure_is_minus_the_area_derivative_of_the_energy() {
    for (p, bx) in configurations() {
        let s = statics(&p, &bx);
        let h = 1e-7;
        let scaled = |lambda: f64| {
            let mut q = p.clone();
            for r in &mut q.pos {
                *r *= lambda;
            }
            let l = bx.length * lambda;
            (energy(&q, &LeesEdwardsBox::new(l, bx.strain)), l * l)
        };
        let ((u1, a1), (u0, a0)) = (scaled(1.0 + h), scaled(1.0 - h));
        let p_fd = -(u1 - u0) / (a1 - a0);
        assert!(
            (s.pressure - p_fd).abs() < 1e-6 * s.pressure.abs().max(1e-6),
            "p {} vs FD {}",
            s.pressure,
            p_fd
        );
        if p_fd.abs() > 1e-9 {
            assert!(s.pressure > 0.0);
        }
    }
}

#[test]
fn contacts_and_pressure_tensor_match_a_brute_force_count() {
    let law = Harmonic::default();
    let mut mixed = 0;
    for (p, bx) in configurations() {
        let s = statics(&p, &bx);
        let (mut nc, mut w, mut u) = (0u64, [[0.0f64; 2]; 2], 0.0);
        let mut pairs = Vec::new();
        for i in 0..p.len() {
            for j in (i + 1)..p.len() {
                let d = bx.minimum_image(p.pos[i] - p.pos[j]);
                let dij = 0.5 * (p.diameter[i] + p.diameter[j]);
                let r = d.length();
                if r < dij {
                    nc += 1;
                    pairs.push((i, j));
                    let f = d / r * law.force(r, dij);
                    let (dv, fv) = ([d.x, d.y], [f.x, f.y]);
                    for a in 0..2 {
                        for b in 0..2 {
                            w[a][b] += dv[a] * fv[b];
                        }
                    }
                    u += law.energy(r, dij);
                }
            }
        }
        assert_eq!(s.contacts, nc);
        assert!((s.z - 2.0 * nc as f64 / p.len() as f64).abs() < 1e-15);
        for a in 0..2 {
            for b in 0..2 {
                assert!((s.pressure_tensor[a][b] - w[a][b] / bx.area()).abs() < 1e-13);
            }
        }
        assert!((s.energy - u / p.len() as f64).abs() < 1e-15);
        // Rattlers by their definition (docs/model.md, "Observables"):
        // strip every disk with fewer than 3 contacts among the remaining
        // ones until none is left to strip, here by plain repeated sweeps
        // over the brute-force contact pairs; z_nr = 2 N_c' / N'.
        let mut alive = vec![true; p.len()];
        loop {
            let mut deg = vec![0usize; p.len()];
            for &(i, j) in &pairs {
                if alive[i] && alive[j] {
                    deg[i] += 1;
                    deg[j] += 1;
                }
            }
            let strip: Vec<usize> = (0..p.len()).filter(|&i| alive[i] && deg[i] < 3).collect();
            if strip.is_empty() {
                break;
            }
            for i in strip {
                alive[i] = false;
            }
        }
        let n_left = alive.iter().filter(|&&a| a).count();
        let nc_left = pairs.iter().filter(|&&(i, j)| alive[i] && alive[j]).count();
        assert_eq!(s.rattlers, p.len() - n_left);
        let z_nr = if n_left == 0 {
            0.0
        } else {
            2.0 * nc_left as f64 / n_left as f64
        };
        assert!((s.z_nr - z_nr).abs() < 1e-15, "{} vs {z_nr}", s.z_nr);
        mixed += usize::from(n_left > 0 && n_left < p.len());
    }
    // The cases must have rattlers and a rigid remainder both, or the
    // comparison above tests nothing.
    assert!(
        mixed >= 1,
        "no configuration with both rattlers and non-rattlers"
    );
}

#[test]
fn bad_input_is_an_error_not_nan() {
    let sums = jam_core::PairSums::default();
    assert!(Statics::from_sums(&sums, 0, 1.0).is_err());
    assert!(Statics::from_sums(&sums, 5, f64::NAN).is_err());
    assert!(Statics::from_sums(&sums, 5, 0.0).is_err());
}
