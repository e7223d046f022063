//! Force evaluation: the [`ForceField`] trait, what a caller may ask of one
//! evaluation ([`Request`], [`PairSums`]) and the brute-force O(N^2) reference.

use glam::DVec2;

use crate::error::{CoreError, ForceError};
use crate::geometry::LeesEdwardsBox;
use crate::pair::PairLaw;
use crate::particles::Particles;

/// What one force evaluation should compute besides the forces.
///
/// Everything is off by default: the step loop asks only for forces, sampling
/// asks for what its observers need.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Request {
    /// Total potential energy `U = sum_{i<j} V(r_ij)`.
    pub energy: bool,
    /// Virial sums `W_ab = sum_{i<j} (r_ij)_a (F_ij)_b` (pressure tensor times `L^2`).
    pub virial: bool,
    /// Number of contacts `N_c` (pairs with `r_ij < cutoff`).
    pub contacts: bool,
    /// The list of contacting pairs (memory indices, `i < j`), for rattler removal.
    pub contact_list: bool,
}

impl Request {
    /// Forces only.
    pub const FORCES: Request = Request {
        energy: false,
        virial: false,
        contacts: false,
        contact_list: false,
    };
    /// Everything.
    pub const ALL: Request = Request {
        energy: true,
        virial: true,
        contacts: true,
        contact_list: true,
    };

    /// Combine two requests (everything either asks for).
    pub fn union(self, other: Request) -> Request {
        Request {
            energy: self.energy || other.energy,
            virial: self.virial || other.virial,
            contacts: self.contacts || other.contacts,
            contact_list: self.contact_list || other.contact_list,
        }
    }

    /// Whether anything beyond the forces is asked for.
    pub fn any(self) -> bool {
        self.energy || self.virial || self.contacts || self.contact_list
    }
}

/// Pair sums of one force evaluation; fields not asked for in the [`Request`]
/// are zero (or empty).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PairSums {
    /// Total potential energy `U = sum_{i<j} V(r_ij)` (energy units of `k_e`).
    pub energy: f64,
    /// Virial `W_ab = sum_{i<j} (r_ij)_a (F_ij)_b`, indexed `[a][b]` with
    /// 0 = x, 1 = y; the pressure tensor is `P_ab = W_ab / L^2`.
    pub virial: [[f64; 2]; 2],
    /// Number of contacting pairs `N_c`.
    pub contacts: u64,
    /// Contacting pairs as memory indices `[i, j]`, `i < j`, when asked for.
    pub contact_list: Vec<[u32; 2]>,
}

impl PairSums {
    /// Add the contribution of one contacting pair `i < j` with separation
    /// `sep = r_i - r_j` and force `f` on `i`.
    #[inline]
    pub(crate) fn add_pair(
        &mut self,
        request: Request,
        energy: impl FnOnce() -> f64,
        sep: DVec2,
        f: DVec2,
        i: usize,
        j: usize,
    ) {
        if request.energy {
            self.energy += energy();
        }
        if request.virial {
            self.virial[0][0] += sep.x * f.x;
            self.virial[0][1] += sep.x * f.y;
            self.virial[1][0] += sep.y * f.x;
            self.virial[1][1] += sep.y * f.y;
        }
        if request.contacts {
            self.contacts += 1;
        }
        if request.contact_list {
            self.contact_list.push([i as u32, j as u32]);
        }
    }

    /// Add another partial sum (used for fixed-order reductions).
    pub(crate) fn merge(&mut self, other: &mut PairSums) {
        self.energy += other.energy;
        for a in 0..2 {
            for b in 0..2 {
                self.virial[a][b] += other.virial[a][b];
            }
        }
        self.contacts += other.contacts;
        self.contact_list.append(&mut other.contact_list);
    }
}

/// The force on `i` from `j` for a pair at separation `sep = r_i - r_j`, or
/// `None` beyond the cutoff. Returns the force and the distance.
///
/// Coincident centres (`sep = 0`) have no direction; the rule is: the
/// particle with the smaller id is pushed along `+x`, the other along `-x`,
/// with the force magnitude `F(0)`. This keeps forces finite and Newton's
/// third law exact.
#[inline(always)]
pub fn pair_force<P: PairLaw>(
    law: &P,
    sep: DVec2,
    d_ij: f64,
    id_i: u32,
    id_j: u32,
) -> Option<(DVec2, f64)> {
    let r2 = sep.length_squared();
    let rc = law.cutoff(d_ij);
    if r2 >= rc * rc {
        return None;
    }
    if r2 == 0.0 {
        return Some((coincident_force(law, d_ij, id_i, id_j), 0.0));
    }
    let r = r2.sqrt();
    Some((sep * (law.force(r, d_ij) / r), r))
}

/// Force on `i` from `j` at coincident centres (docs/model.md, "Contact
/// law"): the particle with the smaller id is pushed along `+x`, with
/// magnitude `F(0)`; every force path applies the rule through this.
#[cold]
pub fn coincident_force<P: PairLaw + ?Sized>(law: &P, d_ij: f64, id_i: u32, id_j: u32) -> DVec2 {
    let dir = if id_i < id_j { 1.0 } else { -1.0 };
    DVec2::new(dir * law.force(0.0, d_ij), 0.0)
}

/// Hint for the next step, so a force field can prepare its neighbour
/// structures once for every evaluation the step will make.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepHint {
    /// Largest strain at which [`ForceField::compute`] will be called before
    /// the next [`ForceField::prepare`].
    pub strain_ahead: f64,
    /// Upper estimate of how far (nonaffinely) any particle moves before the
    /// next `prepare`.
    pub displacement_ahead: f64,
    /// Upper bound on how far any particle has moved relative to the host
    /// flow since the previous `prepare`:
    /// `max_i |r_i - r'_i - (gamma - gamma') (y'_i - L/2) x|`, primes at that
    /// call (for an Euler step, its largest nonaffine displacement). `None`
    /// (the default) when unknown. A field may use it to skip measuring the
    /// displacements itself; a wrong bound cannot give wrong forces with
    /// [`VerletList`](crate::VerletList), whose evaluations measure them
    /// exactly and fail with [`ForceError::StaleNeighbourList`].
    pub moved_since_prepare: Option<f64>,
}

/// Computes the elastic forces `F_i = sum_j F_ij` of a configuration.
///
/// A step calls [`prepare`](Self::prepare) once with the accepted positions
/// (it may rebuild neighbour lists, wrap positions into the box and reorder
/// the particles in memory — ids stay with their particles), then
/// [`compute`](Self::compute) once per stage.
pub trait ForceField: Send {
    /// Make the field ready to evaluate near the current positions up to the
    /// strain and displacement in `hint`. May wrap and reorder `particles`.
    ///
    /// # Errors
    /// [`CoreError`] when the particles are inconsistent with the field's setup.
    fn prepare(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        hint: StepHint,
    ) -> Result<(), CoreError>;

    /// Forget every cached structure so the next `prepare` rebuilds.
    fn invalidate(&mut self) {}

    /// Forces on every particle at positions `pos` (same order as
    /// `particles`) in the box `bx`, written to `forces`, plus the pair sums
    /// asked for in `request`.
    ///
    /// # Errors
    /// [`ForceError::StaleNeighbourList`] when `pos` or the strain moved
    /// beyond what the last `prepare` covered; [`ForceError::LengthMismatch`]
    /// for slices of the wrong length.
    fn compute(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        request: Request,
        forces: &mut [DVec2],
    ) -> Result<PairSums, ForceError>;

    /// Forces at `pos` (as [`compute`](Self::compute) with
    /// [`Request::FORCES`]), then `update` on every block of particles,
    /// writing `out`; returns the largest value `update` returned (NaN if
    /// any block returned NaN). A field may run each block's update inside
    /// its own parallel loop, as soon as that block's forces are final: one
    /// pass over the particles instead of two (the Euler step and the Heun
    /// predictor use this). The default evaluates, then updates in parallel
    /// blocks of [`UPDATE_BLOCK`]; either way `forces` and `out` hold the
    /// same values.
    ///
    /// # Errors
    /// As [`compute`](Self::compute); also [`ForceError::LengthMismatch`]
    /// when `out` is not as long as `pos`. On an error `out` holds no
    /// meaningful values.
    fn compute_then_update(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        forces: &mut [DVec2],
        out: &mut [DVec2],
        update: &dyn BlockUpdate,
    ) -> Result<f64, ForceError> {
        check_out_length(pos, out)?;
        self.compute(particles, pos, bx, Request::FORCES, forces)?;
        Ok(update_blocks(UPDATE_BLOCK, forces, out, update))
    }

    /// Number of neighbour-structure rebuilds so far (0 for fields without one).
    fn rebuilds(&self) -> u64 {
        0
    }

    /// Wall-clock seconds spent in those rebuilds so far (0 for fields
    /// without one). A timing for benchmarks (`jam bench` splits a step
    /// into builds and the rest with it); nothing a run computes reads it,
    /// so results stay independent of the machine.
    fn build_seconds(&self) -> f64 {
        0.0
    }

    /// The state of the last neighbour build, with the build's positions in
    /// the particles' current memory order; `None` for a field that keeps no
    /// such state (the default) or has not built yet. Saved in a checkpoint,
    /// it lets [`restore_build`](Self::restore_build) repeat the build, so a
    /// run restarted at any step follows the bits of the run never stopped.
    fn build_state(&self) -> Option<BuildState> {
        None
    }

    /// Repeat a build saved by [`build_state`](Self::build_state).
    /// `particles` must hold the build's positions (any memory order; the
    /// field reorders them exactly as that build did, ids staying with
    /// their particles); the caller then moves the particles to their
    /// current positions. The default forgets every cached structure
    /// ([`invalidate`](Self::invalidate)), so the next `prepare` builds afresh.
    ///
    /// # Errors
    /// [`CoreError`] for particles or a state inconsistent with the field.
    fn restore_build(
        &mut self,
        particles: &mut Particles,
        length: f64,
        state: &BuildState,
    ) -> Result<(), CoreError> {
        let _ = (particles, length, state);
        self.invalidate();
        Ok(())
    }
}

/// Particles per block of the default
/// [`compute_then_update`](ForceField::compute_then_update).
pub const UPDATE_BLOCK: usize = 2048;

/// A per-particle update run on blocks of particles once their forces are
/// known, for [`ForceField::compute_then_update`] (an integrator's step).
pub trait BlockUpdate: Sync {
    /// Update the particles `start..start + out.len()`, whose forces are
    /// `forces`, into `out`; return the block's largest squared
    /// displacement (the integrator's stability measure), or NaN when a new
    /// coordinate is not finite. The result must not depend on how the
    /// particles are split into blocks (a maximum does not).
    fn update(&self, start: usize, forces: &[DVec2], out: &mut [DVec2]) -> f64;
}

/// The largest of two block results, NaN winning.
pub(crate) fn max_or_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// `update` over blocks of `block` particles of `out` (with the matching
/// blocks of `forces`), in parallel; the largest result, NaN winning. The
/// blocks are fixed, so the result does not depend on the thread count.
/// The default of [`ForceField::compute_then_update`], and the way to run
/// a [`BlockUpdate`] that needs no force evaluation first (a corrector).
///
/// ```
/// use jam_core::{BlockUpdate, DVec2, update_blocks};
/// struct Shift;
/// impl BlockUpdate for Shift {
///     fn update(&self, _start: usize, forces: &[DVec2], out: &mut [DVec2]) -> f64 {
///         for (o, f) in out.iter_mut().zip(forces) {
///             *o += *f;
///         }
///         forces.iter().map(|f| f.length_squared()).fold(0.0, f64::max)
///     }
/// }
/// let forces = vec![DVec2::new(0.5, 0.0); 5000];
/// let mut out = vec![DVec2::ZERO; 5000];
/// assert_eq!(update_blocks(2048, &forces, &mut out, &Shift), 0.25);
/// assert_eq!(out[4999], DVec2::new(0.5, 0.0));
/// ```
pub fn update_blocks(
    block: usize,
    forces: &[DVec2],
    out: &mut [DVec2],
    update: &dyn BlockUpdate,
) -> f64 {
    use rayon::prelude::*;
    out.par_chunks_mut(block)
        .zip(forces.par_chunks(block))
        .enumerate()
        .map(|(c, (out, forces))| update.update(c * block, forces, out))
        .reduce(|| 0.0, max_or_nan)
}

/// `out` must be as long as `pos`.
pub(crate) fn check_out_length(pos: &[DVec2], out: &[DVec2]) -> Result<(), ForceError> {
    if out.len() == pos.len() {
        Ok(())
    } else {
        Err(ForceError::LengthMismatch {
            expected: pos.len(),
            got: out.len(),
        })
    }
}

/// What a neighbour build depends on besides the particles' ids and
/// diameters: see [`ForceField::build_state`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BuildState {
    /// Positions at the build (wrapped into the box, as the build saw them).
    pub positions: Vec<DVec2>,
    /// Strain `gamma` at the build.
    pub strain: f64,
    /// Skin the build used (units of the small diameter; it may have been
    /// widened for a large foreseen motion).
    pub skin: f64,
}

pub(crate) fn check_lengths(
    particles: &Particles,
    pos: &[DVec2],
    forces: &[DVec2],
) -> Result<(), ForceError> {
    let n = particles.len();
    for got in [pos.len(), forces.len(), particles.diameter.len()] {
        if got != n {
            return Err(ForceError::LengthMismatch { expected: n, got });
        }
    }
    Ok(())
}

/// The O(N^2) reference: every pair, separated by the minimum image of docs/model.md.
///
/// Correct for any box with `L >= 2 d_max` (then only the minimum image can
/// be in contact); used by the tests to check the fast paths.
#[derive(Clone, Debug, Default)]
pub struct BruteForce<P> {
    /// The pair law.
    pub law: P,
}

impl<P: PairLaw> BruteForce<P> {
    /// A brute-force field for `law`.
    pub fn new(law: P) -> Self {
        Self { law }
    }
}

impl<P: PairLaw> ForceField for BruteForce<P> {
    fn prepare(
        &mut self,
        particles: &mut Particles,
        _bx: &LeesEdwardsBox,
        _hint: StepHint,
    ) -> Result<(), CoreError> {
        particles.validate()
    }

    fn compute(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        request: Request,
        forces: &mut [DVec2],
    ) -> Result<PairSums, ForceError> {
        check_lengths(particles, pos, forces)?;
        forces.fill(DVec2::ZERO);
        let mut sums = PairSums::default();
        let n = pos.len();
        for i in 0..n {
            for j in (i + 1)..n {
                let sep = bx.minimum_image(pos[i] - pos[j]);
                let d_ij =
                    crate::pair::contact_distance(particles.diameter[i], particles.diameter[j]);
                if let Some((f, r)) =
                    pair_force(&self.law, sep, d_ij, particles.id[i], particles.id[j])
                {
                    forces[i] += f;
                    forces[j] -= f;
                    sums.add_pair(request, || self.law.energy(r, d_ij), sep, f, i, j);
                }
            }
        }
        Ok(sums)
    }
}
