//! Rattler removal on hand-built contact networks, a large cascading network,
//! bad input, and random graphs against a naive reference.
#![allow(clippy::unwrap_used)]

use jam_observables::blocking::StatsError;
use jam_observables::rattlers::{RattlerAnalysis, remove_rattlers};
use proptest::prelude::*;

/// K4 on particles 0..4: every particle touches the other three.
const K4: [[u32; 2]; 6] = [[0, 1], [0, 2], [0, 3], [1, 2], [1, 3], [2, 3]];

fn rattlers_of(r: &RattlerAnalysis) -> Vec<usize> {
    (0..r.rattler.len()).filter(|&i| r.rattler[i]).collect()
}

fn degree(n: usize, contacts: &[[u32; 2]]) -> Vec<usize> {
    let mut d = vec![0; n];
    for &[i, j] in contacts {
        d[i as usize] += 1;
        d[j as usize] += 1;
    }
    d
}

/// Reference: full passes, each removing every particle with fewer than 3
/// contacts among the particles left, until a pass removes none.
fn naive(n: usize, contacts: &[[u32; 2]]) -> Vec<bool> {
    let mut removed = vec![false; n];
    loop {
        let mut d = vec![0; n];
        for &[i, j] in contacts {
            let (i, j) = (i as usize, j as usize);
            if !removed[i] && !removed[j] {
                d[i] += 1;
                d[j] += 1;
            }
        }
        let mut changed = false;
        for p in 0..n {
            if !removed[p] && d[p] < 3 {
                removed[p] = true;
                changed = true;
            }
        }
        if !changed {
            return removed;
        }
    }
}

#[test]
fn rigid_k4_keeps_everyone() {
    let r = remove_rattlers(4, &K4).unwrap();
    assert_eq!(r.rattler, vec![false; 4]);
    assert_eq!((r.n_rattlers, r.n_remaining), (0, 4));
    assert_eq!((r.n_contacts, r.contacts_remaining), (6, 6));
    assert_eq!(r.z, 3.0);
    assert_eq!(r.z_nr, 3.0);
}

#[test]
fn triangulated_hexagon_keeps_everyone() {
    // Centre 0 and ring 1..=6: spokes plus ring edges; ring particles have
    // exactly 3 contacts, the centre 6.
    let mut contacts = Vec::new();
    for k in 1..=6_u32 {
        contacts.push([0, k]);
        contacts.push([k, k % 6 + 1]);
    }
    let r = remove_rattlers(7, &contacts).unwrap();
    assert_eq!(r.n_rattlers, 0);
    assert_eq!(r.contacts_remaining, 12);
    assert_eq!(r.z, 24.0 / 7.0);
    assert_eq!(r.z_nr, r.z);
}

#[test]
fn particle_with_two_contacts_is_removed() {
    // K4 plus particle 4 touching 0 and 1; plus particle 5 with one contact.
    let mut contacts = K4.to_vec();
    contacts.extend([[4, 0], [1, 4], [5, 2]]);
    let r = remove_rattlers(6, &contacts).unwrap();
    assert_eq!(rattlers_of(&r), vec![4, 5]);
    assert_eq!((r.n_rattlers, r.n_remaining), (2, 4));
    assert_eq!((r.n_contacts, r.contacts_remaining), (9, 6));
    assert_eq!(r.z, 3.0); // 2 * 9 / 6
    assert_eq!(r.z_nr, 3.0); // 2 * 6 / 4
}

#[test]
fn isolated_particle_is_a_rattler() {
    let r = remove_rattlers(5, &K4).unwrap();
    assert_eq!(rattlers_of(&r), vec![4]);
    assert_eq!(r.z, 12.0 / 5.0);
    assert_eq!(r.z_nr, 3.0);
}

#[test]
fn removal_cascades_along_a_hanging_chain() {
    // K4 plus a chain 4-5-6 hanging off it. Particles 4 and 5 start with 3
    // contacts each; only 6 (2 contacts) falls in the first pass, then 5,
    // then 4.
    let mut contacts = K4.to_vec();
    contacts.extend([[4, 0], [4, 1], [4, 5], [5, 2], [5, 6], [6, 3]]);
    let d = degree(7, &contacts);
    assert_eq!(&d[4..], &[3, 3, 2]);
    let r = remove_rattlers(7, &contacts).unwrap();
    assert_eq!(rattlers_of(&r), vec![4, 5, 6]);
    assert_eq!(r.contacts_remaining, 6);
    assert_eq!(r.z_nr, 3.0);
    assert_eq!(r.rattler, naive(7, &contacts));
}

/// A triangulated strip a_k = 2k, b_k = 2k + 1 (k = 0..m): rungs a_k-b_k,
/// rails a_k-a_{k+1}, b_k-b_{k+1}, diagonals a_k-b_{k+1}. Interior particles
/// have 4 contacts, but the free end has 2, so the whole strip peels.
fn strip(m: u32, offset: u32) -> Vec<[u32; 2]> {
    let (a, b) = (|k: u32| offset + 2 * k, |k: u32| offset + 2 * k + 1);
    let mut c = Vec::new();
    for k in 0..m {
        c.push([a(k), b(k)]);
        if k + 1 < m {
            c.extend([[a(k), a(k + 1)], [b(k), b(k + 1)], [a(k), b(k + 1)]]);
        }
    }
    c
}

#[test]
fn strip_hanging_off_rigid_cluster_peels_away() {
    // Strip particles 4..24 (m = 10) attached at its first pair to K4:
    // a_0 = 4 touches 0 and 1, b_0 = 5 touches 1 and 2. After the strip
    // peels from its free end, a_0 and b_0 keep 3 contacts each
    // (K4 twice + each other) and stay.
    let m = 10;
    let mut contacts = K4.to_vec();
    contacts.extend(strip(m, 4));
    contacts.extend([[4, 0], [4, 1], [5, 1], [5, 2]]);
    let n = 4 + 2 * m as usize;
    let r = remove_rattlers(n, &contacts).unwrap();
    assert_eq!(rattlers_of(&r), (6..n).collect::<Vec<_>>());
    assert_eq!(r.n_remaining, 6);
    assert_eq!(r.contacts_remaining, 6 + 4 + 1); // K4, attachments, rung a_0-b_0
    assert_eq!(r.z_nr, 2.0 * 11.0 / 6.0);
    assert_eq!(r.rattler, naive(n, &contacts));
}

#[test]
fn long_cascade_at_full_size_is_fast() {
    // N = 2^21: the whole strip peels one pair at a time, about N/2 rounds
    // of a naive round-by-round algorithm (each a pass over all N
    // particles: ~N^2/2 = 2.2e12 operations, hours), but one queue pass
    // here (~8N operations, well under a second on one shared core).
    let n = 1 << 21;
    let contacts = strip(n as u32 / 2, 0);
    let t = std::time::Instant::now();
    let r = remove_rattlers(n, &contacts).unwrap();
    let elapsed = t.elapsed();
    assert_eq!(r.n_rattlers, n);
    assert_eq!(r.contacts_remaining, 0);
    assert_eq!(r.z_nr, 0.0);
    approx::assert_relative_eq!(r.z, 2.0 * contacts.len() as f64 / n as f64);
    // Not a speed test: the whole test takes 0.4 s on a 2-core machine at
    // load 12; the bound sits ~700 times above that and far below the
    // naive algorithm (2.2e12 operations: over ten minutes at 3e9/s), so it
    // fails only on a hang or on a peel that is quadratic in N.
    assert!(
        elapsed.as_secs_f64() < 300.0,
        "took {elapsed:?}: a hang, or a peel quadratic in N"
    );
}

#[test]
fn no_contacts_means_all_rattlers() {
    let r = remove_rattlers(10, &[]).unwrap();
    assert_eq!(r.rattler, vec![true; 10]);
    assert_eq!(
        (r.n_rattlers, r.n_remaining, r.contacts_remaining),
        (10, 0, 0)
    );
    assert_eq!((r.z, r.z_nr), (0.0, 0.0));

    let r = remove_rattlers(0, &[]).unwrap();
    assert!(r.rattler.is_empty());
    assert_eq!((r.z, r.z_nr), (0.0, 0.0));
}

#[test]
fn duplicate_pairs_count_as_separate_contacts() {
    // In a tiny periodic box one pair can touch through several images.
    let r = remove_rattlers(2, &[[0, 1], [1, 0], [0, 1]]).unwrap();
    assert_eq!(r.n_rattlers, 0);
    assert_eq!(r.contacts_remaining, 3);
    assert_eq!(r.z_nr, 3.0);
    // Two images only: both are rattlers.
    let r = remove_rattlers(2, &[[0, 1], [0, 1]]).unwrap();
    assert_eq!(r.n_rattlers, 2);
}

#[test]
fn bad_contacts_are_errors() {
    let err = remove_rattlers(4, &[[0, 1], [2, 4]]).unwrap_err();
    assert_eq!(
        err,
        StatsError::ContactOutOfRange {
            index: 1,
            i: 2,
            j: 4,
            n: 4
        }
    );
    assert!(err.to_string().contains("contact 1"), "{err}");
    assert!(matches!(
        remove_rattlers(4, &[[u32::MAX, 0]]),
        Err(StatsError::ContactOutOfRange { index: 0, .. })
    ));
    assert!(matches!(
        remove_rattlers(0, &[[0, 1]]),
        Err(StatsError::ContactOutOfRange { .. })
    ));
    assert_eq!(
        remove_rattlers(4, &[[0, 1], [1, 2], [3, 3]]),
        Err(StatsError::SelfContact {
            index: 2,
            particle: 3
        })
    );
}

/// Random contact lists (duplicates allowed) on up to 40 particles, dense
/// enough that the 3-core is often non-empty.
fn graph() -> impl Strategy<Value = (usize, Vec<[u32; 2]>)> {
    (1_usize..40).prop_flat_map(|n| {
        let pair = (0..n as u32, 0..n as u32)
            .prop_filter("no self-contact", |(i, j)| i != j)
            .prop_map(|(i, j)| [i, j]);
        let pairs = if n >= 2 {
            proptest::collection::vec(pair, 0..4 * n).boxed()
        } else {
            Just(Vec::new()).boxed()
        };
        (Just(n), pairs)
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    #[test]
    fn matches_naive_reference((n, contacts) in graph()) {
        let r = remove_rattlers(n, &contacts).unwrap();
        prop_assert_eq!(&r.rattler, &naive(n, &contacts));

        // Bookkeeping.
        prop_assert_eq!(r.n_rattlers, r.rattler.iter().filter(|&&x| x).count());
        prop_assert_eq!(r.n_rattlers + r.n_remaining, n);
        let kept: Vec<[u32; 2]> = contacts
            .iter()
            .copied()
            .filter(|&[i, j]| !r.rattler[i as usize] && !r.rattler[j as usize])
            .collect();
        prop_assert_eq!(r.contacts_remaining, kept.len());
        prop_assert_eq!(r.z, 2.0 * contacts.len() as f64 / n as f64);
        let z_nr = if r.n_remaining == 0 { 0.0 } else { 2.0 * kept.len() as f64 / r.n_remaining as f64 };
        prop_assert_eq!(r.z_nr, z_nr);
        // Every survivor has >= 3 contacts among survivors.
        let d = degree(n, &kept);
        for (p, &dp) in d.iter().enumerate() {
            prop_assert!(r.rattler[p] || dp >= 3);
        }
        // Order of the contact list and of each pair does not matter.
        let mut shuffled: Vec<[u32; 2]> = contacts.iter().rev().map(|&[i, j]| [j, i]).collect();
        shuffled.rotate_left(contacts.len() / 3);
        prop_assert_eq!(remove_rattlers(n, &shuffled).unwrap().rattler, r.rattler);
    }
}
