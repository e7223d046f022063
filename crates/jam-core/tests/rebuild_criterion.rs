//! The Verlet list's rebuild criterion and its displacement bound, against
//! independent references: the criterion of docs/model.md / neighbour.rs,
//! `2 a_max (1 + |g|) + |g| d_max <= skin`, evaluated here on hand-placed
//! particles whose nonaffine displacement `a_max` and strain change `g` are
//! known by construction, just inside and just outside its edge; and the
//! O(N^2) [`BruteForce`] pair search, which must find every contact the list
//! finds while an unlisted pair is sheared (affine flow under Lees–Edwards)
//! into contact.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use jam_core::{
    BruteForce, ForceError, ForceField, Harmonic, LeesEdwardsBox, Particles, Request, Species,
    StepHint, VerletList,
};

const L: f64 = 10.0;
const SKIN: f64 = 0.3;
/// The largest diameter below (the harmonic cutoff is `d`).
const D_MAX: f64 = 1.4;
/// Relative distance from an edge: far above rounding (1e-16), far below
/// any change of the criterion a mutation makes.
const EPS: f64 = 1e-6;

/// Four particles far apart (no contacts, nothing listed across pairs):
/// the criterion alone decides.
fn sparse() -> Particles {
    Particles {
        pos: vec![
            DVec2::new(1.0, 1.0),
            DVec2::new(5.5, 1.5),
            DVec2::new(1.5, 5.5),
            DVec2::new(6.0, 6.0),
        ],
        diameter: vec![1.0, 1.4, 1.0, 1.4],
        species: vec![Species::Small, Species::Big, Species::Small, Species::Big],
        id: vec![0, 1, 2, 3],
    }
}

/// The affine image of a build position `r` after a strain change `g`:
/// `x += g (y - L/2)` (docs/model.md, "Lees–Edwards": the host flow about
/// the centre line), written out here rather than taken from jam-core.
fn affine(r: DVec2, g: f64) -> DVec2 {
    DVec2::new(r.x + g * (r.y - 0.5 * L), r.y)
}

fn hint_at(strain: f64) -> StepHint {
    StepHint {
        strain_ahead: strain,
        ..StepHint::default()
    }
}

/// A list built at `strain0` on `p` (no sorting, so indices stay put).
fn built(p: &mut Particles, strain0: f64) -> VerletList<Harmonic> {
    let mut list = VerletList::new(Harmonic::default(), SKIN).unwrap();
    list.sort_on_rebuild = false;
    let bx = LeesEdwardsBox::new(L, strain0);
    list.prepare(p, &bx, hint_at(strain0)).unwrap();
    assert_eq!(list.rebuilds(), 1);
    assert_eq!(list.build_strain(), strain0);
    list
}

/// Evaluate at `pos`, strain `strain0 + g`: `Ok` or the stale error.
fn evaluate(
    list: &mut VerletList<Harmonic>,
    p: &Particles,
    pos: &[DVec2],
    strain: f64,
) -> Result<(), (f64, f64)> {
    let bx = LeesEdwardsBox::new(L, strain);
    let mut f = vec![DVec2::ZERO; p.len()];
    match list.compute(p, pos, &bx, Request::FORCES, &mut f) {
        Ok(_) => Ok(()),
        Err(ForceError::StaleNeighbourList { moved, strain }) => Err((moved, strain)),
        Err(e) => panic!("unexpected {e}"),
    }
}

/// Positions after strain `g` with particle 0 displaced by `a` off the flow.
fn moved(p: &Particles, g: f64, a: DVec2) -> Vec<DVec2> {
    p.pos
        .iter()
        .enumerate()
        .map(|(i, &r)| affine(r, g) + if i == 0 { a } else { DVec2::ZERO })
        .collect()
}

/// The reference criterion, `2 a (1 + |g|) + |g| d_max <= skin`.
fn reference_covers(a: f64, g: f64) -> bool {
    2.0 * a * (1.0 + g.abs()) + g.abs() * D_MAX <= SKIN
}

/// `(a, g)` just inside and just outside the edge, for a given share of the
/// skin taken by the shear term.
fn edge_cases() -> Vec<(f64, f64, bool)> {
    let mut cases = Vec::new();
    for strain_share in [0.0, 0.3, 0.7, 1.0] {
        for sign in [1.0, -1.0] {
            let g = sign * strain_share * SKIN / D_MAX;
            for (scale, inside) in [(1.0 - EPS, true), (1.0 + EPS, false)] {
                if strain_share == 1.0 {
                    // The whole skin is shear: move g across the edge.
                    cases.push((0.0, g * scale, inside));
                } else {
                    let a = (SKIN - g.abs() * D_MAX) / (2.0 * (1.0 + g.abs()));
                    cases.push((a * scale, g, inside));
                }
            }
        }
    }
    cases
}

#[test]
fn the_edge_cases_straddle_the_reference_criterion() {
    for (a, g, inside) in edge_cases() {
        assert_eq!(reference_covers(a, g), inside, "a {a}, g {g}");
    }
}

#[test]
fn evaluation_is_refused_exactly_outside_the_criterion() {
    for strain0 in [0.0, 0.3, 0.95, -2.5] {
        let mut p = sparse();
        let mut list = built(&mut p, strain0);
        for (a, g, inside) in edge_cases() {
            for dir in [DVec2::X, DVec2::new(-0.6, 0.8)] {
                let pos = moved(&p, g, a * dir);
                let got = evaluate(&mut list, &p, &pos, strain0 + g);
                match got {
                    Ok(()) => assert!(inside, "strain0 {strain0}, a {a}, g {g}: not refused"),
                    Err((m, s)) => {
                        assert!(!inside, "strain0 {strain0}, a {a}, g {g}: refused");
                        // The error reports what the reference knows.
                        assert!((m - a).abs() < 1e-12, "moved {m} vs {a}");
                        assert!((s - g).abs() < 1e-12, "strain {s} vs {g}");
                    }
                }
            }
        }
    }
}

#[test]
fn prepare_rebuilds_exactly_outside_the_criterion() {
    for strain0 in [0.0, 0.3, -2.5] {
        for (a, g, inside) in edge_cases() {
            let mut p = sparse();
            let mut list = built(&mut p, strain0);
            let mut q = p.clone();
            q.pos = moved(&p, g, a * DVec2::new(0.8, -0.6));
            let bx = LeesEdwardsBox::new(L, strain0 + g);
            let build_seconds = list.build_seconds();
            assert!(build_seconds > 0.0, "the first build is timed");
            list.prepare(&mut q, &bx, hint_at(strain0 + g)).unwrap();
            let rebuilt = list.rebuilds() == 2;
            assert_eq!(rebuilt, !inside, "strain0 {strain0}, a {a}, g {g}");
            // Only a build adds to the builds' time.
            assert_eq!(list.build_seconds() > build_seconds, rebuilt);
            assert_eq!(
                list.build_strain(),
                if rebuilt { strain0 + g } else { strain0 }
            );
            // Either way the list now covers the positions it was prepared for.
            assert_eq!(evaluate(&mut list, &q, &q.pos.clone(), strain0 + g), Ok(()));
        }
    }
}

#[test]
fn prepare_looks_ahead_to_the_strain_and_displacement_of_the_step() {
    let strain0 = 0.3;
    let g_edge = SKIN / D_MAX;
    for (ahead, rebuild) in [(g_edge * (1.0 - EPS), false), (g_edge * (1.0 + EPS), true)] {
        let mut p = sparse();
        let mut list = built(&mut p, strain0);
        let mut q = p.clone();
        let bx = LeesEdwardsBox::new(L, strain0);
        list.prepare(&mut q, &bx, hint_at(strain0 + ahead)).unwrap();
        assert_eq!(list.rebuilds() == 2, rebuild, "strain ahead {ahead}");
    }
    let a_edge = SKIN / 2.0;
    for (ahead, rebuild) in [(a_edge * (1.0 - EPS), false), (a_edge * (1.0 + EPS), true)] {
        let mut p = sparse();
        let mut list = built(&mut p, strain0);
        let mut q = p.clone();
        let bx = LeesEdwardsBox::new(L, strain0);
        let hint = StepHint {
            displacement_ahead: ahead,
            ..hint_at(strain0)
        };
        list.prepare(&mut q, &bx, hint).unwrap();
        assert_eq!(list.rebuilds() == 2, rebuild, "displacement ahead {ahead}");
    }
}

#[test]
fn the_callers_bound_skips_the_scan_only_while_it_proves_coverage() {
    // After a build the list knows a_max = 0. A caller bound e on the motion
    // since then is trusted when 2 (e + margin)(1 + g) + g d_max <= skin
    // (no scan, no rebuild), and otherwise triggers the exact scan, whose
    // verdict is the reference criterion on the true displacement.
    let strain0 = 0.3;
    let a_true = 0.05;
    for (e, scan) in [(0.1, false), (0.2, true)] {
        let mut p = sparse();
        let mut list = built(&mut p, strain0);
        let scans0 = list.displacement_scans();
        let mut q = p.clone();
        q.pos = moved(&p, 0.0, DVec2::new(a_true, 0.0));
        let bx = LeesEdwardsBox::new(L, strain0);
        let hint = StepHint {
            moved_since_prepare: Some(e),
            ..hint_at(strain0)
        };
        list.prepare(&mut q, &bx, hint).unwrap();
        assert_eq!(list.displacement_scans() - scans0, u64::from(scan), "e {e}");
        // The true displacement is inside the skin: no rebuild either way.
        assert_eq!(list.rebuilds(), 1);
    }
    // A growing caller bound accumulates: 0.1 then 0.1 is 0.2 > skin/2 -> scan.
    let mut p = sparse();
    let mut list = built(&mut p, strain0);
    let mut q = p.clone();
    let bx = LeesEdwardsBox::new(L, strain0);
    let hint = StepHint {
        moved_since_prepare: Some(0.1),
        ..hint_at(strain0)
    };
    list.prepare(&mut q, &bx, hint).unwrap();
    assert_eq!(list.displacement_scans(), 0);
    list.prepare(&mut q, &bx, hint).unwrap();
    assert_eq!(list.displacement_scans(), 1);
    assert_eq!(list.rebuilds(), 1);
}

/// Two disks of diameter 2 across the sheared top/bottom boundary, unlisted
/// at the build (`|r| > d + skin`), which the flow brings into contact, and
/// a small disk far away. In the co-moving frame their separation (minimum
/// image) is `(RX - H g, -H)` after a strain change `g`: at the build
/// `|r| = 2.3023 > 2 + 0.3`, contact (`|r| < 2`) from `g = 0.2848`. The
/// criterion (`g d_max <= skin`, `d_max = 2`) rebuilds every 0.15, so the
/// pair is listed before it touches; a criterion that let `g` run to `0.6`
/// (e.g. `g / d_max` for `g * d_max`) would miss the contact.
const RX: f64 = 1.82;
const H: f64 = 1.41;
const D_PAIR: f64 = 2.0;

fn crossing_pair(strain0: f64) -> Particles {
    let offset = L * (strain0 - strain0.floor());
    let r1 = DVec2::new(1.2, 0.7);
    let r0 = DVec2::new((r1.x + RX + offset).rem_euclid(L), r1.y + L - H);
    Particles {
        pos: vec![r0, r1, DVec2::new(7.0, 5.0)],
        diameter: vec![D_PAIR, D_PAIR, 1.0],
        species: vec![Species::Big, Species::Big, Species::Small],
        id: vec![0, 1, 2],
    }
}

fn brute_forces(p: &Particles, strain: f64) -> (Vec<DVec2>, u64) {
    let bx = LeesEdwardsBox::new(L, strain);
    let mut f = vec![DVec2::ZERO; p.len()];
    let s = BruteForce::new(Harmonic::default())
        .compute(p, &p.pos, &bx, Request::ALL, &mut f)
        .unwrap();
    (f, s.contacts)
}

#[test]
fn a_sheared_unlisted_pair_is_caught_by_a_rebuild_before_contact() {
    // The reference rule for this packing (d_max = 2, pure affine flow).
    let covers = |g: f64| g.abs() * D_PAIR <= SKIN;
    // Not a divisor of the edge 0.15, so no step lands on it.
    let dg = 1.1e-3;
    for strain0 in [0.0, 0.75, -1.2] {
        let mut p = crossing_pair(strain0);
        let (_, c0) = brute_forces(&p, strain0);
        assert_eq!(c0, 0);
        let mut list = VerletList::new(Harmonic::default(), SKIN).unwrap();
        list.sort_on_rebuild = false;
        let mut strain = strain0;
        let mut rebuilds_at = Vec::new();
        let mut contact_at = None;
        let mut build = strain0;
        for step in 0..1000 {
            let bx = LeesEdwardsBox::new(L, strain);
            list.prepare(&mut p, &bx, hint_at(strain)).unwrap();
            if list.rebuilds() as usize > rebuilds_at.len() {
                // Rebuilt exactly when the reference criterion first failed
                // for the old build.
                if step > 0 {
                    assert!(!covers(strain - build), "rebuilt at g {}", strain - build);
                    assert!(covers(strain - dg - build));
                }
                rebuilds_at.push(step);
                build = strain;
            } else {
                assert!(covers(strain - build), "no rebuild at g {}", strain - build);
            }
            let mut f = vec![DVec2::ZERO; p.len()];
            let sums = list
                .compute(&p, &p.pos.clone(), &bx, Request::ALL, &mut f)
                .unwrap();
            let (fb, contacts) = brute_forces(&p, strain);
            assert_eq!(sums.contacts, contacts, "step {step}, strain {strain}");
            for (a, b) in f.iter().zip(&fb) {
                assert!((*a - *b).length() < 1e-12, "step {step}: {a} vs {b}");
            }
            if contacts > 0 && contact_at.is_none() {
                contact_at = Some(step);
            }
            // Affine flow: every particle moves with the host.
            for r in &mut p.pos {
                r.x += dg * (r.y - 0.5 * L);
            }
            strain += dg;
        }
        let contact_at = contact_at.expect("the pair never touched");
        // Contact from g = 0.2848 (step 259), as the geometry says.
        assert!(
            (258..=260).contains(&contact_at),
            "strain0 {strain0}: contact at step {contact_at}"
        );
        assert!(
            rebuilds_at.len() >= 7,
            "strain0 {strain0}: rebuilds at {rebuilds_at:?}"
        );
    }
}

#[test]
fn a_list_built_below_an_integer_strain_is_exact_above_it() {
    // Built at 1 - 1e-4 with a pair in contact through the sheared boundary,
    // evaluated at 1 + 1e-4 (g = 2e-4, well inside the skin): the image
    // offset must continue from the build's floor, not jump by L.
    for base in [1.0, 3.0, -2.0] {
        let mut p = Particles {
            pos: vec![
                DVec2::new(3.0, 9.8),
                DVec2::new(3.3, 0.4),
                DVec2::new(8.0, 5.0),
            ],
            diameter: vec![1.4, 1.0, 1.0],
            species: vec![Species::Big, Species::Small, Species::Small],
            id: vec![0, 1, 2],
        };
        let below = base - 1e-4;
        let above = base + 1e-4;
        let mut list = VerletList::new(Harmonic::default(), SKIN).unwrap();
        list.sort_on_rebuild = false;
        list.prepare(&mut p, &LeesEdwardsBox::new(L, below), hint_at(above))
            .unwrap();
        for r in &mut p.pos {
            r.x += (above - below) * (r.y - 0.5 * L);
        }
        let bx = LeesEdwardsBox::new(L, above);
        list.prepare(&mut p, &bx, hint_at(above)).unwrap();
        assert_eq!(list.rebuilds(), 1, "no rebuild needed for g = 2e-4");
        let mut f = vec![DVec2::ZERO; p.len()];
        let sums = list
            .compute(&p, &p.pos.clone(), &bx, Request::ALL, &mut f)
            .unwrap();
        let (fb, contacts) = brute_forces(&p, above);
        assert_eq!(contacts, 1, "the pair touches through the boundary");
        assert_eq!(sums.contacts, 1);
        for (a, b) in f.iter().zip(&fb) {
            assert!((*a - *b).length() < 1e-12, "base {base}: {a} vs {b}");
        }
        assert!(f[0].length() > 1e-3);
    }
}

#[test]
fn polydisperse_contact_list_equals_brute_force() {
    // Three distinct diameters take the list's general (non-class) path;
    // its contact list must be the brute-force one.
    let mut p = Particles {
        pos: vec![
            DVec2::new(1.0, 1.0),
            DVec2::new(2.0, 1.2),
            DVec2::new(1.4, 2.0),
            DVec2::new(6.0, 9.7),
            DVec2::new(6.3, 0.3),
        ],
        diameter: vec![1.0, 1.2, 1.4, 1.0, 1.2],
        species: vec![Species::Small; 5],
        id: vec![0, 1, 2, 3, 4],
    };
    let bx = LeesEdwardsBox::new(L, 0.4);
    let mut list = VerletList::new(Harmonic::default(), SKIN).unwrap();
    list.sort_on_rebuild = false;
    list.prepare(&mut p, &bx, hint_at(0.4)).unwrap();
    let mut f = vec![DVec2::ZERO; p.len()];
    let sums = list
        .compute(&p, &p.pos.clone(), &bx, Request::ALL, &mut f)
        .unwrap();
    let mut fb = vec![DVec2::ZERO; p.len()];
    let brute = BruteForce::new(Harmonic::default())
        .compute(&p, &p.pos, &bx, Request::ALL, &mut fb)
        .unwrap();
    let sorted = |c: &[[u32; 2]]| {
        let mut v: Vec<[u32; 2]> = c
            .iter()
            .map(|&[a, b]| {
                [
                    p.id[a as usize].min(p.id[b as usize]),
                    p.id[a as usize].max(p.id[b as usize]),
                ]
            })
            .collect();
        v.sort_unstable();
        v
    };
    assert!(brute.contacts >= 3, "{}", brute.contacts);
    assert_eq!(sums.contacts, brute.contacts);
    assert_eq!(sorted(&sums.contact_list), sorted(&brute.contact_list));
    for (a, b) in f.iter().zip(&fb) {
        assert!((*a - *b).length() < 1e-12);
    }
}

/// Particle 0 displaced by `a` in y from its build position, at the build
/// strain: the list measures `|D| = a` (a scan) and covers it.
fn displaced_in_y(strain0: f64, a: f64) -> (VerletList<Harmonic>, Particles) {
    let mut p = sparse();
    let mut list = built(&mut p, strain0);
    let mut q = p.clone();
    q.pos[0].y += a;
    let bx = LeesEdwardsBox::new(L, strain0);
    list.prepare(&mut q, &bx, hint_at(strain0)).unwrap();
    assert_eq!((list.rebuilds(), list.displacement_scans()), (1, 1));
    (list, q)
}

/// `q` carried by the host flow through a strain change `dg`: every disk
/// moves by `dg (y - L/2)` in x at its own height, nothing else (a caller
/// bound of 0 on the motion relative to the flow).
fn carried(q: &Particles, dg: f64) -> Particles {
    let mut r = q.clone();
    for p in &mut r.pos {
        p.x += dg * (p.y - 0.5 * L);
    }
    r
}

/// [`displaced_in_y`], then [`carried`] through `dg` and prepared with a
/// caller bound of 0 (nothing moved relative to the flow).
fn displaced_then_carried(strain0: f64, a: f64, dg: f64) -> (VerletList<Harmonic>, Particles) {
    let (mut list, q) = displaced_in_y(strain0, a);
    let mut r = carried(&q, dg);
    let bx = LeesEdwardsBox::new(L, strain0 + dg);
    let hint = StepHint {
        moved_since_prepare: Some(0.0),
        ..hint_at(strain0 + dg)
    };
    list.prepare(&mut r, &bx, hint).unwrap();
    (list, r)
}

#[test]
fn the_bound_grows_with_the_strain_since_the_last_measurement() {
    // A disk displaced by (0, a) from its build position and then carried
    // by the flow through dg has D = (dg a, a) by construction, |D| = a
    // sqrt(1 + dg^2): the caller's bound of 0 on its motion does not mean
    // D stayed put. The list's bound |D| (1 + dg) covers that; one that
    // shrank with dg, |D| / (1 + dg) or |D| (1 - dg), would skip the scan
    // and keep a list that no longer covers. dg = 0.05: the reference
    // criterion is 2 |D| (1.05) + 0.05 d_max, 0.3035 > skin for a = 0.112.
    let (strain0, dg, a): (f64, f64, f64) = (0.3, 0.05, 0.112);
    let true_d = a * (1.0 + dg * dg).sqrt();
    assert!(!reference_covers(true_d, dg));
    assert!(reference_covers(a / (1.0 + dg), dg) && reference_covers(a * (1.0 - dg), dg));
    let (mut list, r) = displaced_then_carried(strain0, a, dg);
    assert_eq!(
        list.displacement_scans(),
        2,
        "the bound must not be trusted"
    );
    assert_eq!(list.rebuilds(), 2, "the true |D| is outside the criterion");
    assert_eq!(
        evaluate(&mut list, &r, &r.pos.clone(), strain0 + dg),
        Ok(())
    );
}

#[test]
fn a_bound_that_proves_coverage_after_a_strain_change_skips_the_scan() {
    // a = 0.1, dg = 0.05: the bound a (1 + dg) = 0.105 gives
    // 2 (0.105)(1.05) + 0.07 = 0.2905 <= skin, so no scan and no rebuild (the
    // true |D| = 0.1001 is inside too). A bound grown by the strain itself
    // rather than by its change, a (1 + |gamma + gamma'|) = 0.165, would
    // scan: the bound is what saves the scan on most steps.
    let (strain0, dg, a) = (0.3, 0.05, 0.1);
    assert!(reference_covers(a * (1.0 + dg), dg));
    assert!(!reference_covers(a * (1.0 + (2.0 * strain0 + dg)), dg));
    let (mut list, r) = displaced_then_carried(strain0, a, dg);
    assert_eq!((list.displacement_scans(), list.rebuilds()), (1, 1));
    assert_eq!(
        evaluate(&mut list, &r, &r.pos.clone(), strain0 + dg),
        Ok(())
    );
}

#[test]
fn a_caller_bound_within_the_rounding_margin_of_the_edge_is_not_trusted() {
    // Right after a build (|D| = 0) a caller bound e is trusted when
    // 2 (e + margin) <= skin at g = 0. The margin is 1e-9 plus 16 ulps of
    // L (1 + |gamma|) (neighbour.rs, "The margin covers rounding"): at
    // gamma = 1e6 the ulps term, 3.6e-8, is the larger. e half a margin
    // below the edge must scan; two margins below, it need not.
    for strain in [0.0, 1e6] {
        let margin = 1e-9 + 16.0 * f64::EPSILON * L * (1.0 + strain);
        for (e, scan) in [
            (0.5 * SKIN - 0.5 * margin, true),
            (0.5 * SKIN - 2.0 * margin, false),
        ] {
            let mut p = sparse();
            let mut list = built(&mut p, strain);
            let bx = LeesEdwardsBox::new(L, strain);
            let hint = StepHint {
                moved_since_prepare: Some(e),
                ..hint_at(strain)
            };
            list.prepare(&mut p, &bx, hint).unwrap();
            assert_eq!(
                list.displacement_scans(),
                u64::from(scan),
                "gamma {strain}, e = skin/2 - {}",
                0.5 * SKIN - e
            );
            assert_eq!(list.rebuilds(), 1);
        }
    }
}

#[test]
fn a_list_is_rebuilt_for_other_particles_or_another_box() {
    // The same list given one more disk, then a larger box: each must be a
    // rebuild (an evaluation of the old list would index the wrong disks or
    // image the wrong box), and the forces must be the brute-force ones.
    let mut p = sparse();
    let mut list = built(&mut p, 0.0);
    p.pos.push(DVec2::new(1.9, 1.3)); // overlaps disk 0
    p.diameter.push(1.0);
    p.species.push(Species::Small);
    p.id.push(4);
    let bx = LeesEdwardsBox::new(L, 0.0);
    list.prepare(&mut p, &bx, hint_at(0.0)).unwrap();
    assert_eq!(list.rebuilds(), 2, "one more disk");
    let mut f = vec![DVec2::ZERO; p.len()];
    list.compute(&p, &p.pos.clone(), &bx, Request::FORCES, &mut f)
        .unwrap();
    let (fb, contacts) = brute_forces(&p, 0.0);
    assert_eq!(contacts, 1);
    for (a, b) in f.iter().zip(&fb) {
        assert!((*a - *b).length() < 1e-12, "{a} vs {b}");
    }
    let big = LeesEdwardsBox::new(1.2 * L, 0.0);
    list.prepare(&mut p, &big, hint_at(0.0)).unwrap();
    assert_eq!(list.rebuilds(), 3, "another box");
}

#[test]
fn the_callers_bound_looks_ahead_to_the_displacement_of_the_step() {
    // As `prepare_looks_ahead_to_the_strain_and_displacement_of_the_step`,
    // but with a caller bound (0: nothing moved), so that the bound, not
    // the scan, decides: the step's displacement ahead is added to it.
    let a_edge = SKIN / 2.0;
    for (ahead, rebuild) in [(a_edge * (1.0 - EPS), false), (a_edge * (1.0 + EPS), true)] {
        let mut p = sparse();
        let mut list = built(&mut p, 0.3);
        let bx = LeesEdwardsBox::new(L, 0.3);
        let hint = StepHint {
            displacement_ahead: ahead,
            moved_since_prepare: Some(0.0),
            ..hint_at(0.3)
        };
        list.prepare(&mut p, &bx, hint).unwrap();
        assert_eq!(list.rebuilds() == 2, rebuild, "displacement ahead {ahead}");
    }
}
