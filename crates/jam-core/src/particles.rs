//! Particles and the bidisperse random packing of docs/model.md ("Particles and box").

use glam::DVec2;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use rayon::prelude::*;

use crate::error::CoreError;
use crate::geometry::{LeesEdwardsBox, wrap_coordinate};
use crate::reduce::PAR_MIN;

/// Particle species of the bidisperse mixture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[repr(u8)]
pub enum Species {
    /// Small disk, diameter 1 (written `type` = `small`, `type_id` = 0 in
    /// extended XYZ; docs/model.md, "Extended XYZ").
    Small = 0,
    /// Big disk, diameter `ratio` (written `type` = `big`, `type_id` = 1).
    Big = 1,
}

impl Species {
    /// The name written in extended XYZ's `type` column: `small` or `big`,
    /// words that no tool reads as a chemical element (ASE reads only its
    /// `species` column as elements, and `S`/`B` became sulfur and boron;
    /// OVITO gives element presets to type names such as `S` and `B`).
    pub fn name(self) -> &'static str {
        match self {
            Species::Small => "small",
            Species::Big => "big",
        }
    }
}

/// Per-particle data as plain, equally long vectors (structure of arrays).
///
/// The memory order may change (neighbour lists sort particles into cell order
/// for locality); `id` is the stable identity `0..N-1` that survives any
/// reordering, small particles first.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Particles {
    /// Centre positions. Wrapped into `[0, L)^2` whenever they are reported;
    /// a stepper may keep them unwrapped between neighbour-list rebuilds.
    pub pos: Vec<DVec2>,
    /// Diameters `d_i` (units of the small diameter).
    pub diameter: Vec<f64>,
    /// Species of each particle.
    pub species: Vec<Species>,
    /// Stable particle ids.
    pub id: Vec<u32>,
}

impl Particles {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// `true` when there are no particles.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Check that every per-particle vector has the same length and every
    /// value is finite (diameters positive).
    pub fn validate(&self) -> Result<(), CoreError> {
        let n = self.pos.len();
        if self.diameter.len() != n || self.species.len() != n || self.id.len() != n {
            return Err(CoreError::Inconsistent(format!(
                "pos {}, diameter {}, species {}, id {}",
                n,
                self.diameter.len(),
                self.species.len(),
                self.id.len()
            )));
        }
        // A parallel, branch-free check over plain chunks (a rebuild runs
        // it), then the serial scan for the first offender only on failure
        // (rayon's `position_first` checks a shared flag per item: it took
        // 10% of a rebuild).
        let pos_ok = |p: &DVec2| p.is_finite();
        let diameter_ok = |d: &f64| d.is_finite() && *d > 0.0;
        if !self
            .pos
            .par_chunks(PAR_MIN)
            .all(|c| c.iter().fold(true, |ok, p| ok & pos_ok(p)))
            && let Some(i) = self.pos.iter().position(|p| !pos_ok(p))
        {
            return Err(CoreError::Inconsistent(format!(
                "particle at index {i} has a non-finite position"
            )));
        }
        if !self
            .diameter
            .par_chunks(PAR_MIN)
            .all(|c| c.iter().fold(true, |ok, d| ok & diameter_ok(d)))
            && let Some(i) = self.diameter.iter().position(|d| !diameter_ok(d))
        {
            return Err(CoreError::Inconsistent(format!(
                "particle at index {i} has diameter {}",
                self.diameter[i]
            )));
        }
        Ok(())
    }

    /// Largest diameter (0 for no particles).
    pub fn max_diameter(&self) -> f64 {
        // `f64::max` ignores NaN and is commutative: any split gives the
        // serial fold's value.
        self.diameter
            .par_iter()
            .with_min_len(PAR_MIN)
            .copied()
            .reduce(|| 0.0, f64::max)
    }

    /// Packing fraction `phi = (pi/4) sum d_i^2 / L^2` in a box of side `length`.
    pub fn packing_fraction(&self, length: f64) -> f64 {
        std::f64::consts::FRAC_PI_4 * self.diameter.iter().map(|d| d * d).sum::<f64>()
            / (length * length)
    }

    /// Wrap every position into `[0, L)^2` through the Lees–Edwards images.
    pub fn wrap(&mut self, bx: &LeesEdwardsBox) {
        self.pos
            .par_iter_mut()
            .with_min_len(PAR_MIN)
            .for_each(|p| *p = bx.wrap(*p));
    }

    /// Indices ordered by id, so `order[id]` is the memory index of particle `id`
    /// (ids must be a permutation of `0..N`).
    pub fn index_of_ids(&self) -> Vec<usize> {
        let mut order = vec![0; self.len()];
        for (k, &id) in self.id.iter().enumerate() {
            if let Some(slot) = order.get_mut(id as usize) {
                *slot = k;
            }
        }
        order
    }

    /// Reorder the particles so that they are sorted by id.
    pub fn sort_by_id(&mut self) {
        let order = self.index_of_ids();
        self.pos = order.iter().map(|&k| self.pos[k]).collect();
        self.diameter = order.iter().map(|&k| self.diameter[k]).collect();
        self.species = order.iter().map(|&k| self.species[k]).collect();
        self.id = order.iter().map(|&k| self.id[k]).collect();
    }
}

/// Recipe for the random bidisperse packing of docs/model.md ("Particles and box"): `ceil(N/2)` small disks
/// of diameter 1 and `floor(N/2)` big ones of diameter `ratio`, uniformly
/// random positions from `Xoshiro256PlusPlus` seeded with `seed`, in a square
/// box whose side gives packing fraction `phi`.
///
/// ```
/// use jam_core::Bidisperse;
/// let (particles, bx) = Bidisperse::new(1024, 0.8433).seed(7).build().unwrap();
/// assert_eq!(particles.len(), 1024);
/// assert!((particles.packing_fraction(bx.length) - 0.8433).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bidisperse {
    /// Number of particles `N >= 2`.
    pub n: usize,
    /// Packing fraction `phi > 0`.
    pub phi: f64,
    /// Big-to-small diameter ratio (default 1.4).
    pub ratio: f64,
    /// Seed of the position generator.
    pub seed: u64,
}

impl Bidisperse {
    /// `n` particles at packing fraction `phi`, ratio 1.4, seed 0.
    pub fn new(n: usize, phi: f64) -> Self {
        Self {
            n,
            phi,
            ratio: 1.4,
            seed: 0,
        }
    }

    /// Set the diameter ratio.
    pub fn ratio(mut self, ratio: f64) -> Self {
        self.ratio = ratio;
        self
    }

    /// Set the seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }

    /// Number of small particles `ceil(N/2)`.
    pub fn n_small(&self) -> usize {
        self.n.div_ceil(2)
    }

    /// Box side `L = sqrt(pi sum d^2 / (4 phi))`.
    pub fn box_length(&self) -> f64 {
        let n_small = self.n_small() as f64;
        let n_big = (self.n - self.n_small()) as f64;
        let sum_d2 = n_small + n_big * self.ratio * self.ratio;
        (std::f64::consts::PI * sum_d2 / (4.0 * self.phi)).sqrt()
    }

    /// Check the parameters, returning the box side.
    pub fn validate(&self) -> Result<f64, CoreError> {
        if self.n < 2 || self.n >= (1 << 28) {
            return Err(CoreError::InvalidParameter {
                name: "n",
                value: self.n.to_string(),
                expected: "an integer from 2 to 2^28 - 1",
            });
        }
        if !(self.phi.is_finite() && self.phi > 0.0) {
            return Err(CoreError::InvalidParameter {
                name: "phi",
                value: self.phi.to_string(),
                expected: "a finite packing fraction > 0",
            });
        }
        if !(self.ratio.is_finite() && self.ratio > 0.0) {
            return Err(CoreError::InvalidParameter {
                name: "ratio",
                value: self.ratio.to_string(),
                expected: "a finite diameter ratio > 0",
            });
        }
        let length = self.box_length();
        let max_diameter = self.ratio.max(1.0);
        if length < 2.0 * max_diameter {
            return Err(CoreError::BoxTooSmall {
                length,
                max_diameter,
            });
        }
        Ok(length)
    }

    /// Build the particles and the unstrained box.
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] for `N < 2`, non-finite or non-positive
    /// `phi` or `ratio`; [`CoreError::BoxTooSmall`] when `L < 2 d_max`.
    pub fn build(&self) -> Result<(Particles, LeesEdwardsBox), CoreError> {
        let length = self.validate()?;
        let mut rng = Xoshiro256PlusPlus::seed_from_u64(self.seed);
        let n_small = self.n_small();
        let mut particles = Particles {
            pos: Vec::with_capacity(self.n),
            diameter: Vec::with_capacity(self.n),
            species: Vec::with_capacity(self.n),
            id: (0..self.n as u32).collect(),
        };
        for i in 0..self.n {
            // x then y from the same stream: the same seed gives the same bits everywhere.
            let x: f64 = rng.random();
            let y: f64 = rng.random();
            particles.pos.push(DVec2::new(
                wrap_coordinate(x * length, length),
                wrap_coordinate(y * length, length),
            ));
            let (species, d) = if i < n_small {
                (Species::Small, 1.0)
            } else {
                (Species::Big, self.ratio)
            };
            particles.species.push(species);
            particles.diameter.push(d);
        }
        Ok((particles, LeesEdwardsBox::new(length, 0.0)))
    }
}
