//! The blocking levels and the three plateau rules of `block_average`
//! against a reference written here from the documentation alone: block
//! means by direct summation over windows of `2^k` samples (not by the
//! pairwise recursion), `e_k = sqrt(sum (m_b - m)^2 / (n_b (n_b - 1)))`,
//! `u_k = e_k / sqrt(2 (n_b - 1))`, and the rule: the smallest `k` with
//! (1) `n_b >= 8`, (2) `2^k >= 8 tau_k`, (3) `e_j <= e_k + 2 u_j` for every
//! higher level `j` with `n_b >= 8`; without one the largest level with
//! `n_b >= 4`, flagged as no plateau.
#![allow(clippy::unwrap_used)]

use jam_observables::blocking::{
    MIN_FALLBACK_BLOCKS, MIN_PLATEAU_BLOCKS, PLATEAU_BLOCKS_PER_TAU, block_average,
};

/// Uniform in [-0.5, 0.5) from a hash of `k` (splitmix64).
fn uniform(k: u64) -> f64 {
    let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 31;
    (z >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
}

/// `(block_size, n_blocks, e, u)` per level, by direct summation.
fn reference_levels(s: &[f64]) -> Vec<(usize, usize, f64, f64)> {
    let n = s.len();
    let mut out = Vec::new();
    let mut k = 0;
    while n >> k >= 2 {
        let bs = 1 << k;
        let nb = n >> k;
        let means: Vec<f64> = (0..nb)
            .map(|b| s[b * bs..(b + 1) * bs].iter().sum::<f64>() / bs as f64)
            .collect();
        let m = means.iter().sum::<f64>() / nb as f64;
        let ss: f64 = means.iter().map(|x| (x - m) * (x - m)).sum();
        let e = (ss / (nb * (nb - 1)) as f64).sqrt();
        out.push((bs, nb, e, e / (2.0 * (nb - 1) as f64).sqrt()));
        k += 1;
    }
    out
}

/// The documented rule; `rule3 = false` leaves out rule 3 (to show that a
/// case exercises it).
fn reference_choice(levels: &[(usize, usize, f64, f64)], rule3: bool) -> Option<usize> {
    let e0 = levels[0].2;
    let trusted = levels.iter().take_while(|l| l.1 >= 8).count();
    (0..trusted).find(|&k| {
        let (bs, _, e, _) = levels[k];
        let tau = 0.5 * (e / e0).powi(2);
        bs as f64 >= 8.0 * tau
            && (!rule3 || levels[k + 1..trusted].iter().all(|h| h.2 <= e + 2.0 * h.3))
    })
}

/// Check every level and the choice against the reference; returns the
/// reference choice.
fn check(s: &[f64]) -> Option<usize> {
    assert_eq!(MIN_PLATEAU_BLOCKS, 8);
    assert_eq!(PLATEAU_BLOCKS_PER_TAU, 8.0);
    assert_eq!(MIN_FALLBACK_BLOCKS, 4);
    let est = block_average(s).unwrap();
    let refl = reference_levels(s);
    assert_eq!(est.levels.len(), refl.len());
    for (l, r) in est.levels.iter().zip(&refl) {
        assert_eq!((l.block_size, l.n_blocks), (r.0, r.1));
        assert!((l.std_error / r.2 - 1.0).abs() < 1e-9, "{l:?} vs {r:?}");
        assert!((l.std_error_uncertainty / r.3 - 1.0).abs() < 1e-9);
    }
    let n = s.len() as f64;
    let mean = s.iter().sum::<f64>() / n;
    assert!((est.mean - mean).abs() < 1e-12 * mean.abs().max(1.0));
    let var = s.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0);
    assert!((est.naive_std_error / (var / n).sqrt() - 1.0).abs() < 1e-9);
    let choice = reference_choice(&refl, true);
    let k = match choice {
        Some(k) => {
            assert!(est.plateau);
            k
        }
        None => {
            assert!(!est.plateau);
            assert!(est.warning().is_some());
            refl.iter().rposition(|l| l.1 >= 4).unwrap()
        }
    };
    assert_eq!(est.chosen_level, k);
    assert_eq!(est.std_error, est.levels[k].std_error);
    let tau = 0.5 * (refl[k].2 / refl[0].2).powi(2);
    assert!((est.tau_int / tau - 1.0).abs() < 1e-9);
    assert!((est.independent_blocks / (n / (2.0 * tau)) - 1.0).abs() < 1e-9);
    assert_eq!(est.measurement().error, est.std_error);
    choice
}

#[test]
fn white_noise_plateaus_as_soon_as_rule_two_allows() {
    let s: Vec<f64> = (0..4096).map(uniform).collect();
    let k = check(&s).unwrap();
    // Rule 2 with tau_k = 1/2 needs blocks of at least 8 * 1/2 = 4 samples
    // (level 2); the scatter of tau_k (about 10% at 1000 blocks) may push it
    // one level further, never more for independent samples.
    assert!((2..=3).contains(&k), "{k}");
}

#[test]
fn rule_three_moves_the_plateau_past_a_slow_component() {
    // White noise plus a slow square wave (+-0.05, period 256): the levels
    // below the wave's half period pass rules 1 and 2 (the white noise
    // dominates e_k at small k), but higher levels, where the wave's block
    // means no longer average out, lie significantly above them.
    let s: Vec<f64> = (0..4096u64)
        .map(|t| uniform(t) + if (t / 128) % 2 == 0 { 0.05 } else { -0.05 })
        .collect();
    let refl = reference_levels(&s);
    let without = reference_choice(&refl, false).unwrap();
    let with = check(&s).unwrap();
    assert!(
        with > without,
        "rule 3 must matter here: {with} vs {without}"
    );
    assert_eq!(with, 6);
}

#[test]
fn runs_of_equal_values_give_the_run_length() {
    // 512 runs of 16 equal samples: independent blocks from size 16 on.
    let s: Vec<f64> = (0..16 * 512).map(|t| uniform(t / 16)).collect();
    let k = check(&s).unwrap();
    assert!(k >= 4, "{k}");
}

#[test]
fn too_short_a_series_falls_back_without_a_plateau() {
    // 16 runs of 64: at most 8 blocks of 64 exist, whose tau_k is about 32,
    // so rule 2 needs blocks of 256: no level qualifies.
    let s: Vec<f64> = (0..64 * 16).map(|t| uniform(t / 64)).collect();
    assert_eq!(check(&s), None);
    let est = block_average(&s).unwrap();
    // The largest level with at least 4 blocks: 4 blocks of 256.
    assert_eq!(est.levels[est.chosen_level].n_blocks, 4);
}

#[test]
fn a_level_with_seven_blocks_is_not_trusted() {
    // n = 60: levels of 60, 30, 15, 7, 3 blocks. Runs of 8 make the levels
    // of 1, 2 and 4 fail rule 2; the level of 8 has 7 blocks (rule 1), so
    // there is no plateau even though its blocks are independent.
    let s: Vec<f64> = (0..60).map(|t| uniform(t / 8)).collect();
    assert_eq!(check(&s), None);
    let est = block_average(&s).unwrap();
    // The fallback: the largest level with at least 4 blocks (7 blocks of 8).
    assert_eq!(est.chosen_level, 3);
    assert_eq!(est.levels[3].n_blocks, 7);
    assert_eq!(est.levels.len(), 5);
}

#[test]
fn odd_lengths_drop_the_trailing_samples_per_level() {
    for n in [5usize, 7, 33, 1001] {
        let s: Vec<f64> = (0..n as u64).map(|t| uniform(t + 7)).collect();
        check(&s);
    }
}

#[test]
fn scale_does_not_change_the_rule() {
    let s: Vec<f64> = (0..2048).map(|t| uniform(t / 4)).collect();
    let k = check(&s);
    for f in [1e-200, 1e200] {
        let t: Vec<f64> = s.iter().map(|x| x * f).collect();
        let est = block_average(&t).unwrap();
        assert_eq!(Some(est.chosen_level), k);
        assert!((est.std_error / (f * block_average(&s).unwrap().std_error) - 1.0).abs() < 1e-9);
    }
}

#[test]
fn anticorrelated_samples_plateau_where_the_pairs_cancel() {
    // x_t = (-1)^t + small noise: e_0 is large, and pair means cancel the
    // alternation, so level 1 already passes rule 2 (tau_1 << 1/4). Rule 3
    // compares only higher levels: the large e_0 below must not count.
    let s: Vec<f64> = (0..4096u64)
        .map(|t| if t % 2 == 0 { 1.0 } else { -1.0 } + 0.01 * uniform(t))
        .collect();
    let k = check(&s).unwrap();
    assert_eq!(k, 1);
    let est = block_average(&s).unwrap();
    assert!(est.tau_int < 0.01, "{}", est.tau_int);
}

#[test]
fn a_constant_series_has_every_level_at_zero_error() {
    // 0 too: its scale max |x| is 0, so only the constant path can take it
    // (x / scale would be NaN).
    for (n, c) in [4usize, 7, 100, 1024]
        .into_iter()
        .flat_map(|n| [(n, 3.25), (n, 0.0)])
    {
        let est = block_average(&vec![c; n]).unwrap();
        let refl = reference_levels(&vec![c; n]);
        assert_eq!(est.levels.len(), refl.len());
        for (l, r) in est.levels.iter().zip(&refl) {
            assert_eq!((l.block_size, l.n_blocks), (r.0, r.1), "n {n}");
            assert_eq!((l.std_error, l.std_error_uncertainty), (0.0, 0.0));
        }
        assert_eq!(est.mean, c);
        assert_eq!((est.std_error, est.naive_std_error), (0.0, 0.0));
        assert_eq!(est.tau_int, 0.5);
        assert_eq!(est.independent_blocks, n as f64);
        assert!(est.plateau);
        assert_eq!(est.chosen_level, 0);
        assert_eq!(est.warning(), None);
    }
}

#[test]
fn the_mean_is_corrected_to_the_last_ulp() {
    // 1 and three 2^-53, twice: the exact mean is 1/4 + 3 2^-55, whose
    // nearest double is 1/4 + 2^-53 (computed here once, exactly rounded).
    // A single pass sum / n loses the small terms and gives 1/4; the
    // second pass over the deviations brings the mean back to the nearest
    // double.
    let t = 2f64.powi(-53);
    let s = [1.0, t, t, t, 1.0, t, t, t];
    let exact = 0.25 + 3.0 * 2f64.powi(-55);
    assert_eq!(exact, 0.25 + t);
    assert_eq!(s.iter().sum::<f64>() / 8.0, 0.25, "the single pass is off");
    assert_eq!(block_average(&s).unwrap().mean, exact);
}
