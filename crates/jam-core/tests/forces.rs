//! Force evaluation: finite differences, Newton's third law, the three force
//! paths against each other, lattice invariance and the sheared boundary.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use common::{EDGE_STRAINS, max_diff, net, packing, try_packing};
use glam::DVec2;
use jam_core::{
    BruteForce, CellGrid, CellGridForces, ForceField, Harmonic, LeesEdwardsBox, PairLaw, Particles,
    Request, Species, StepHint, VerletList,
};
use proptest::prelude::*;

fn brute(p: &Particles, bx: &LeesEdwardsBox) -> (Vec<DVec2>, jam_core::PairSums) {
    let mut f = vec![DVec2::ZERO; p.len()];
    let s = BruteForce::new(Harmonic::default())
        .compute(p, &p.pos, bx, Request::ALL, &mut f)
        .unwrap();
    (f, s)
}

fn energy(p: &Particles, bx: &LeesEdwardsBox) -> f64 {
    brute(p, bx).1.energy
}

/// Forces of `field` after `prepare`, returned in id order.
fn by_id(
    field: &mut dyn ForceField,
    p: &Particles,
    bx: &LeesEdwardsBox,
) -> (Vec<DVec2>, jam_core::PairSums) {
    let mut q = p.clone();
    field
        .prepare(
            &mut q,
            bx,
            StepHint {
                strain_ahead: bx.strain,
                ..StepHint::default()
            },
        )
        .unwrap();
    let mut f = vec![DVec2::ZERO; q.len()];
    let pos = q.pos.clone();
    let s = field.compute(&q, &pos, bx, Request::ALL, &mut f).unwrap();
    let mut out = vec![DVec2::ZERO; q.len()];
    for (k, &id) in q.id.iter().enumerate() {
        out[id as usize] = f[k];
    }
    (out, s)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// F_i = -dU/dr_i by central differences, for random packings and strains.
    #[test]
    fn forces_are_minus_energy_gradient(seed in 0u64..1000, phi in 0.6f64..1.0, strain in -2.0f64..2.0) {
        let (p, bx) = packing(40, phi, seed, strain);
        let (f, _) = brute(&p, &bx);
        let h = 1e-6;
        for i in (0..p.len()).step_by(3) {
            for axis in 0..2 {
                let mut plus = p.clone();
                let mut minus = p.clone();
                plus.pos[i][axis] += h;
                minus.pos[i][axis] -= h;
                let grad = (energy(&plus, &bx) - energy(&minus, &bx)) / (2.0 * h);
                prop_assert!((f[i][axis] + grad).abs() < 1e-6, "particle {i} axis {axis}: F = {} vs -dU = {}", f[i][axis], -grad);
            }
        }
        // Newton's third law.
        prop_assert!(net(&f).length() < 1e-12);
    }

    /// The cell grid finds exactly the pairs a brute-force minimum-image search finds.
    #[test]
    fn cell_grid_pairs_equal_brute_force(seed in 0u64..10_000, n in 4usize..200, phi in 0.3f64..1.0,
                                         strain_ix in 0usize..7, extra in -1.5f64..1.5, radius_f in 0.3f64..1.0) {
        let strain = EDGE_STRAINS[strain_ix] + if strain_ix == 6 { extra } else { 0.0 };
        let built = try_packing(n, phi, seed, strain);
        prop_assume!(built.is_some(), "box too small for the minimum image");
        let (p, bx) = built.unwrap();
        let radius = radius_f * 0.5 * bx.length.min(2.8);
        let mut grid = CellGrid::new();
        grid.rebuild(&p.pos, &bx, radius);
        let got = grid.pairs_within(radius);
        let mut want = Vec::new();
        for i in 0..p.len() {
            for j in (i + 1)..p.len() {
                if bx.minimum_image(p.pos[i] - p.pos[j]).length() < radius {
                    want.push((i as u32, j as u32));
                }
            }
        }
        prop_assert_eq!(got, want, "n = {}, L = {}, cells = {}", n, bx.length, grid.cells_per_side());
    }

    /// Following the cell order gives the grid that a second search of the
    /// reordered positions gives: the same cell order (the identity), the
    /// same wrapped positions and the same candidates, in the same order,
    /// around every particle.
    #[test]
    fn following_the_cell_order_equals_a_second_search(seed in 0u64..10_000, n in 4usize..300,
                                                       phi in 0.3f64..1.0, strain_ix in 0usize..7) {
        let built = try_packing(n, phi, seed, EDGE_STRAINS[strain_ix]);
        prop_assume!(built.is_some(), "box too small for the minimum image");
        let (mut p, bx) = built.unwrap();
        // Shuffle the ids, so the id order within a cell is not memory order.
        p.id.reverse();
        let radius = 1.7;
        let mut grid = CellGrid::new();
        grid.rebuild_with_ids(&p.pos, &p.id, &bx, radius);
        let reordered: Vec<_> = grid.cell_order().iter().map(|&k| p.pos[k as usize]).collect();
        let mut searched = CellGrid::new();
        searched.rebuild(&reordered, &bx, radius);
        grid.follow_cell_order(&mut Vec::new());
        prop_assert_eq!(grid.cell_order(), searched.cell_order());
        let candidates = |g: &CellGrid| {
            let mut all = Vec::new();
            for i in 0..reordered.len() {
                prop_assert_eq!(g.wrapped(i), searched.wrapped(i));
                g.for_each_candidate(g.wrapped(i), radius, |j, sep, mx, my| all.push((i, j, sep, mx, my)));
            }
            Ok(all)
        };
        prop_assert_eq!(candidates(&grid)?, candidates(&searched)?);
    }

    /// Cell-grid and Verlet-list forces and pair sums equal the brute force.
    #[test]
    fn fast_paths_equal_brute_force(seed in 0u64..10_000, n in 6usize..300, phi in 0.5f64..1.0,
                                    strain_ix in 0usize..7, extra in -1.5f64..1.5, skin in 0.0f64..0.6) {
        let strain = EDGE_STRAINS[strain_ix] + if strain_ix == 6 { extra } else { 0.0 };
        let built = try_packing(n, phi, seed, strain);
        prop_assume!(built.is_some(), "box too small for the minimum image");
        let (p, bx) = built.unwrap();
        let (f0, s0) = brute(&p, &bx);
        let (f1, s1) = by_id(&mut CellGridForces::new(Harmonic::default()), &p, &bx);
        let (f2, s2) = by_id(&mut VerletList::new(Harmonic::default(), skin).unwrap(), &p, &bx);
        prop_assert!(max_diff(&f0, &f1) < 1e-12);
        prop_assert!(max_diff(&f0, &f2) < 1e-12);
        for s in [&s1, &s2] {
            prop_assert_eq!(s.contacts, s0.contacts);
            prop_assert!((s.energy - s0.energy).abs() < 1e-12 * s0.energy.max(1.0));
            for a in 0..2 { for b in 0..2 {
                prop_assert!((s.virial[a][b] - s0.virial[a][b]).abs() < 1e-10);
            }}
        }
    }

    /// Translating every particle by a lattice vector (or all uniformly)
    /// changes no force.
    #[test]
    fn lattice_and_uniform_translations_change_nothing(seed in 0u64..1000, strain in -2.0f64..2.0,
                                                        k in 0usize..3, shift in -5.0f64..5.0) {
        let (p, bx) = packing(80, 0.9, seed, strain);
        let (a, b) = bx.lattice_vectors();
        let (f0, _) = brute(&p, &bx);
        let mut q = p.clone();
        for (i, r) in q.pos.iter_mut().enumerate() {
            *r += match k {
                0 => a * ((i % 3) as f64 - 1.0),
                1 => b * ((i % 5) as f64 - 2.0),
                _ => DVec2::new(shift, 0.7 * shift),
            };
        }
        let (f1, _) = brute(&q, &bx);
        prop_assert!(max_diff(&f0, &f1) < 1e-9);
        let (f2, _) = by_id(&mut VerletList::new(Harmonic::default(), 0.3).unwrap(), &q, &bx);
        prop_assert!(max_diff(&f0, &f2) < 1e-9);
    }
}

fn two(pos: [DVec2; 2], d: [f64; 2]) -> Particles {
    Particles {
        pos: pos.to_vec(),
        diameter: d.to_vec(),
        species: vec![Species::Small, Species::Big],
        id: vec![0, 1],
    }
}

/// A contact across the sheared top/bottom boundary equals the same pair
/// built explicitly from the image one box up.
#[test]
fn contact_across_sheared_boundary_matches_explicit_image() {
    let l = 6.0;
    for strain in [0.0, 0.37, 0.99, 1e3 + 0.37] {
        let bx = LeesEdwardsBox::new(l, strain);
        let delta = bx.lees_edwards_offset();
        // j near the bottom; its image one box up is at (x_j + delta, y_j + L).
        let rj = DVec2::new(1.0, 0.2);
        let image = rj + DVec2::new(delta, l);
        let ri = bx.wrap(image + DVec2::new(0.3, -0.8)); // i near the top
        let p = two([ri, rj], [1.0, 1.4]);
        let d_ij = 1.2;
        let sep = DVec2::new(0.3, -0.8);
        let r = sep.length();
        let expect = sep / r * Harmonic::default().force(r, d_ij);
        for field in [
            &mut BruteForce::new(Harmonic::default()) as &mut dyn ForceField,
            &mut CellGridForces::new(Harmonic::default()),
            &mut VerletList::new(Harmonic::default(), 0.3).unwrap(),
        ] {
            let (f, s) = by_id(field, &p, &bx);
            assert!(
                (f[0] - expect).length() < 1e-12,
                "strain {strain}: {:?} vs {:?}",
                f[0],
                expect
            );
            assert!((f[1] + expect).length() < 1e-12);
            assert_eq!(s.contacts, 1);
        }
    }
}

/// Coincident centres get the documented finite force: the smaller id is
/// pushed along +x with magnitude F(0).
#[test]
fn coincident_particles_get_finite_forces() {
    let bx = LeesEdwardsBox::new(5.0, 0.2);
    let p = two([DVec2::new(2.0, 2.0), DVec2::new(2.0, 2.0)], [1.0, 1.0]);
    let (f, s) = brute(&p, &bx);
    assert_eq!(f[0], DVec2::new(1.0, 0.0));
    assert_eq!(f[1], DVec2::new(-1.0, 0.0));
    assert!(s.energy.is_finite() && (s.energy - 0.5).abs() < 1e-15);
    let (g, _) = by_id(
        &mut VerletList::new(Harmonic::default(), 0.3).unwrap(),
        &p,
        &bx,
    );
    assert_eq!(f, g);
}

/// Pressure-tensor sums and contact counts against a hand computation.
#[test]
fn pair_sums_of_one_contact() {
    let bx = LeesEdwardsBox::new(5.0, 0.0);
    let p = two([DVec2::new(1.0, 1.0), DVec2::new(1.6, 1.8)], [1.0, 1.4]);
    let (_, s) = brute(&p, &bx);
    // sep = r_0 - r_1 = (-0.6, -0.8), r = 1, d = 1.2: F = (1/1.2)(1 - 1/1.2).
    let fm = (1.0 / 1.2) * (1.0 - 1.0 / 1.2);
    let sep = DVec2::new(-0.6, -0.8);
    let f = sep * fm;
    assert!((s.virial[0][0] - sep.x * f.x).abs() < 1e-15);
    assert!((s.virial[0][1] - sep.x * f.y).abs() < 1e-15);
    assert!((s.virial[1][0] - sep.y * f.x).abs() < 1e-15);
    assert!((s.virial[1][1] - sep.y * f.y).abs() < 1e-15);
    assert!((s.energy - 0.5 * (1.0 - 1.0 / 1.2f64).powi(2)).abs() < 1e-15);
    assert_eq!(s.contacts, 1);
    assert_eq!(s.contact_list, vec![[0, 1]]);
}

/// Particles exactly on cell and box boundaries, on a perfect lattice: no
/// pair is missed by the fast paths.
#[test]
fn perfect_lattice_on_cell_boundaries() {
    for (side, spacing) in [(12usize, 1.0), (10, 0.99), (16, 1.0 / 1.0)] {
        let l = side as f64 * spacing;
        let mut p = Particles::default();
        for iy in 0..side {
            for ix in 0..side {
                p.pos
                    .push(DVec2::new(ix as f64 * spacing, iy as f64 * spacing));
                p.diameter.push(1.0);
                p.species.push(Species::Small);
                p.id.push(p.id.len() as u32);
            }
        }
        for strain in [0.0, 0.5, 1.0 / side as f64, 1.0 - 1e-16] {
            let bx = LeesEdwardsBox::new(l, strain);
            let (f0, s0) = brute(&p, &bx);
            let (f1, s1) = by_id(&mut CellGridForces::new(Harmonic::default()), &p, &bx);
            let (f2, s2) = by_id(
                &mut VerletList::new(Harmonic::default(), 0.0).unwrap(),
                &p,
                &bx,
            );
            assert_eq!(s0.contacts, s1.contacts, "side {side} strain {strain}");
            assert_eq!(s0.contacts, s2.contacts, "side {side} strain {strain}");
            assert!(max_diff(&f0, &f1) < 1e-12 && max_diff(&f0, &f2) < 1e-12);
        }
    }
}

/// The builder rejects what it cannot build, with a message naming the parameter.
#[test]
fn builder_errors_are_clear() {
    use jam_core::{Bidisperse, CoreError};
    for (n, phi) in [
        (1usize, 0.8),
        (0, 0.8),
        (100, f64::NAN),
        (100, 0.0),
        (100, -1.0),
        (100, f64::INFINITY),
    ] {
        let e = Bidisperse::new(n, phi).build().unwrap_err();
        assert!(matches!(e, CoreError::InvalidParameter { .. }), "{e}");
    }
    let e = Bidisperse::new(100, 0.8)
        .ratio(f64::NAN)
        .build()
        .unwrap_err();
    assert!(e.to_string().contains("ratio"));
    // N = 2 at phi = 0.8433: L ~ 1.66 < 2 x 1.4.
    let e = Bidisperse::new(2, 0.8433).build().unwrap_err();
    assert!(matches!(e, CoreError::BoxTooSmall { .. }), "{e}");
    assert!(Bidisperse::new(2, 0.05).build().is_ok());
}

/// The same seed gives the same bits; another seed another packing.
#[test]
fn builder_is_reproducible() {
    let (a, bx) = packing(333, 0.8433, 42, 0.0);
    let (b, _) = packing(333, 0.8433, 42, 0.0);
    let (c, _) = packing(333, 0.8433, 43, 0.0);
    assert_eq!(a, b);
    assert_ne!(a.pos, c.pos);
    assert_eq!(
        a.species.iter().filter(|s| **s == Species::Small).count(),
        167
    );
    assert!((a.packing_fraction(bx.length) - 0.8433).abs() < 1e-12);
    // N = 262144 at phi = 0.8433 gives L ~ 601.1.
    let l = jam_core::Bidisperse::new(262_144, 0.8433).box_length();
    assert!((l - 601.1).abs() < 0.05, "{l}");
}

/// Coincident pairs inside a crowded bidisperse packing, on the fast
/// forces-only path (which detects them from the NaN they leave in the
/// branch-free sum) and on the path with pair sums: both equal brute force.
#[test]
fn coincident_pairs_in_a_packing_on_every_fast_path() {
    let (mut p, bx) = jam_core::Bidisperse::new(300, 0.9).seed(5).build().unwrap();
    // Three coincident pairs, of both classes, at even and odd list slots.
    for (a, b) in [(3usize, 10usize), (50, 51), (120, 200)] {
        p.pos[b] = p.pos[a];
    }
    let (reference, _) = brute(&p, &bx);
    let mut field = VerletList::new(Harmonic::default(), 0.3).unwrap();
    let mut q = p.clone();
    field.prepare(&mut q, &bx, StepHint::default()).unwrap();
    let pos = q.pos.clone();
    for request in [Request::FORCES, Request::ALL] {
        let mut f = vec![DVec2::ZERO; q.len()];
        field.compute(&q, &pos, &bx, request, &mut f).unwrap();
        for (k, &id) in q.id.iter().enumerate() {
            let want = reference[id as usize];
            assert!(f[k].is_finite(), "{request:?}: particle {id}");
            assert!(
                (f[k] - want).length() < 1e-12,
                "{request:?}: particle {id}: {} vs {}",
                f[k],
                want
            );
        }
    }
}

/// `prepare` trusts a [`StepHint::moved_since_prepare`] bound and skips its
/// scan, but the evaluation measures the displacements exactly: a bound
/// that lies (particles moved by more than the skin, reported as 0) gives a
/// stale-list error, never forces from a list that misses contacts. An
/// honest bound that leaves the skin's room is used without a scan; one
/// that does not, scans and rebuilds.
#[test]
fn a_lying_displacement_bound_is_caught_by_the_evaluation() {
    let (mut p, bx) = packing(400, 0.84, 3, 0.2);
    let mut list = VerletList::new(Harmonic::default(), 0.3).unwrap();
    let hint = |moved: f64| StepHint {
        strain_ahead: bx.strain,
        displacement_ahead: 0.0,
        moved_since_prepare: Some(moved),
    };
    list.prepare(&mut p, &bx, StepHint::default()).unwrap();
    let scans = list.displacement_scans();
    let forces = |list: &mut VerletList<Harmonic>, p: &Particles| {
        let mut f = vec![DVec2::ZERO; p.len()];
        let pos = p.pos.clone();
        list.compute(p, &pos, &bx, Request::FORCES, &mut f).unwrap();
        f
    };
    // Honest and small: no scan, no rebuild, forces as the reference's.
    p.pos[0].x += 0.01;
    list.prepare(&mut p, &bx, hint(0.01)).unwrap();
    assert_eq!(list.displacement_scans(), scans);
    assert_eq!(list.rebuilds(), 1);
    assert!(max_diff(&forces(&mut list, &p), &brute(&p, &bx).0) < 1e-12);
    // A lie: particle 0 moves by more than the skin, reported as nothing.
    p.pos[0].x += 0.5;
    list.prepare(&mut p, &bx, hint(0.0)).unwrap();
    assert_eq!(list.displacement_scans(), scans, "the bound was not used");
    let (pos, mut f) = (p.pos.clone(), vec![DVec2::ZERO; p.len()]);
    let err = list.compute(&p, &pos, &bx, Request::FORCES, &mut f);
    assert!(
        matches!(err, Err(jam_core::ForceError::StaleNeighbourList { .. })),
        "{err:?}"
    );
    // The truth: the bound leaves no room, so prepare scans and rebuilds.
    list.prepare(&mut p, &bx, hint(0.51)).unwrap();
    assert_eq!(list.displacement_scans(), scans + 1);
    assert_eq!(list.rebuilds(), 2);
    assert!(max_diff(&forces(&mut list, &p), &brute(&p, &bx).0) < 1e-12);
}

/// The rebuild criterion `2 a (1 + g) + g d_max <= skin`, at its edges: a
/// pair just outside the list at the build (distance 1.7030 > d + skin =
/// 1.7), brought into contact (a) by the affine flow alone, which needs the
/// strain term `g d_max` (it touches from g = 0.3914, where `g / d_max` would
/// still call the list valid), and (b) by both particles moving 0.16 toward
/// each other at zero strain (approach 0.32 > skin, where `a <= skin` would
/// call the list valid). At every step the list's forces equal brute force.
#[test]
fn an_unlisted_pair_brought_into_contact_forces_a_rebuild() {
    let (l, skin, d) = (10.0, 0.3, 1.4);
    let a0 = DVec2::new(5.0, 4.0);
    let b0 = a0 + DVec2::new(-1.2965, 1.1);
    assert!((b0 - a0).length() > d + skin);
    let reference = [a0, b0];
    let check = |list: &mut VerletList<Harmonic>, p: &mut Particles, bx: &LeesEdwardsBox| {
        list.prepare(
            p,
            bx,
            StepHint {
                strain_ahead: bx.strain,
                ..StepHint::default()
            },
        )
        .unwrap();
        let mut f = vec![DVec2::ZERO; p.len()];
        let pos = p.pos.clone();
        let s = list.compute(p, &pos, bx, Request::ALL, &mut f).unwrap();
        let (want, ws) = brute(p, bx);
        assert!(
            max_diff(&f, &want) < 1e-12,
            "strain {}: {f:?} vs {want:?}",
            bx.strain
        );
        assert_eq!(s.contacts, ws.contacts);
        ws.contacts
    };
    // (a) affine flow only, about the centre line as the list measures it:
    // x -> x + g (y - L/2), so the nonaffine displacement stays 0.
    let mut p = two(reference, [d, d]);
    let mut list = VerletList::new(Harmonic::default(), skin).unwrap();
    check(&mut list, &mut p, &LeesEdwardsBox::new(l, 0.0));
    assert_eq!(
        list.listed_pairs(),
        0,
        "the pair must start outside the list"
    );
    let mut touched = false;
    for k in 1..=60 {
        let g = f64::from(k) * 0.01;
        for i in 0..2 {
            let r = reference[p.id[i] as usize];
            p.pos[i] = DVec2::new(r.x + g * (r.y - 0.5 * l), r.y);
        }
        touched |= check(&mut list, &mut p, &LeesEdwardsBox::new(l, g)) == 1;
        if (0.40..0.42).contains(&g) {
            assert!(touched, "the pair touches at g = {g}");
        }
    }
    assert!(list.rebuilds() >= 2);
    // (b) nonaffine approach of both particles at zero strain.
    let mut p = two(reference, [d, d]);
    let mut list = VerletList::new(Harmonic::default(), skin).unwrap();
    let bx = LeesEdwardsBox::new(l, 0.0);
    check(&mut list, &mut p, &bx);
    let towards = (b0 - a0).normalize();
    for k in 1..=16 {
        let a = f64::from(k) * 0.01;
        for i in 0..2 {
            let sign = if p.id[i] == 0 { 1.0 } else { -1.0 };
            p.pos[i] = reference[p.id[i] as usize] + sign * a * towards;
        }
        let contacts = check(&mut list, &mut p, &bx);
        assert_eq!(contacts, u64::from(a >= 0.16), "a = {a}");
    }
}
