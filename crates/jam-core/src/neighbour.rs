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
//! - **Scans only near a rebuild.** `prepare` decides whether to rebuild
//!   from a bound on `a_max`: the exact value the last evaluation measured,
//!   grown by the caller's [`StepHint::moved_since_prepare`]. Only when the
//!   bound leaves no room does it scan the positions, so the decisions (and
//!   the bits) are those of a scan at every step, at about one scan per
//!   rebuild interval.
//! - **Full list, owner computes.** Each particle sums the forces from its own
//!   list in a fixed order (two partial sums, over its even and its odd
//!   entries, then their sum), so forces do not depend on the thread count;
//!   the pair sums are reduced over fixed-size chunks in a fixed order.
//! - **Cell order.** At each rebuild the particles are sorted into cell order
//!   (ids stay with them) so that neighbours are close in memory.
//! - **Per-chunk lists.** Each fixed chunk of [`CHUNK`] particles owns its
//!   entries (one neighbour search per rebuild, filled in parallel, no
//!   counting pass); buffers keep their capacity, so a steady-state rebuild
//!   allocates nothing. The rebuild's other passes (checks, wrap, cell
//!   keys, the cell-order gathers) are parallel and element-wise too; only
//!   the counting sort's scatter is serial.
//! - **Diameter classes.** When the particles have at most two distinct
//!   diameters (the bidisperse mixture), each entry also carries the class of
//!   `j`, and the per-class-pair constants (`d_ij`, `cutoff^2` and the law's
//!   [`PairLaw::constants`]) come from a 2x2 table: the hot loop loads no
//!   diameter and evaluates [`PairLaw::force_over_r`], inlined for the
//!   concrete law; for [`Harmonic`](crate::Harmonic) that is one square root and one
//!   division per contact, `F_ij = (k_e/d_ij) (1/r - 1/d_ij) r_ij`, and a
//!   law defined outside jam with the same two methods runs at the same
//!   speed. Polydisperse packings use the generic
//!   [`pair_force`](crate::pair_force).

use glam::DVec2;
use rayon::prelude::*;

use crate::cells::CellGrid;
use crate::error::{CoreError, ForceError};
use crate::forces::{
    BlockUpdate, BuildState, ForceField, PairSums, Request, StepHint, check_lengths,
    check_out_length, max_or_nan,
};
use crate::geometry::LeesEdwardsBox;
use crate::geometry::affine_flow_x;
use crate::pair::{PairConstants, PairLaw, contact_distance};
use crate::particles::Particles;
use crate::reduce::{PAR_MIN, gather};
use crate::spin::{Chunks, LazyPool, SpinPool};

/// Particles per work unit of the parallel loops. Fixed, so that reductions
/// are the same for any number of threads.
pub const CHUNK: usize = 512;

/// Bits of a list entry that hold the image code `(mx + 2) * 3 + (my + 1)`.
const IMAGE_BITS: u32 = 4;
const IMAGE_MASK: u32 = (1 << IMAGE_BITS) - 1;
/// The bit above the image code holds the diameter class of `j`.
const CLASS_SHIFT: u32 = IMAGE_BITS;
/// `j` sits above the class bit.
const J_SHIFT: u32 = IMAGE_BITS + 1;
/// Largest particle count the entry layout can index.
const MAX_PARTICLES: usize = 1 << (32 - J_SHIFT);

#[inline]
fn image_code(mx: i32, my: i32) -> u32 {
    ((mx + 2) * 3 + (my + 1)) as u32
}

/// Constants of one pair of diameter classes.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Coef {
    /// Contact distance `d_ij = (d_i + d_j)/2`.
    d_ij: f64,
    /// `cutoff(d_ij)^2`.
    rc2: f64,
    /// The law's constants for these classes ([`PairLaw::constants`]).
    law: PairConstants,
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
    /// Run the loop of every time step on a [`SpinPool`] of as many threads
    /// as the current rayon pool, whose idle workers poll instead of
    /// sleeping (default false: rayon). It avoids a sleeping thread's
    /// wake-up in every step, 7-20% of a two-thread step on a virtual
    /// machine (see [`crate::spin`]); the bits are the same either way.
    /// Turn it on for one simulation per process that owns its cores (as
    /// the `jam` binary does); leave it off when several simulations share
    /// the cores, since a polling worker holds its core for up to
    /// [`SPIN`](crate::spin::SPIN) after each step.
    pub spin_pool: bool,
    grid: CellGrid,
    built: bool,
    n: usize,
    d_max: f64,
    skin_used: f64,
    build_strain: f64,
    build_floor: f64,
    ref_pos: Vec<DVec2>,
    /// Per particle: the end of its entries within its chunk's list.
    end: Vec<u32>,
    /// Per chunk: the entries `j << J_SHIFT | class_j << CLASS_SHIFT | image`.
    lists: Vec<Vec<u32>>,
    partials: Vec<Partial>,
    /// Per particle: its diameter class (0 or 1), in class mode.
    class: Vec<u8>,
    /// The two class diameters, when there are at most two distinct ones.
    classes: Option<[f64; 2]>,
    table: [[Coef; 2]; 2],
    scratch_pos: Vec<DVec2>,
    scratch_f64: Vec<f64>,
    scratch_id: Vec<u32>,
    scratch_species: Vec<crate::Species>,
    grid_len: f64,
    rebuilds: u64,
    /// Wall-clock seconds spent in builds (a timing for benchmarks only:
    /// nothing a run computes reads it).
    build_seconds: f64,
    /// `(a, gamma)`: an upper bound `a` on the largest nonaffine displacement
    /// since the build of the positions last prepared or evaluated, at
    /// strain `gamma`. `None` when unknown.
    moved_bound: Option<(f64, f64)>,
    /// Full displacement scans made by `prepare`.
    scans: u64,
    /// The pool of the fused step loop, started on first use with
    /// `spin_pool` set.
    pool: LazyPool,
}

#[derive(Clone, Debug, Default)]
struct Partial {
    sums: PairSums,
    moved2: f64,
    /// The chunk's [`BlockUpdate`] result, in a fused evaluation.
    update: f64,
}

impl<P: PairLaw + 'static> VerletList<P> {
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
            spin_pool: false,
            grid: CellGrid::new(),
            built: false,
            n: 0,
            d_max: 0.0,
            skin_used: skin,
            build_strain: 0.0,
            build_floor: 0.0,
            ref_pos: Vec::new(),
            end: Vec::new(),
            lists: Vec::new(),
            partials: Vec::new(),
            class: Vec::new(),
            classes: None,
            table: [[Coef::default(); 2]; 2],
            scratch_pos: Vec::new(),
            scratch_f64: Vec::new(),
            scratch_id: Vec::new(),
            scratch_species: Vec::new(),
            grid_len: 0.0,
            rebuilds: 0,
            build_seconds: 0.0,
            moved_bound: None,
            scans: 0,
            pool: LazyPool::default(),
        })
    }

    /// Number of listed (ordered) pairs; each pair appears once in each
    /// particle's list.
    pub fn listed_pairs(&self) -> usize {
        self.lists.iter().map(Vec::len).sum()
    }

    /// The strain at the last build.
    pub fn build_strain(&self) -> f64 {
        self.build_strain
    }

    /// Full scans of the displacements since the build that
    /// [`prepare`](ForceField::prepare) has made. It skips the scan when
    /// [`StepHint::moved_since_prepare`] and the last exact measurement
    /// bound the displacements well inside the skin.
    pub fn displacement_scans(&self) -> u64 {
        self.scans
    }

    /// Bytes held by the list and its scratch buffers.
    pub fn heap_bytes(&self) -> usize {
        self.lists.iter().map(Vec::capacity).sum::<usize>() * 4
            + self.end.capacity() * 4
            + self.class.capacity()
            + (self.ref_pos.capacity() + self.scratch_pos.capacity()) * 16
            + self.scratch_f64.capacity() * 8
            + self.scratch_id.capacity() * 4
            + self.scratch_species.capacity()
    }

    /// Largest nonaffine displacement `a_max` since the build, squared.
    fn max_moved2(&self, pos: &[DVec2], strain: f64) -> f64 {
        let g = strain - self.build_strain;
        let half_l = 0.5 * self.grid_len;
        pos.par_chunks(CHUNK)
            .zip(self.ref_pos.par_chunks(CHUNK))
            .map(|(p, r)| {
                crate::max_ignoring_nan(
                    p.iter()
                        .zip(r)
                        .map(|(p, r)| nonaffine_moved2(*p, *r, g, half_l)),
                )
            })
            .reduce(|| 0.0, f64::max)
    }

    /// Whether the list covers every possible contact for a largest
    /// nonaffine displacement `moved` and strain change `g`.
    #[inline]
    fn covers(&self, moved: f64, g: f64) -> bool {
        let g = g.abs();
        2.0 * moved * (1.0 + g) + g * self.d_max <= self.skin_used
    }

    /// One evaluation: forces (and the pair sums of `request`), and with
    /// `then` the fused update (forces only); returns the sums and the
    /// largest update result (NaN winning).
    fn evaluate(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        request: Request,
        forces: &mut [DVec2],
        then: Option<(&mut [DVec2], &dyn BlockUpdate)>,
    ) -> Result<(PairSums, f64), ForceError> {
        check_lengths(particles, pos, forces)?;
        if !self.built || pos.len() != self.n || bx.length != self.grid_len {
            return Err(ForceError::StaleNeighbourList {
                moved: f64::INFINITY,
                strain: bx.strain - self.build_strain,
            });
        }
        let l = bx.length;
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
        // The class table holds the diameters of the build (a list is only
        // valid for the diameters it was built with).
        let classes_valid = self.classes.is_some() && self.class.len() == pos.len();
        // Any law runs in the class-table loop: its fast form comes through
        // `PairLaw::force_over_r`, inlined for the concrete `P`.
        let fast = classes_valid;
        let cx = Ctx {
            law: &self.law,
            request,
            pos,
            ref_pos: &self.ref_pos,
            end: &self.end,
            diam: &particles.diameter,
            ids: &particles.id,
            class: &self.class,
            table: &self.table,
            shifts: &shifts,
            g,
            half_l: 0.5 * l,
        };
        let (lists, partials) = (&self.lists, &mut self.partials[..]);
        let pool = if self.spin_pool && rayon::current_num_threads() > 1 {
            Some(self.pool.get())
        } else {
            None
        };
        let fused = then.is_some();
        match (then, fast, request.any()) {
            (Some((out, update)), true, _) => {
                run_all_then::<P, true>(pool, &cx, forces, lists, partials, out, update);
            }
            (Some((out, update)), false, _) => {
                run_all_then::<P, false>(pool, &cx, forces, lists, partials, out, update);
            }
            (None, true, false) => run_all::<P, true, false>(&cx, forces, lists, partials),
            (None, true, true) => run_all::<P, true, true>(&cx, forces, lists, partials),
            (None, false, false) => run_all::<P, false, false>(&cx, forces, lists, partials),
            (None, false, true) => run_all::<P, false, true>(&cx, forces, lists, partials),
        }
        let mut total = PairSums::default();
        let mut moved2 = 0.0f64;
        let mut worst = 0.0f64;
        for part in &mut self.partials[..pos.len().div_ceil(CHUNK)] {
            if request.any() && !fused {
                total.merge(&mut part.sums);
            }
            moved2 = moved2.max(part.moved2);
            if fused {
                worst = max_or_nan(worst, part.update);
            }
        }
        let moved = moved2.sqrt();
        // An evaluation at the prepared positions measured them exactly:
        // the tightest start for the next prepare's bound.
        if std::ptr::eq(pos.as_ptr(), particles.pos.as_ptr())
            && self.moved_bound.is_some_and(|(_, s)| s == bx.strain)
        {
            self.moved_bound = Some((moved, bx.strain));
        }
        if !self.covers(moved, g) {
            return Err(ForceError::StaleNeighbourList { moved, strain: g });
        }
        Ok((total, worst))
    }

    /// Find the diameter classes and fill the constant table.
    fn classify(&mut self, diameter: &[f64]) {
        let d0 = diameter.first().copied().unwrap_or(1.0);
        let d1 = diameter.iter().copied().find(|&d| d != d0).unwrap_or(d0);
        let two = diameter
            .par_chunks(PAR_MIN)
            .all(|c| c.iter().fold(true, |ok, &d| ok & ((d == d0) | (d == d1))));
        self.class.clear();
        if !two {
            self.classes = None;
            return;
        }
        self.classes = Some([d0, d1]);
        self.class.par_extend(
            diameter
                .par_iter()
                .with_min_len(PAR_MIN)
                .map(|&d| u8::from(d != d0)),
        );
        let ds = [d0, d1];
        for (a, &da) in ds.iter().enumerate() {
            for (b, &db) in ds.iter().enumerate() {
                // The same function as the generic path, so d_ij is the same bits.
                let d_ij = contact_distance(da, db);
                let rc = self.law.cutoff(d_ij);
                self.table[a][b] = Coef {
                    d_ij,
                    rc2: rc * rc,
                    law: self.law.constants(d_ij),
                };
            }
        }
    }

    fn rebuild(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        hint: StepHint,
    ) -> Result<(), CoreError> {
        let start = std::time::Instant::now();
        particles.validate()?;
        let n = particles.len();
        if n >= MAX_PARTICLES {
            return Err(CoreError::InvalidParameter {
                name: "n",
                value: n.to_string(),
                expected: "fewer than 2^27 particles for a Verlet list",
            });
        }
        self.n = n;
        let max_diameter = particles.max_diameter();
        self.d_max = self.law.cutoff(max_diameter);
        if bx.length < 2.0 * max_diameter {
            return Err(CoreError::BoxTooSmall {
                length: bx.length,
                max_diameter,
            });
        }
        // Widen the skin when the coming step is foreseen to move particles
        // further than the skin covers (large forces, e.g. a random start);
        // the list radius must stay below L so that three image rows suffice.
        let g = (hint.strain_ahead - bx.strain).abs();
        let needed = 1.25 * (2.0 * hint.displacement_ahead * (1.0 + g) + g * self.d_max);
        self.skin_used = self.skin.max(needed).min(0.5 * (bx.length - self.d_max));
        particles.wrap(bx);
        self.build(particles, bx);
        self.build_seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The build proper, for wrapped positions and a chosen `skin_used`
    /// (shared by [`rebuild`](Self::rebuild) and
    /// [`restore_build`](ForceField::restore_build)).
    fn build(&mut self, particles: &mut Particles, bx: &LeesEdwardsBox) {
        let n = particles.len();
        let radius = self.d_max + self.skin_used;
        self.grid_len = bx.length;
        self.grid
            .rebuild_with_ids(&particles.pos, &particles.id, bx, radius);
        if self.sort_on_rebuild {
            self.apply_cell_order(particles);
            // `scratch_pos` now holds the positions before the sort; reused.
            self.grid.follow_cell_order(&mut self.scratch_pos);
        }
        self.build_strain = bx.strain;
        self.build_floor = bx.strain.floor();
        self.ref_pos.clear();
        self.ref_pos
            .par_extend(particles.pos.par_iter().with_min_len(PAR_MIN).copied());
        self.classify(&particles.diameter);

        // One neighbour search per particle, each chunk filling its own list
        // in a fixed order: deterministic for any thread count.
        let n_chunks = n.div_ceil(CHUNK);
        self.lists.truncate(n_chunks);
        self.lists.resize_with(n_chunks, Vec::new);
        self.end.clear();
        self.end.resize(n, 0);
        let skin = self.skin_used;
        let law = &self.law;
        let grid = &self.grid;
        let diam = &particles.diameter;
        let class = &self.class;
        // The list reach `cutoff(d_ij) + skin`, squared: per class pair from
        // the table when there are classes (the same expression, so the same
        // bits, without loading d_j), else from the diameters.
        let table = &self.table;
        let class_reach2 = self.classes.map(|_| {
            table.map(|row| {
                row.map(|co| {
                    let reach = law.cutoff(co.d_ij) + skin;
                    reach * reach
                })
            })
        });
        let diameter_reach2 = |i: usize, j: usize| {
            let reach = law.cutoff(contact_distance(diam[i], diam[j])) + skin;
            reach * reach
        };
        self.lists
            .par_iter_mut()
            .zip(self.end.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, (list, ends))| {
                list.clear();
                match &class_reach2 {
                    Some(r2) => fill_chunk(grid, radius, c, ends, list, class, |i, _, cls| {
                        r2[usize::from(class[i])][cls as usize]
                    }),
                    None => fill_chunk(grid, radius, c, ends, list, class, |i, j, _| {
                        diameter_reach2(i, j)
                    }),
                }
                // Give back what a transient (a widened skin) left behind,
                // keeping headroom so steady-state rebuilds never allocate.
                let len = list.len();
                if list.capacity() > 2 * len + 256 {
                    list.shrink_to(len + len / 4 + 64);
                }
            });
        self.partials.resize_with(n_chunks, Partial::default);
        self.built = true;
        self.rebuilds += 1;
    }

    /// Reorder `particles` into the grid's cell order.
    fn apply_cell_order(&mut self, particles: &mut Particles) {
        let order = self.grid.cell_order();
        gather(&mut self.scratch_pos, &particles.pos, order);
        std::mem::swap(&mut particles.pos, &mut self.scratch_pos);
        gather(&mut self.scratch_f64, &particles.diameter, order);
        std::mem::swap(&mut particles.diameter, &mut self.scratch_f64);
        gather(&mut self.scratch_species, &particles.species, order);
        std::mem::swap(&mut particles.species, &mut self.scratch_species);
        gather(&mut self.scratch_id, &particles.id, order);
        std::mem::swap(&mut particles.id, &mut self.scratch_id);
    }
}

/// One chunk's neighbour search: for each particle `i` of chunk `c`, every
/// candidate image within `reach2(i, j, class_j)` (squared), in the grid's
/// order, written as an entry; `ends` gets each particle's end offset.
///
/// Every candidate is written and kept only when within reach (push, then
/// truncate by the test): no branch on the distance, which about half the
/// candidates pass.
#[inline(always)]
fn fill_chunk(
    grid: &CellGrid,
    radius: f64,
    c: usize,
    ends: &mut [u32],
    list: &mut Vec<u32>,
    class: &[u8],
    reach2: impl Fn(usize, usize, u32) -> f64,
) {
    for (k, end) in ends.iter_mut().enumerate() {
        let i = c * CHUNK + k;
        grid.for_each_candidate(grid.wrapped(i), radius, |j, sep, mx, my| {
            let cls = class.get(j).copied().map_or(0, u32::from);
            let keep = usize::from((sep.length_squared() < reach2(i, j, cls)) & (j != i));
            let len = list.len();
            list.push(((j as u32) << J_SHIFT) | (cls << CLASS_SHIFT) | image_code(mx, my));
            list.truncate(len + keep);
        });
        *end = list.len() as u32;
    }
}

/// `|a_i|^2`: the squared displacement of a particle at `p` since the build
/// (at `r`) minus the affine displacement of its build position over the
/// strain `g` since the build (`half_l = L/2`).
#[inline(always)]
fn nonaffine_moved2(p: DVec2, r: DVec2, g: f64, half_l: f64) -> f64 {
    (p - r - DVec2::new(affine_flow_x(g, r.y, half_l), 0.0)).length_squared()
}

/// What every chunk of one evaluation reads.
struct Ctx<'a, P> {
    law: &'a P,
    request: Request,
    pos: &'a [DVec2],
    ref_pos: &'a [DVec2],
    end: &'a [u32],
    diam: &'a [f64],
    ids: &'a [u32],
    class: &'a [u8],
    table: &'a [[Coef; 2]; 2],
    shifts: &'a [DVec2; 16],
    g: f64,
    half_l: f64,
}

/// Forces (and, with `SUMS`, pair sums) of the particles of chunk `c`.
/// `FAST`: the class table and the law's [`PairLaw::force_over_r`].
#[inline(always)]
fn run_chunk<P: PairLaw, const FAST: bool, const SUMS: bool>(
    cx: &Ctx<'_, P>,
    c: usize,
    out: &mut [DVec2],
    list: &[u32],
    part: &mut Partial,
) {
    let base = c * CHUNK;
    let ends = &cx.end[base..base + out.len()];
    if FAST && !SUMS {
        class_chunk(cx, base, out, ends, list);
    } else {
        general_chunk::<P, FAST, SUMS>(cx, base, out, ends, list, part);
    }
    // The list's validity check, a separate pass: in the force loop it
    // would lengthen every particle's work.
    let (g, half_l) = (cx.g, cx.half_l);
    part.moved2 = crate::max_ignoring_nan(
        cx.pos[base..base + out.len()]
            .iter()
            .zip(&cx.ref_pos[base..base + out.len()])
            .map(|(p, r)| nonaffine_moved2(*p, *r, g, half_l)),
    );
}

/// The hot loop: forces from the class table, no pair sums.
///
/// - Branch-free: a listed pair that is not in contact gets a zero factor
///   (about half the entries are; a branch would mispredict).
/// - Two partial sums, over the even and the odd entries, added at the end:
///   a fixed order (the same bits for any thread count) that halves the
///   dependency chain of the accumulation (~12%).
/// - Two entries at a time: their square roots and divisions in one packed
///   instruction each (they share one execution unit, the bottleneck once
///   the accumulation chain is split; ~10%). Packed sqrt and division are
///   IEEE operations: the bits of the scalar form.
/// - Coincident centres are caught after the loop, from the NaN they leave
///   (a test per entry would cost ~8%).
#[inline(always)]
fn class_chunk<P: PairLaw>(
    cx: &Ctx<'_, P>,
    base: usize,
    out: &mut [DVec2],
    ends: &[u32],
    list: &[u32],
) {
    let pos = cx.pos;
    let shifts = cx.shifts;
    let own = &pos[base..base + out.len()];
    let class = &cx.class[base..base + out.len()];
    let mut lo = 0usize;
    for (((f_out, &hi), &p_i), &c_i) in out.iter_mut().zip(ends).zip(own).zip(class) {
        let hi = hi as usize;
        let entries = &list[lo..hi];
        lo = hi;
        let row = &cx.table[usize::from(c_i & 1)];
        let prep = |e: u32| -> (DVec2, f64, &Coef) {
            let co = &row[((e >> CLASS_SHIFT) & 1) as usize];
            let j = (e >> J_SHIFT) as usize;
            debug_assert!(j < pos.len());
            // SAFETY: every entry is written by `build` from the cell grid
            // of the same `n` particles, so `j < n`, and `evaluate` returns
            // early unless `pos.len() == n`. The bounds check was ~4% of
            // the loop's instructions (3-6% of an Euler step).
            #[allow(unsafe_code)]
            let p_j = unsafe { *pos.get_unchecked(j) };
            let sep = p_i - p_j - shifts[(e & IMAGE_MASK) as usize];
            (sep, sep.length_squared(), co)
        };
        let mut acc = [DVec2::ZERO; 2];
        let mut pairs = entries.chunks_exact(2);
        for two in &mut pairs {
            let (sa, ra, ca) = prep(two[0]);
            let (sb, rb, cb) = prep(two[1]);
            let inv = (wide::f64x2::ONE / wide::f64x2::new([ra, rb]).sqrt()).to_array();
            acc[0] += class_force(cx.law, sa, ra, inv[0], ca);
            acc[1] += class_force(cx.law, sb, rb, inv[1], cb);
        }
        for &e in pairs.remainder() {
            let (sep, r2, co) = prep(e);
            acc[0] += class_force(cx.law, sep, r2, 1.0 / r2.sqrt(), co);
        }
        *f_out = acc[0] + acc[1];
    }
    // Coincident centres (never seen in practice) give 0 * inf = NaN in the
    // branch-free sums, and only then is the particle redone on the rare
    // path: one pass over the chunk (in L1), not a test per particle.
    if !out.iter().fold(true, |ok, f| ok & f.is_finite()) {
        let mut lo = 0usize;
        for (k, f_out) in out.iter_mut().enumerate() {
            let hi = ends[k] as usize;
            if !f_out.is_finite() {
                let i = base + k;
                let row = &cx.table[usize::from(cx.class[i])];
                let acc = coincident_sum(cx, i, pos[i], row, &list[lo..hi]);
                *f_out = acc[0] + acc[1];
            }
            lo = hi;
        }
    }
}

/// The general loop: any pair law (`FAST`: the class table with a
/// branch on contact), and with `SUMS` the pair sums. Partial sums as in
/// [`class_chunk`], so that both give the same force bits.
#[inline(always)]
fn general_chunk<P: PairLaw, const FAST: bool, const SUMS: bool>(
    cx: &Ctx<'_, P>,
    base: usize,
    out: &mut [DVec2],
    ends: &[u32],
    list: &[u32],
    part: &mut Partial,
) {
    if SUMS {
        part.sums = PairSums {
            contact_list: std::mem::take(&mut part.sums.contact_list),
            ..PairSums::default()
        };
        part.sums.contact_list.clear();
    }
    let pos = cx.pos;
    let mut lo = 0usize;
    for (k, f_out) in out.iter_mut().enumerate() {
        let i = base + k;
        let hi = ends[k] as usize;
        let entries = &list[lo..hi];
        lo = hi;
        let p_i = pos[i];
        let mut acc = [DVec2::ZERO; 2];
        if FAST {
            let row = &cx.table[usize::from(cx.class[i])];
            for (k, &e) in entries.iter().enumerate() {
                let j = (e >> J_SHIFT) as usize;
                let co = &row[((e >> CLASS_SHIFT) & 1) as usize];
                let sep = p_i - pos[j] - cx.shifts[(e & IMAGE_MASK) as usize];
                let r2 = sep.length_squared();
                if r2 < co.rc2 {
                    let (f, r) = if r2 > 0.0 {
                        let r = r2.sqrt();
                        (sep * cx.law.force_over_r(r2, 1.0 / r, co.d_ij, &co.law), r)
                    } else {
                        (coincident_force(cx, i, j, co.d_ij), 0.0)
                    };
                    acc[k & 1] += f;
                    if SUMS && i < j {
                        part.sums
                            .add_pair(cx.request, || cx.law.energy(r, co.d_ij), sep, f, i, j);
                    }
                }
            }
        } else {
            let d_i = cx.diam[i];
            for (k, &e) in entries.iter().enumerate() {
                let j = (e >> J_SHIFT) as usize;
                let sep = p_i - pos[j] - cx.shifts[(e & IMAGE_MASK) as usize];
                let d_ij = contact_distance(d_i, cx.diam[j]);
                if let Some((f, r)) =
                    crate::forces::pair_force(cx.law, sep, d_ij, cx.ids[i], cx.ids[j])
                {
                    acc[k & 1] += f;
                    if SUMS && i < j {
                        part.sums
                            .add_pair(cx.request, || cx.law.energy(r, d_ij), sep, f, i, j);
                    }
                }
            }
        }
        *f_out = acc[0] + acc[1];
    }
}

/// The force on `i` of a listed pair at separation `sep` (`r2 = |sep|^2`,
/// `inv_r = 1/r`): `(F(r)/r) r_ij` inside the cutoff, else 0, as a select
/// (no branch; the law's value beyond the cutoff is discarded).
#[inline(always)]
fn class_force<P: PairLaw>(law: &P, sep: DVec2, r2: f64, inv_r: f64, co: &Coef) -> DVec2 {
    let m = law.force_over_r(r2, inv_r, co.d_ij, &co.law);
    sep * if r2 < co.rc2 { m } else { 0.0 }
}

/// The two partial sums of the branch-free loop for a particle whose list
/// holds a pair with coincident centres (or a non-finite position): the
/// same terms, with the coincident ones by [`coincident_force`].
#[cold]
fn coincident_sum<P: PairLaw>(
    cx: &Ctx<'_, P>,
    i: usize,
    p_i: DVec2,
    row: &[Coef; 2],
    entries: &[u32],
) -> [DVec2; 2] {
    let mut acc = [DVec2::ZERO; 2];
    for (k, &e) in entries.iter().enumerate() {
        let j = (e >> J_SHIFT) as usize;
        let co = &row[((e >> CLASS_SHIFT) & 1) as usize];
        let sep = p_i - cx.pos[j] - cx.shifts[(e & IMAGE_MASK) as usize];
        let r2 = sep.length_squared();
        acc[k & 1] += if r2 == 0.0 {
            coincident_force(cx, i, j, co.d_ij)
        } else {
            class_force(cx.law, sep, r2, 1.0 / r2.sqrt(), co)
        };
    }
    acc
}

/// Force on `i` from `j` at coincident centres: [`crate::forces::coincident_force`].
#[cold]
fn coincident_force<P: PairLaw>(cx: &Ctx<'_, P>, i: usize, j: usize, d_ij: f64) -> DVec2 {
    crate::forces::coincident_force(cx.law, d_ij, cx.ids[i], cx.ids[j])
}

fn run_all<P: PairLaw, const FAST: bool, const SUMS: bool>(
    cx: &Ctx<'_, P>,
    forces: &mut [DVec2],
    lists: &[Vec<u32>],
    partials: &mut [Partial],
) {
    forces
        .par_chunks_mut(CHUNK)
        .zip(lists.par_iter())
        .zip(partials.par_iter_mut())
        .enumerate()
        .for_each(|(c, ((out, list), part))| run_chunk::<P, FAST, SUMS>(cx, c, out, list, part));
}

/// As [`run_all`] (forces only), then each chunk's update while its forces
/// are still in cache, in the same parallel loop: the loop of every time
/// step, on the spinning pool when there is one (see [`crate::spin`]), else
/// on rayon. Each chunk writes only its own outputs, so the bits are the
/// same either way.
#[allow(clippy::too_many_arguments)]
fn run_all_then<P: PairLaw, const FAST: bool>(
    pool: Option<&mut SpinPool>,
    cx: &Ctx<'_, P>,
    forces: &mut [DVec2],
    lists: &[Vec<u32>],
    partials: &mut [Partial],
    out: &mut [DVec2],
    update: &dyn BlockUpdate,
) {
    let chunk = |c: usize, f: &mut [DVec2], out: &mut [DVec2], part: &mut Partial| {
        run_chunk::<P, FAST, false>(cx, c, f, &lists[c], part);
        part.update = update.update(c * CHUNK, f, out);
    };
    let Some(pool) = pool else {
        forces
            .par_chunks_mut(CHUNK)
            .zip(out.par_chunks_mut(CHUNK))
            .zip(partials.par_iter_mut())
            .enumerate()
            .for_each(|(c, ((f, out), part))| chunk(c, f, out, part));
        return;
    };
    let n_chunks = forces.len().div_ceil(CHUNK);
    let (forces, out) = (Chunks::new(forces, CHUNK), Chunks::new(out, CHUNK));
    let partials = Chunks::new(&mut partials[..n_chunks], 1);
    pool.run(n_chunks, &|c| {
        // SAFETY: `SpinPool::run` calls this job once per chunk index.
        #[allow(unsafe_code)]
        let (f, out, part) = unsafe { (forces.get(c), out.get(c), partials.get(c)) };
        chunk(c, f, out, &mut part[0]);
    });
}

impl<P: PairLaw + 'static> ForceField for VerletList<P> {
    fn prepare(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        hint: StepHint,
    ) -> Result<(), CoreError> {
        let stale = !self.built || particles.len() != self.n || bx.length != self.grid_len || {
            let g = (bx.strain - self.build_strain)
                .abs()
                .max((hint.strain_ahead - self.build_strain).abs());
            // A bound from the last measurement and the caller's bound on
            // the motion since: with D = r - r_build - g (y_build - L/2) x,
            // a step that moves r by the flow at its height plus e changes
            // D by e + dg (y - y_build) x, so |D| grows at most to
            // |D| (1 + |dg|) + |e|. The margin covers rounding (ulps of L and
            // of the strain), so a bound that passes means the exact scan
            // would pass too: the same rebuild steps either way.
            let bound = self
                .moved_bound
                .zip(hint.moved_since_prepare)
                .map(|((a, s), e)| {
                    let margin = 1e-9 + 16.0 * f64::EPSILON * bx.length * (1.0 + bx.strain.abs());
                    a * (1.0 + (bx.strain - s).abs()) + e + margin
                });
            match bound {
                Some(b) if b.is_finite() && self.covers(b + hint.displacement_ahead, g) => {
                    self.moved_bound = Some((b, bx.strain));
                    false
                }
                _ => {
                    self.scans += 1;
                    let moved = self.max_moved2(&particles.pos, bx.strain).sqrt();
                    self.moved_bound = Some((moved, bx.strain));
                    !self.covers(moved + hint.displacement_ahead, g)
                }
            }
        };
        if stale {
            self.rebuild(particles, bx, hint)?;
            self.moved_bound = Some((0.0, bx.strain));
        }
        Ok(())
    }

    fn invalidate(&mut self) {
        self.built = false;
        self.moved_bound = None;
    }

    fn compute(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        request: Request,
        forces: &mut [DVec2],
    ) -> Result<PairSums, ForceError> {
        self.evaluate(particles, pos, bx, request, forces, None)
            .map(|(sums, _)| sums)
    }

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
        self.evaluate(
            particles,
            pos,
            bx,
            Request::FORCES,
            forces,
            Some((out, update)),
        )
        .map(|(_, worst)| worst)
    }

    fn rebuilds(&self) -> u64 {
        self.rebuilds
    }

    fn build_seconds(&self) -> f64 {
        self.build_seconds
    }

    fn build_state(&self) -> Option<BuildState> {
        self.built.then(|| BuildState {
            positions: self.ref_pos.clone(),
            strain: self.build_strain,
            skin: self.skin_used,
        })
    }

    fn restore_build(
        &mut self,
        particles: &mut Particles,
        length: f64,
        state: &BuildState,
    ) -> Result<(), CoreError> {
        particles.validate()?;
        let bx = LeesEdwardsBox::new(length, state.strain);
        if !(state.skin.is_finite() && state.skin >= 0.0 && state.strain.is_finite()) {
            return Err(CoreError::InvalidParameter {
                name: "build state",
                value: format!("skin {}, strain {}", state.skin, state.strain),
                expected: "a finite skin >= 0 and a finite strain",
            });
        }
        let n = particles.len();
        if n >= MAX_PARTICLES || length < 2.0 * particles.max_diameter() {
            // The ordinary build reports these.
            return self.rebuild(particles, &bx, StepHint::default());
        }
        self.n = n;
        self.d_max = self.law.cutoff(particles.max_diameter());
        self.skin_used = state.skin.min(0.5 * (length - self.d_max));
        // The positions are those the build saw, already wrapped: no wrap
        // here, so the grid, the cell order and the list come out the same.
        let start = std::time::Instant::now();
        self.build(particles, &bx);
        self.build_seconds += start.elapsed().as_secs_f64();
        self.moved_bound = None;
        Ok(())
    }
}
