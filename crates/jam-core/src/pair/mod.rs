//! Pair laws: the interaction between two disks as a function of their
//! centre distance `r` and contact distance `d_ij = (d_i + d_j)/2`
//! (docs/model.md, "Contact law"). One law per file: [`harmonic`] is the
//! model's; a law written outside jam implements [`PairLaw`] the same way
//! and runs in the same kernels at the same speed (`examples/custom_pair_law.rs`,
//! `cargo bench --bench step -- custom_law`).

pub mod harmonic;

pub use harmonic::Harmonic;

/// Contact distance `d_ij = (d_i + d_j)/2` of two disks of diameters `d_i`,
/// `d_j` (docs/model.md, "Contact law"): every force path computes it here,
/// so the class table and the generic loops see the same bits.
///
/// ```
/// assert_eq!(jam_core::pair::contact_distance(1.0, 1.4), 1.2);
/// ```
#[inline(always)]
pub fn contact_distance(d_i: f64, d_j: f64) -> f64 {
    0.5 * (d_i + d_j)
}

/// Per-law constants for one pair of diameter classes, computed once per
/// neighbour build by [`PairLaw::constants`] and handed to
/// [`PairLaw::force_over_r`] in the hot loop (the harmonic law keeps
/// `k_e/d_ij` and `1/d_ij` here, so its loop makes no division by `d_ij`).
pub type PairConstants = [f64; 2];

/// A central, short-ranged pair interaction.
///
/// Implementations give the potential `V(r)` and the repulsive force
/// magnitude `F(r) = -dV/dr` along `n_ij = (r_i - r_j)/r`; the force on `i`
/// is `F(r) n_ij`. Pairs with `r >= cutoff(d_ij)` do not interact.
///
/// The neighbour list's hot loop (for at most two distinct diameters, as in
/// the bidisperse model) evaluates [`force_over_r`](Self::force_over_r)
/// with the [`constants`](Self::constants) of the pair's classes. The
/// defaults derive both from [`force`](Self::force), so a law needs only
/// the three required methods; overriding the two gives the law the
/// harmonic law's speed (one square root and one division per pair).
pub trait PairLaw: Send + Sync {
    /// Interaction range for a pair with contact distance `d_ij`.
    fn cutoff(&self, d_ij: f64) -> f64;
    /// Force magnitude `F(r) = -dV/dr` (positive = repulsive) for `r < cutoff`.
    fn force(&self, r: f64, d_ij: f64) -> f64;
    /// Potential energy `V(r)` for `r < cutoff`.
    fn energy(&self, r: f64, d_ij: f64) -> f64;

    /// The name a run records for this law (in `run.json` and checkpoints),
    /// so that a run is never resumed with another law. Default: the type's
    /// name; a law with parameters should name them.
    fn name(&self) -> String {
        std::any::type_name::<Self>().to_string()
    }

    /// Constants of pairs with contact distance `d_ij`, for
    /// [`force_over_r`](Self::force_over_r) (default: none).
    #[inline]
    fn constants(&self, d_ij: f64) -> PairConstants {
        let _ = d_ij;
        [0.0; 2]
    }

    /// `F(r)/r` at `r^2 = r2`, `1/r = inv_r` for a pair of contact distance
    /// `d_ij` and constants `c = constants(d_ij)`: the force on `i` is this
    /// times `r_i - r_j`.
    ///
    /// The hot loop calls it for every listed pair, in contact or not, and
    /// discards the value beyond the cutoff: there it may be anything (NaN
    /// included) but must not panic. At coincident centres (`inv_r`
    /// infinite) the kernel detects the non-finite force and applies the
    /// coincident-centre rule of docs/model.md instead.
    ///
    /// Default: `force(r, d_ij) / r` with `r = sqrt(r2)`.
    #[inline]
    fn force_over_r(&self, r2: f64, inv_r: f64, d_ij: f64, c: &PairConstants) -> f64 {
        let _ = (inv_r, c);
        let r = r2.sqrt();
        self.force(r, d_ij) / r
    }
}
