//! The one-sided harmonic contact of the Durian bubble model
//! (docs/model.md, "Contact law").

use super::{PairConstants, PairLaw};

/// One-sided harmonic contact (docs/model.md, "Contact law"):
/// `V(r) = (k_e/2) (1 - r/d_ij)^2`, `F(r) = (k_e/d_ij) (1 - r/d_ij)` for
/// `r < d_ij`, zero beyond.
///
/// ```
/// use jam_core::{Harmonic, PairLaw};
/// let law = Harmonic::default();
/// // Half-overlapping small disks: V = 1/2 (1/2)^2, F = 1/2.
/// assert_eq!(law.energy(0.5, 1.0), 0.125);
/// assert_eq!(law.force(0.5, 1.0), 0.5);
/// // The hot loop's form: F/r = (k_e/d_ij) (1/r - 1/d_ij).
/// let c = law.constants(1.0);
/// assert_eq!(law.force_over_r(0.25, 2.0, 1.0, &c), 1.0);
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

    /// `harmonic` (with `k_e` when it is not 1).
    fn name(&self) -> String {
        if self.k_e == 1.0 {
            "harmonic".into()
        } else {
            format!("harmonic(k_e={})", self.k_e)
        }
    }

    /// `[k_e/d_ij, 1/d_ij]` (`k_e/d_ij` as `force(0, d_ij)`).
    #[inline]
    fn constants(&self, d_ij: f64) -> PairConstants {
        [self.force(0.0, d_ij), 1.0 / d_ij]
    }

    /// `F/r = (k_e/d_ij) (1/r - 1/d_ij)`: one multiply and one subtract
    /// once `1/r` is known.
    #[inline(always)]
    fn force_over_r(&self, _r2: f64, inv_r: f64, _d_ij: f64, c: &PairConstants) -> f64 {
        c[0] * (inv_r - c[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `F = -dV/dr` by central differences, and the hot loop's form
    /// against `F/r`, over the overlap range of both pair classes.
    #[test]
    fn force_is_minus_the_derivative_of_the_energy_and_the_fast_form_agrees() {
        let law = Harmonic { k_e: 1.7 };
        for d_ij in [1.0, 1.2, 1.4] {
            let c = law.constants(d_ij);
            for k in 1..20 {
                let r = d_ij * f64::from(k) / 20.0;
                let h = 1e-6;
                let fd = -(law.energy(r + h, d_ij) - law.energy(r - h, d_ij)) / (2.0 * h);
                assert!((law.force(r, d_ij) - fd).abs() < 1e-8, "r {r} d {d_ij}");
                let fast = law.force_over_r(r * r, 1.0 / r, d_ij, &c);
                assert!((fast - law.force(r, d_ij) / r).abs() < 1e-12 * (1.0 + fast.abs()));
            }
            // Contact: zero force and energy at r = d_ij, the cutoff.
            assert_eq!(law.cutoff(d_ij), d_ij);
            assert_eq!(law.force(d_ij, d_ij), 0.0);
            assert_eq!(law.energy(d_ij, d_ij), 0.0);
        }
    }
}
