//! A pair law defined outside jam (`examples/custom_pair_law.rs`) runs in
//! the class-table kernel: the copy of the harmonic law follows the built-in
//! one bit for bit, and a law with only the required methods (Hertz) gets
//! the forces of the brute-force reference.

#![allow(clippy::unwrap_used, missing_docs)]

#[allow(dead_code)]
#[path = "../examples/custom_pair_law.rs"]
mod custom_pair_law;

use custom_pair_law::{Hertz, MyHarmonic};
use jam::core::{
    Bidisperse, BruteForce, DVec2, ForceField, Harmonic, Request, StepHint, VerletList,
};

#[test]
fn a_copy_of_the_harmonic_law_follows_the_builtin_bit_for_bit() {
    let mine = custom_pair_law::shear(MyHarmonic { k_e: 1.0 }, 200).unwrap();
    let builtin = custom_pair_law::shear(Harmonic::default(), 200).unwrap();
    assert_eq!(mine, builtin);
}

#[test]
fn a_law_with_only_the_required_methods_gets_the_reference_forces() {
    let (mut particles, bx) = Bidisperse::new(512, 0.88).seed(5).build().unwrap();
    let mut fast = VerletList::new(Hertz { k: 1.0 }, 0.3).unwrap();
    fast.prepare(&mut particles, &bx, StepHint::default())
        .unwrap();
    let mut reference = BruteForce::new(Hertz { k: 1.0 });
    let pos = particles.pos.clone();
    let mut f_fast = vec![DVec2::ZERO; pos.len()];
    let mut f_ref = vec![DVec2::ZERO; pos.len()];
    let s_fast = fast
        .compute(&particles, &pos, &bx, Request::ALL, &mut f_fast)
        .unwrap();
    let s_ref = reference
        .compute(&particles, &pos, &bx, Request::ALL, &mut f_ref)
        .unwrap();
    let scale = f_ref.iter().map(|f| f.length()).fold(0.0, f64::max);
    assert!(scale > 0.0);
    for (a, b) in f_fast.iter().zip(&f_ref) {
        assert!((*a - *b).length() <= 1e-12 * scale, "{a} vs {b}");
    }
    // The forces-only loop (branch-free, the law's value discarded beyond
    // the cutoff: NaN for Hertz there) gives the bits of the loop with sums.
    let mut f_only = vec![DVec2::ZERO; pos.len()];
    fast.compute(&particles, &pos, &bx, Request::FORCES, &mut f_only)
        .unwrap();
    assert_eq!(f_only, f_fast);
    assert_eq!(s_fast.contacts, s_ref.contacts);
    assert!((s_fast.energy - s_ref.energy).abs() <= 1e-12 * s_ref.energy.abs());
}
