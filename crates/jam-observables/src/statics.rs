//! Static observables of one configuration from one force evaluation (docs/model.md, "Observables").

use jam_core::{PairSums, Request};

use crate::error::StatsError;
use crate::rattlers::remove_rattlers;

/// The force-evaluation request that [`Statics::from_sums`] needs.
pub const STATICS_REQUEST: Request = Request::ALL;

/// Pressure tensor, pressure, shear stress, energy and contact numbers of one
/// configuration.
///
/// ```
/// use jam_core::{Bidisperse, BruteForce, ForceField, Harmonic};
/// use jam_observables::{Statics, STATICS_REQUEST};
/// use glam::DVec2;
/// let (p, bx) = Bidisperse::new(200, 0.9).seed(1).build().unwrap();
/// let mut f = vec![DVec2::ZERO; p.len()];
/// let sums = BruteForce::new(Harmonic::default())
///     .compute(&p, &p.pos, &bx, STATICS_REQUEST, &mut f).unwrap();
/// let s = Statics::from_sums(&sums, p.len(), bx.area()).unwrap();
/// assert!(s.pressure > 0.0 && s.z > 0.0);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Statics {
    /// Elastic pressure tensor `P_ab = (1/L^2) sum_{i<j} (r_ij)_a (F_ij)_b`,
    /// indexed `[a][b]`, 0 = x, 1 = y (units `k_e / d_s^2`).
    pub pressure_tensor: [[f64; 2]; 2],
    /// Pressure `p = (P_xx + P_yy)/2`.
    pub pressure: f64,
    /// Shear stress `sigma = -P_xy` (positive for `gammadot > 0` in steady state).
    pub shear_stress: f64,
    /// Energy per particle `E = U/N` (units of `k_e`).
    pub energy: f64,
    /// Contact number `z = 2 N_c / N`.
    pub z: f64,
    /// Rattler-free contact number `z_nr = 2 N_c' / N'` (0 when none remain).
    pub z_nr: f64,
    /// Number of rattlers `N - N'`.
    pub rattlers: usize,
    /// Number of contacts `N_c`.
    pub contacts: u64,
}

impl Statics {
    /// Observables from the pair sums of one evaluation asked with
    /// [`STATICS_REQUEST`], for `n` particles in a box of area `area = L^2`.
    ///
    /// # Errors
    /// [`StatsError::NonFiniteInput`] when `n = 0` or the area is not positive
    /// and finite; a rattler error when the contact list does not fit `n`.
    pub fn from_sums(sums: &PairSums, n: usize, area: f64) -> Result<Self, StatsError> {
        if n == 0 {
            return Err(StatsError::NonFiniteInput {
                what: "particle count (statics need N > 0)",
                value: 0.0,
            });
        }
        if !(area.is_finite() && area > 0.0) {
            return Err(StatsError::NonFiniteInput {
                what: "box area (must be finite and > 0)",
                value: area,
            });
        }
        let p = [
            [sums.virial[0][0] / area, sums.virial[0][1] / area],
            [sums.virial[1][0] / area, sums.virial[1][1] / area],
        ];
        let rattlers = remove_rattlers(n, &sums.contact_list)?;
        Ok(Self {
            pressure_tensor: p,
            pressure: 0.5 * (p[0][0] + p[1][1]),
            shear_stress: -p[0][1],
            energy: sums.energy / n as f64,
            z: 2.0 * sums.contacts as f64 / n as f64,
            z_nr: rattlers.z_nr,
            rattlers: rattlers.n_rattlers,
            contacts: sums.contacts,
        })
    }
}
