//! Pair laws: the interaction between two disks as a function of their
//! centre distance `r` and contact distance `d_ij = (d_i + d_j)/2`.

/// A central, short-ranged pair interaction.
///
/// Implementations give the potential `V(r)` and the repulsive force magnitude
/// `F(r) = -dV/dr` along `n_ij = (r_i - r_j)/r`; the force on `i` is
/// `F(r) n_ij`. Pairs with `r >= cutoff(d_ij)` do not interact.
pub trait PairLaw: Send + Sync {
    /// Interaction range for a pair with contact distance `d_ij`.
    fn cutoff(&self, d_ij: f64) -> f64;
    /// Force magnitude `F(r) = -dV/dr` (positive = repulsive) for `r < cutoff`.
    fn force(&self, r: f64, d_ij: f64) -> f64;
    /// Potential energy `V(r)` for `r < cutoff`.
    fn energy(&self, r: f64, d_ij: f64) -> f64;
}

/// One-sided harmonic contact (docs/model.md, "Particles and box"):
/// `V(r) = (k_e/2) (1 - r/d_ij)^2`, `F(r) = (k_e/d_ij) (1 - r/d_ij)` for
/// `r < d_ij`, zero beyond.
///
/// ```
/// use jam_core::{Harmonic, PairLaw};
/// let law = Harmonic::default();
/// // Half-overlapping small disks: V = 1/2 (1/2)^2, F = 1/2.
/// assert_eq!(law.energy(0.5, 1.0), 0.125);
/// assert_eq!(law.force(0.5, 1.0), 0.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Harmonic {
    /// Contact stiffness `k_e` (energy unit; default 1).
    pub k_e: f64,
}

impl Default for Harmonic {
    fn default() -> Self {
        Self { k_e: 1.0 }
    }
}

impl PairLaw for Harmonic {
    #[inline]
    fn cutoff(&self, d_ij: f64) -> f64 {
        d_ij
    }

    #[inline]
    fn force(&self, r: f64, d_ij: f64) -> f64 {
        self.k_e / d_ij * (1.0 - r / d_ij)
    }

    #[inline]
    fn energy(&self, r: f64, d_ij: f64) -> f64 {
        let overlap = 1.0 - r / d_ij;
        0.5 * self.k_e * overlap * overlap
    }
}
