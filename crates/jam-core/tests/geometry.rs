//! The Lees–Edwards box: wrapping, minimum image, lattice vectors, offsets.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use glam::DVec2;
use jam_core::{LeesEdwardsBox, offset_for_strain, wrap_coordinate};
use proptest::prelude::*;

#[test]
fn wrap_never_returns_l() {
    let l = 7.3;
    for x in [
        -1e-300,
        -1e-17,
        -f64::EPSILON,
        l,
        l - 1e-16,
        l * 3.0,
        -l,
        1e17,
        -1e17,
    ] {
        let w = wrap_coordinate(x, l);
        assert!((0.0..l).contains(&w), "wrap({x}) = {w}");
    }
    // A value just below L stays itself (no spurious wrap).
    let just_below = l - l * f64::EPSILON;
    assert_eq!(wrap_coordinate(just_below, l), just_below);
    // Zero remainders with a negative sign come out as +0.0, not -0.0 (a
    // frame would hold "-0"): compare the bits, -0.0 == 0.0 as numbers.
    for x in [-0.0, -l, 0.0, l] {
        assert_eq!(
            wrap_coordinate(x, l).to_bits(),
            0.0f64.to_bits(),
            "wrap({x})"
        );
    }
}

/// `wrap` returns a point already inside unchanged; that shortcut must give
/// the general path's bits (`wrap_with_images`), at the edges too.
#[test]
fn wrap_shortcut_gives_the_general_bits() {
    for (l, gamma) in [(7.3, 0.37), (10.0, 0.0), (300.6, 44.9), (1e-3, -2.5)] {
        let bx = LeesEdwardsBox::new(l, gamma);
        let below = l - l * f64::EPSILON;
        let edges = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            0.5 * l,
            below,
            l,
            -1e-300,
            1.5 * l,
        ];
        for &x in &edges {
            for &y in &edges {
                let p = DVec2::new(x, y);
                let (general, _) = bx.wrap_with_images(p);
                let w = bx.wrap(p);
                assert_eq!(
                    (w.x.to_bits(), w.y.to_bits()),
                    (general.x.to_bits(), general.y.to_bits()),
                    "L {l}, gamma {gamma}, p {p:?}"
                );
            }
        }
    }
}

#[test]
fn offset_is_in_range_for_edge_strains() {
    let l = 10.0;
    for (gamma, expect) in [
        (0.0, 0.0),
        (0.5, 5.0),
        (1.0, 0.0),
        (1.25, 2.5),
        (-0.25, 7.5),
        (1e3 + 0.5, 5.0),
    ] {
        let d = offset_for_strain(l, gamma);
        assert!((d - expect).abs() < 1e-9, "gamma {gamma}: {d}");
    }
    for gamma in [1.0 - 1e-17, 1.0 - 1e-16, -1e-300, 1e3 + 1e-13] {
        let d = offset_for_strain(l, gamma);
        assert!((0.0..l).contains(&d), "gamma {gamma}: {d}");
    }
}

#[test]
fn top_exit_reenters_shifted_by_minus_delta() {
    let bx = LeesEdwardsBox::new(10.0, 0.3); // delta = 3
    let w = bx.wrap(DVec2::new(4.0, 10.25));
    assert!((w - DVec2::new(1.0, 0.25)).length() < 1e-12);
    let w = bx.wrap(DVec2::new(4.0, -0.25));
    assert!((w - DVec2::new(7.0, 9.75)).length() < 1e-12);
    let w = bx.wrap(DVec2::new(1.0, 10.5)); // x - delta < 0 wraps in x too
    assert!((w - DVec2::new(8.0, 0.5)).length() < 1e-12);
}

#[test]
fn lattice_vectors_follow_offset() {
    let bx = LeesEdwardsBox::new(10.0, 1.7);
    let (a, b) = bx.lattice_vectors();
    assert_eq!(a, DVec2::new(10.0, 0.0));
    assert!((b - DVec2::new(7.0, 10.0)).length() < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Wrapping is invariant under lattice translations and lands in [0, L)^2.
    #[test]
    fn wrap_round_trips(x in -50.0f64..50.0, y in -50.0f64..50.0, gamma in -3.0f64..3.0,
                        nx in -3i32..=3, ny in -3i32..=3) {
        let bx = LeesEdwardsBox::new(9.5, gamma);
        let (a, b) = bx.lattice_vectors();
        let p = DVec2::new(x, y);
        let w = bx.wrap(p);
        prop_assert!((0.0..bx.length).contains(&w.x) && (0.0..bx.length).contains(&w.y));
        // The shortcut for points inside gives the general path's bits.
        let general = bx.wrap_with_images(w).0;
        prop_assert_eq!((bx.wrap(w).x.to_bits(), bx.wrap(w).y.to_bits()),
                        (general.x.to_bits(), general.y.to_bits()));
        let w2 = bx.wrap(w + f64::from(nx) * a + f64::from(ny) * b);
        let d = bx.minimum_image(w2 - w);
        prop_assert!(d.length() < 1e-9, "{w} vs {w2}");
        // Wrapping a wrapped point changes nothing.
        prop_assert_eq!(bx.wrap(w), w);
    }

    /// The minimum image is the shortest of all lattice images when it is
    /// shorter than L/2 (the only case contacts need).
    #[test]
    fn minimum_image_is_shortest(dx in -30.0f64..30.0, dy in -30.0f64..30.0, gamma in -2.0f64..2.0) {
        let bx = LeesEdwardsBox::new(8.0, gamma);
        let (a, b) = bx.lattice_vectors();
        let m = bx.minimum_image(DVec2::new(dx, dy));
        let mut best = f64::INFINITY;
        for i in -6..=6 {
            for j in -6..=6 {
                let c = DVec2::new(dx, dy) + f64::from(i) * a + f64::from(j) * b;
                best = best.min(c.length());
            }
        }
        if best < 0.5 * bx.length {
            prop_assert!((m.length() - best).abs() < 1e-9);
        }
        // Always an image of the input.
        prop_assert!(m.y.abs() <= 0.5 * bx.length + 1e-12);
        prop_assert!(m.x.abs() <= 0.5 * bx.length + 1e-12);
    }
}
