//! The fast force path: a Verlet neighbour list with a skin, for a sheared
//! Lees–Edwards box.
//!
//! - **Pairs carry their image.** Each listed pair stores `j` and its image
//!   numbers `(mx, my)`; between rebuilds positions stay unwrapped and the
//!   separation at any later strain is
//!   `r_i - r_j - (mx L + my L (gamma - floor(gamma_build)), my L)`, which is
//!   exact across the sheared boundary and continuous when `gamma` passes an
//!   integer.
//! - **Co-moving rebuild criterion.** With `a_i` the displacement of particle
//!   `i` since the build minus the affine displacement of its build position,
//!   and `g` the strain since the build, every pair separation is
//!   `S(g) r(build) + a_i - a_j` with `S` the shear matrix, `|S r| >= |r|/(1+g)`.
//!   A pair not listed (`|r(build)| >= d_ij + skin`) therefore cannot touch
//!   while `2 a_max (1 + g) + g d_max < skin`. The check is evaluated inside
//!   every force evaluation, so a stale list is reported, never used.
//! - **Full list, owner computes.** Each particle sums the forces from its own
//!   list in a fixed order, so forces do not depend on the thread count; the
//!   pair sums are reduced over fixed-size chunks in a fixed order.
//! - **Cell order.** At each rebuild the particles are sorted into cell order
//!   (ids stay with them) so that neighbours are close in memory.

use glam::DVec2;
use rayon::prelude::*;

use crate::cells::CellGrid;
use crate::error::{CoreError, ForceError};
use crate::forces::{ForceField, PairSums, Request, StepHint, check_lengths};
use crate::geometry::LeesEdwardsBox;
use crate::pair::PairLaw;
use crate::particles::Particles;

/// Particles per work unit of the parallel loops. Fixed, so that reductions
/// are the same for any number of threads.
pub const CHUNK: usize = 512;

/// Bits of a list entry that hold the image code `(mx + 2) * 3 + (my + 1)`.
const IMAGE_BITS: u32 = 4;
const IMAGE_MASK: u32 = (1 << IMAGE_BITS) - 1;

#[inline]
fn image_code(mx: i32, my: i32) -> u32 {
    ((mx + 2) * 3 + (my + 1)) as u32
}

/// A Verlet neighbour list for the pair law `P`.
///
/// ```
/// use jam_core::{Bidisperse, ForceField, Harmonic, Request, StepHint, VerletList};
/// use glam::DVec2;
/// let (mut particles, bx) = Bidisperse::new(256, 0.85).seed(1).build().unwrap();
/// let mut field = VerletList::new(Harmonic::default(), 0.3).unwrap();
/// field.prepare(&mut particles, &bx, StepHint::default()).unwrap();
/// let mut forces = vec![DVec2::ZERO; particles.len()];
/// let pos = particles.pos.clone();
/// let sums = field.compute(&particles, &pos, &bx, Request::ALL, &mut forces).unwrap();
/// assert!(sums.contacts > 0);
/// ```
#[derive(Clone, Debug)]
pub struct VerletList<P> {
    /// The pair law.
    pub law: P,
    /// Skin: pairs closer than `cutoff(d_ij) + skin` at a build are listed.
    pub skin: f64,
    /// Sort the particles into cell order at every rebuild (default true).
    pub sort_on_rebuild: bool,
    grid: CellGrid,
    built: bool,
    n: usize,
    d_max: f64,
    skin_used: f64,
    build_strain: f64,
    build_floor: f64,
    ref_pos: Vec<DVec2>,
    start: Vec<u32>,
    entries: Vec<u32>,
    partials: Vec<Partial>,
    scratch_pos: Vec<DVec2>,
    scratch_f64: Vec<f64>,
    scratch_id: Vec<u32>,
    scratch_species: Vec<crate::Species>,
    grid_len: f64,
    rebuilds: u64,
}

#[derive(Clone, Debug, Default)]
struct Partial {
    sums: PairSums,
    moved2: f64,
}

impl<P: PairLaw> VerletList<P> {
    /// A list for `law` with the given skin (units of the small diameter).
    ///
    /// # Errors
    /// [`CoreError::InvalidParameter`] for a non-finite or negative skin.
    pub fn new(law: P, skin: f64) -> Result<Self, CoreError> {
        if !(skin.is_finite() && skin >= 0.0) {
            return Err(CoreError::InvalidParameter {
                name: "skin",
                value: skin.to_string(),
                expected: "a finite skin >= 0",
            });
        }
        Ok(Self {
            law,
            skin,
            sort_on_rebuild: true,
            grid: CellGrid::new(),
            built: false,
            n: 0,
            d_max: 0.0,
            skin_used: skin,
            build_strain: 0.0,
            build_floor: 0.0,
            ref_pos: Vec::new(),
            start: Vec::new(),
            entries: Vec::new(),
            partials: Vec::new(),
            scratch_pos: Vec::new(),
            scratch_f64: Vec::new(),
            scratch_id: Vec::new(),
            scratch_species: Vec::new(),
            grid_len: 0.0,
            rebuilds: 0,
        })
    }

    /// Number of listed (ordered) pairs; each pair appears once in each
    /// particle's list.
    pub fn listed_pairs(&self) -> usize {
        self.entries.len()
    }

    /// The strain at the last build.
    pub fn build_strain(&self) -> f64 {
        self.build_strain
    }

    /// Bytes held by the list and its scratch buffers.
    pub fn heap_bytes(&self) -> usize {
        self.entries.capacity() * 4
            + self.start.capacity() * 4
            + (self.ref_pos.capacity() + self.scratch_pos.capacity()) * 16
            + self.scratch_f64.capacity() * 8
    }

    /// Largest nonaffine displacement `a_max` since the build, squared.
    fn max_moved2(&self, pos: &[DVec2], strain: f64) -> f64 {
        let g = strain - self.build_strain;
        let half_l = 0.5 * self.grid_length();
        pos.par_chunks(CHUNK)
            .zip(self.ref_pos.par_chunks(CHUNK))
            .map(|(p, r)| {
                p.iter()
                    .zip(r)
                    .map(|(p, r)| (*p - *r - DVec2::new(g * (r.y - half_l), 0.0)).length_squared())
                    .fold(0.0, f64::max)
            })
            .reduce(|| 0.0, f64::max)
    }

    fn grid_length(&self) -> f64 {
        self.grid_len
    }

    /// Whether the list covers every possible contact for a largest
    /// nonaffine displacement `moved` and strain change `g`.
    #[inline]
    fn covers(&self, moved: f64, g: f64) -> bool {
        let g = g.abs();
        2.0 * moved * (1.0 + g) + g * self.d_max <= self.skin_used
    }

    fn rebuild(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        hint: StepHint,
    ) -> Result<(), CoreError> {
        particles.validate()?;
        let n = particles.len();
        self.n = n;
        self.d_max = self.law.cutoff(particles.max_diameter());
        if bx.length < 2.0 * particles.max_diameter() {
            return Err(CoreError::BoxTooSmall {
                length: bx.length,
                max_diameter: particles.max_diameter(),
            });
        }
        // Widen the skin when the coming step is foreseen to move particles
        // further than the skin covers (large forces, e.g. a random start);
        // the list radius must stay below L so that three image rows suffice.
        let g = (hint.strain_ahead - bx.strain).abs();
        let needed = 1.25 * (2.0 * hint.displacement_ahead * (1.0 + g) + g * self.d_max);
        self.skin_used = self.skin.max(needed).min(0.5 * (bx.length - self.d_max));
        let radius = self.d_max + self.skin_used;
        self.grid_len = bx.length;
        particles.wrap(bx);
        self.grid.rebuild(&particles.pos, bx, radius);
        if self.sort_on_rebuild {
            self.apply_cell_order(particles);
            self.grid.rebuild(&particles.pos, bx, radius);
        }
        self.build_strain = bx.strain;
        self.build_floor = bx.strain.floor();
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&particles.pos);

        // Count, prefix-sum, fill: deterministic for any thread count.
        let skin = self.skin_used;
        let law = &self.law;
        let grid = &self.grid;
        let diam = &particles.diameter;
        let neighbours_of = |i: usize, mut push: &mut dyn FnMut(u32)| {
            let d_i = diam[i];
            grid.for_each_image_within(grid.wrapped(i), radius, Some(i), |j, sep, mx, my| {
                let reach = law.cutoff(0.5 * (d_i + diam[j])) + skin;
                if sep.length_squared() < reach * reach {
                    push(((j as u32) << IMAGE_BITS) | image_code(mx, my));
                }
            });
            let _ = &mut push;
        };
        self.start.clear();
        self.start.resize(n + 1, 0);
        self.start[1..]
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, counts)| {
                for (k, count) in counts.iter_mut().enumerate() {
                    let mut m = 0u32;
                    neighbours_of(c * CHUNK + k, &mut |_| m += 1);
                    *count = m;
                }
            });
        for i in 0..n {
            self.start[i + 1] += self.start[i];
        }
        let total = self.start[n] as usize;
        self.entries.clear();
        self.entries.resize(total, 0);
        fill_chunks(
            &mut self.entries,
            &self.start,
            0,
            n.div_ceil(CHUNK),
            n,
            &neighbours_of,
        );
        self.partials
            .resize_with(n.div_ceil(CHUNK), Partial::default);
        self.built = true;
        self.rebuilds += 1;
        Ok(())
    }

    /// Reorder `particles` into the grid's cell order.
    fn apply_cell_order(&mut self, particles: &mut Particles) {
        let order = self.grid.cell_order();
        self.scratch_pos.clear();
        self.scratch_pos
            .extend(order.iter().map(|&k| particles.pos[k as usize]));
        std::mem::swap(&mut particles.pos, &mut self.scratch_pos);
        self.scratch_f64.clear();
        self.scratch_f64
            .extend(order.iter().map(|&k| particles.diameter[k as usize]));
        std::mem::swap(&mut particles.diameter, &mut self.scratch_f64);
        self.scratch_species.clear();
        self.scratch_species
            .extend(order.iter().map(|&k| particles.species[k as usize]));
        std::mem::swap(&mut particles.species, &mut self.scratch_species);
        self.scratch_id.clear();
        self.scratch_id
            .extend(order.iter().map(|&k| particles.id[k as usize]));
        std::mem::swap(&mut particles.id, &mut self.scratch_id);
    }
}

/// Fill the list entries of chunks `c_lo..c_hi` (whose entries are exactly
/// `out`), splitting recursively so that no allocation is needed.
fn fill_chunks<F>(
    out: &mut [u32],
    start: &[u32],
    c_lo: usize,
    c_hi: usize,
    n: usize,
    neighbours_of: &F,
) where
    F: Fn(usize, &mut dyn FnMut(u32)) + Sync,
{
    if c_hi - c_lo <= 1 {
        let mut w = 0;
        for i in c_lo * CHUNK..(c_hi * CHUNK).min(n) {
            neighbours_of(i, &mut |e| {
                out[w] = e;
                w += 1;
            });
        }
        return;
    }
    let mid = (c_lo + c_hi) / 2;
    let split = (start[mid * CHUNK] - start[c_lo * CHUNK]) as usize;
    let (left, right) = out.split_at_mut(split);
    rayon::join(
        || fill_chunks(left, start, c_lo, mid, n, neighbours_of),
        || fill_chunks(right, start, mid, c_hi, n, neighbours_of),
    );
}

impl<P: PairLaw> ForceField for VerletList<P> {
    fn prepare(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        hint: StepHint,
    ) -> Result<(), CoreError> {
        let stale = !self.built || particles.len() != self.n || bx.length != self.grid_len || {
            let moved = self.max_moved2(&particles.pos, bx.strain).sqrt();
            let g = (bx.strain - self.build_strain)
                .abs()
                .max((hint.strain_ahead - self.build_strain).abs());
            !self.covers(moved + hint.displacement_ahead, g)
        };
        if stale {
            self.rebuild(particles, bx, hint)?;
        }
        Ok(())
    }

    fn invalidate(&mut self) {
        self.built = false;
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
        if !self.built || pos.len() != self.n || bx.length != self.grid_len {
            return Err(ForceError::StaleNeighbourList {
                moved: f64::INFINITY,
                strain: bx.strain - self.build_strain,
            });
        }
        let l = bx.length;
        let half_l = 0.5 * l;
        let g = bx.strain - self.build_strain;
        // Image shifts for every code, with the offset kept continuous since the build.
        let offset = l * (bx.strain - self.build_floor);
        let mut shifts = [DVec2::ZERO; 16];
        for mx in -2..=2 {
            for my in -1..=1 {
                shifts[image_code(mx, my) as usize] = DVec2::new(
                    f64::from(mx) * l + f64::from(my) * offset,
                    f64::from(my) * l,
                );
            }
        }
        let law = &self.law;
        let (start, entries, ref_pos) = (&self.start, &self.entries, &self.ref_pos);
        let (diam, ids) = (&particles.diameter, &particles.id);
        forces
            .par_chunks_mut(CHUNK)
            .zip(self.partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, (fchunk, part))| {
                part.sums = PairSums {
                    contact_list: std::mem::take(&mut part.sums.contact_list),
                    ..PairSums::default()
                };
                part.sums.contact_list.clear();
                let mut moved2 = 0.0f64;
                for (k, f_out) in fchunk.iter_mut().enumerate() {
                    let i = c * CHUNK + k;
                    let p_i = pos[i];
                    let r = ref_pos[i];
                    moved2 = moved2
                        .max((p_i - r - DVec2::new(g * (r.y - half_l), 0.0)).length_squared());
                    let d_i = diam[i];
                    let mut f_i = DVec2::ZERO;
                    for &e in &entries[start[i] as usize..start[i + 1] as usize] {
                        let j = (e >> IMAGE_BITS) as usize;
                        let sep = p_i - pos[j] - shifts[(e & IMAGE_MASK) as usize];
                        let d_ij = 0.5 * (d_i + diam[j]);
                        if let Some((f, r)) =
                            crate::forces::pair_force(law, sep, d_ij, ids[i], ids[j])
                        {
                            f_i += f;
                            if request.any() && i < j {
                                part.sums
                                    .add_pair(request, || law.energy(r, d_ij), sep, f, i, j);
                            }
                        }
                    }
                    *f_out = f_i;
                }
                part.moved2 = moved2;
            });
        let mut total = PairSums::default();
        let mut moved2 = 0.0f64;
        for part in &mut self.partials[..pos.len().div_ceil(CHUNK)] {
            total.merge(&mut part.sums);
            moved2 = moved2.max(part.moved2);
        }
        let moved = moved2.sqrt();
        if !self.covers(moved, g) {
            return Err(ForceError::StaleNeighbourList { moved, strain: g });
        }
        Ok(total)
    }

    fn rebuilds(&self) -> u64 {
        self.rebuilds
    }
}
