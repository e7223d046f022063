//! The Lees–Edwards cell grid: a spatial index of wrapped positions that finds
//! every periodic image of every particle within a radius, including images
//! across the sheared top/bottom boundary.
//!
//! Across that boundary the row of cells above is displaced by the offset
//! `delta`, so the search there is centred on the column that holds
//! `x - my delta`, not on `x`'s own column. Boxes too small for a
//! `(2k+1) x (2k+1)` search without visiting a cell twice fall back to one
//! cell holding every particle, searched over all nearby images.

use glam::DVec2;
use rayon::prelude::*;

use crate::CoreError;
use crate::error::ForceError;
use crate::forces::{ForceField, PairSums, Request, StepHint, check_lengths, pair_force};
use crate::geometry::LeesEdwardsBox;
use crate::pair::PairLaw;
use crate::particles::Particles;
use crate::reduce::{PAR_MIN, gather};

/// Relative slack on cell sizes and search ranges, so that no rounding at a
/// cell edge can hide a pair.
const CELL_SLACK: f64 = 1e-9;

/// `x.round() as i32` (half away from zero) for `|x| < 2^31`, inline:
/// baseline x86-64 has no rounding instruction, so `f64::round` is a libm
/// call, made for every candidate of a neighbour search.
#[inline]
fn round_to_i32(x: f64) -> i32 {
    let t = x as i32; // truncates toward zero
    let r = x - f64::from(t); // exact
    if r >= 0.5 {
        t + 1
    } else if r <= -0.5 {
        t - 1
    } else {
        t
    }
}

/// A square grid of `n x n` cells over `[0, L)^2` holding particle indices.
#[derive(Clone, Debug, Default)]
pub struct CellGrid {
    length: f64,
    offset: f64,
    n: usize,
    width: f64,
    wrapped: Vec<DVec2>,
    cell_start: Vec<u32>,
    cell_particles: Vec<u32>,
    cell_of: Vec<u32>,
    /// Scratch of the counting sort (kept, so a rebuild does not allocate).
    fill: Vec<u32>,
    /// Scratch: memory index of each id.
    by_id: Vec<u32>,
    /// `cell_particles` is `0..N` (after [`follow_cell_order`](Self::follow_cell_order)):
    /// a search reads each cell's run of positions directly.
    in_cell_order: bool,
}

impl CellGrid {
    /// An empty grid; call [`rebuild`](Self::rebuild) before use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Index the positions `pos` (any images) of the box `bx`, with cells no
    /// smaller than `min_cell_size`. Within a cell, particles keep their
    /// order in `pos`.
    pub fn rebuild(&mut self, pos: &[DVec2], bx: &LeesEdwardsBox, min_cell_size: f64) {
        self.rebuild_ordered(pos, None, bx, min_cell_size);
    }

    /// As [`rebuild`](Self::rebuild), but within a cell particles are ordered
    /// by `ids` (a permutation of `0..N`), so that [`cell_order`](Self::cell_order)
    /// depends on the positions and ids only, not on the memory order: a run
    /// restarted from a checkpoint (written in id order) then sorts into
    /// exactly the order of the run that was never interrupted.
    pub fn rebuild_with_ids(
        &mut self,
        pos: &[DVec2],
        ids: &[u32],
        bx: &LeesEdwardsBox,
        min_cell_size: f64,
    ) {
        self.rebuild_ordered(pos, Some(ids), bx, min_cell_size);
    }

    fn rebuild_ordered(
        &mut self,
        pos: &[DVec2],
        ids: Option<&[u32]>,
        bx: &LeesEdwardsBox,
        min_cell_size: f64,
    ) {
        self.in_cell_order = false;
        self.length = bx.length;
        self.offset = bx.lees_edwards_offset();
        let n = (bx.length / (min_cell_size * (1.0 + CELL_SLACK))).floor();
        self.n = if n.is_finite() && n >= 3.0 {
            n as usize
        } else {
            1
        };
        self.width = bx.length / self.n as f64;
        self.wrapped.clear();
        self.wrapped
            .par_extend(pos.par_iter().with_min_len(PAR_MIN).map(|&p| bx.wrap(p)));
        let n_cells = self.n * self.n;
        self.cell_of.clear();
        let (n_side, width) = (self.n, self.width);
        self.cell_of
            .par_extend(self.wrapped.par_iter().with_min_len(PAR_MIN).map(|p| {
                let cx = ((p.x / width) as usize).min(n_side - 1);
                let cy = ((p.y / width) as usize).min(n_side - 1);
                (cy * n_side + cx) as u32
            }));
        // Stable counting sort of particle indices by cell.
        self.cell_start.clear();
        self.cell_start.resize(n_cells + 1, 0);
        for &c in &self.cell_of {
            self.cell_start[c as usize + 1] += 1;
        }
        for c in 0..n_cells {
            self.cell_start[c + 1] += self.cell_start[c];
        }
        self.cell_particles.clear();
        self.cell_particles.resize(pos.len(), 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.cell_start[..n_cells]);
        let fill = &mut self.fill;
        let mut place = |i: usize| {
            let slot = &mut fill[self.cell_of[i] as usize];
            self.cell_particles[*slot as usize] = i as u32;
            *slot += 1;
        };
        match ids {
            Some(ids) if ids.len() == pos.len() => {
                // Visit particles in id order (ids outside 0..N fall back to memory order).
                let mut by_id = std::mem::take(&mut self.by_id);
                by_id.clear();
                by_id.resize(pos.len(), u32::MAX);
                for (i, &id) in ids.iter().enumerate() {
                    if let Some(slot) = by_id.get_mut(id as usize) {
                        *slot = i as u32;
                    }
                }
                if by_id.iter().all(|&i| i != u32::MAX) {
                    by_id.iter().for_each(|&i| place(i as usize));
                } else {
                    (0..pos.len()).for_each(&mut place);
                }
                self.by_id = by_id;
            }
            _ => (0..pos.len()).for_each(&mut place),
        }
    }

    /// The grid after the indexed particles have been reordered into
    /// [`cell_order`](Self::cell_order): particle `k` is now the one that
    /// was `cell_order()[k]`. The same grid as a [`rebuild`](Self::rebuild)
    /// of the reordered positions with the same box and cell size (the
    /// wrapped positions and cells are permuted, and in cell order a stable
    /// counting sort is the identity), without the second sort. `scratch`
    /// is any buffer (its contents are replaced): the caller's, so that the
    /// grid holds no third array of positions (16 bytes per particle).
    pub fn follow_cell_order(&mut self, scratch: &mut Vec<DVec2>) {
        let order = &self.cell_particles;
        gather(scratch, &self.wrapped, order);
        std::mem::swap(&mut self.wrapped, scratch);
        gather(&mut self.fill, &self.cell_of, order);
        std::mem::swap(&mut self.cell_of, &mut self.fill);
        self.cell_particles
            .par_iter_mut()
            .with_min_len(PAR_MIN)
            .enumerate()
            .for_each(|(k, slot)| *slot = k as u32);
        self.in_cell_order = true;
    }

    /// Cells per side (1 when the box is too small for a cell search).
    pub fn cells_per_side(&self) -> usize {
        self.n
    }

    /// Side of one cell.
    pub fn cell_width(&self) -> f64 {
        self.width
    }

    /// Particle indices in cell order (row by row from the bottom, cells left
    /// to right, stable within a cell): the order neighbour lists sort into.
    pub fn cell_order(&self) -> &[u32] {
        &self.cell_particles
    }

    /// The wrapped position of particle `i` as indexed.
    pub fn wrapped(&self, i: usize) -> DVec2 {
        self.wrapped[i]
    }

    /// Visit every image of every indexed particle `j` (except `j = skip`)
    /// within distance `radius` of the point `p`: `visit(j, sep, mx, my)` with
    /// `sep = p - (r_j + mx a + my b)`, `a = (L, 0)`, `b = (delta, L)` and
    /// `r_j` the wrapped position. `p` must lie in `[0, L)^2` and
    /// `radius < L`.
    pub fn for_each_image_within(
        &self,
        p: DVec2,
        radius: f64,
        skip: Option<usize>,
        mut visit: impl FnMut(usize, DVec2, i32, i32),
    ) {
        let r2_max = radius * radius;
        self.for_each_candidate(p, radius, |j, sep, mx, my| {
            if sep.length_squared() < r2_max && Some(j) != skip {
                visit(j, sep, mx, my);
            }
        });
    }

    /// As [`for_each_image_within`](Self::for_each_image_within), but
    /// `visit` sees every candidate image of the cells searched, also those
    /// farther than `radius` (a superset; the caller tests the distance),
    /// and every particle, also the one at `p` itself (the caller excludes
    /// it). For a caller that makes its own, finer distance test without a
    /// branch: one test per candidate instead of two, neither mispredicted.
    ///
    /// The cells of one row that lie in the same x-image are contiguous in
    /// the cell order, so each row is one loop (two where it crosses the
    /// box edge), not one per cell: fewer loop exits, which mispredict.
    pub fn for_each_candidate(
        &self,
        p: DVec2,
        radius: f64,
        mut visit: impl FnMut(usize, DVec2, i32, i32),
    ) {
        let (l, delta, n) = (self.length, self.offset, self.n);
        let k = ((radius * (1.0 + CELL_SLACK) / self.width).ceil() as usize).max(1);
        let mut try_image = |j: usize, my: i32, mx: i32| {
            let q = self.wrapped[j];
            let sep = DVec2::new(
                p.x - q.x - f64::from(my) * delta - f64::from(mx) * l,
                p.y - q.y - f64::from(my) * l,
            );
            visit(j, sep, mx, my);
        };
        if n == 1 || 2 * k + 1 > n {
            // Small box: every particle, the three image rows, and the three
            // x-images nearest to p in each row.
            for j in 0..self.wrapped.len() {
                let q = self.wrapped[j];
                for my in -1..=1 {
                    let dx0 = p.x - q.x - f64::from(my) * delta;
                    let m0 = round_to_i32(dx0 / l);
                    for mx in (m0 - 1)..=(m0 + 1) {
                        try_image(j, my, mx);
                    }
                }
            }
            return;
        }
        let (k, ni) = (k as i64, n as i64);
        let cy = ((p.y / self.width) as i64).min(ni - 1);
        for row in (cy - k)..=(cy + k) {
            // Rows span fewer than n cells around p, so my is -1, 0 or 1
            // (two compares, not an integer division: this runs for every
            // row of every particle at each rebuild).
            let my = i32::from(row >= ni) - i32::from(row < 0);
            let row_j = (row - i64::from(my) * ni) as usize;
            // Centre of the search in j's own frame: t = x - my delta,
            // wrapped as xc = t - s L. p.x and delta lie in [0, L), so one
            // add or subtract wraps t.
            let t = p.x - f64::from(my) * delta;
            let (xc, s) = if t < 0.0 {
                let x = t + l;
                if x < l { (x, -1) } else { (0.0, 0) }
            } else if t >= l {
                (t - l, 1)
            } else {
                (t, 0)
            };
            let shift_y = f64::from(my) * l;
            let cx = ((xc / self.width) as i64).min(ni - 1);
            let row_cells = &self.cell_start[row_j * n..=(row_j + 1) * n];
            // Columns cx - k ..= cx + k, in runs of one x-image each:
            // mx = floor(col / n) + s for every particle of the run.
            let mut c0 = cx - k;
            while c0 <= cx + k {
                // The x-image of column c0 (-1, 0 or 1, as for the rows).
                let q = i64::from(c0 >= ni) - i64::from(c0 < 0);
                let c1 = (cx + k).min((q + 1) * ni - 1);
                let mx = q as i32 + s;
                let shift_x = f64::from(my) * delta + f64::from(mx) * l;
                let range = row_cells[(c0 - q * ni) as usize] as usize
                    ..row_cells[(c1 - q * ni) as usize + 1] as usize;
                if self.in_cell_order {
                    // The run's particles are `range` itself: no index load.
                    for (j, q) in range.clone().zip(&self.wrapped[range]) {
                        visit(
                            j,
                            DVec2::new(p.x - q.x - shift_x, p.y - q.y - shift_y),
                            mx,
                            my,
                        );
                    }
                } else {
                    for &j in &self.cell_particles[range] {
                        let j = j as usize;
                        let q = self.wrapped[j];
                        visit(
                            j,
                            DVec2::new(p.x - q.x - shift_x, p.y - q.y - shift_y),
                            mx,
                            my,
                        );
                    }
                }
                c0 = c1 + 1;
            }
        }
    }

    /// Every pair `(i, j)`, `i < j`, of indexed particles with an image
    /// closer than `radius`, one entry per image, sorted.
    pub fn pairs_within(&self, radius: f64) -> Vec<(u32, u32)> {
        let mut pairs = Vec::new();
        for i in 0..self.wrapped.len() {
            self.for_each_image_within(self.wrapped[i], radius, Some(i), |j, _, _, _| {
                if j > i {
                    pairs.push((i as u32, j as u32));
                }
            });
        }
        pairs.sort_unstable();
        pairs
    }
}

/// The simple reference force path: a fresh cell grid at every evaluation and
/// a sequential loop over pairs. Slower than [`VerletList`](crate::VerletList)
/// and kept as the tested reference for it.
#[derive(Clone, Debug, Default)]
pub struct CellGridForces<P> {
    /// The pair law.
    pub law: P,
    grid: CellGrid,
}

impl<P: PairLaw> CellGridForces<P> {
    /// A cell-grid field for `law`.
    pub fn new(law: P) -> Self {
        Self {
            law,
            grid: CellGrid::new(),
        }
    }
}

impl<P: PairLaw> ForceField for CellGridForces<P> {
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
        let d_max = particles.max_diameter();
        let range = self.law.cutoff(d_max);
        self.grid.rebuild(pos, bx, range);
        forces.fill(DVec2::ZERO);
        let mut sums = PairSums::default();
        let grid = &self.grid;
        for i in 0..pos.len() {
            let d_i = particles.diameter[i];
            grid.for_each_image_within(grid.wrapped(i), range, Some(i), |j, sep, _, _| {
                if j < i {
                    return;
                }
                let d_ij = crate::pair::contact_distance(d_i, particles.diameter[j]);
                if let Some((f, r)) =
                    pair_force(&self.law, sep, d_ij, particles.id[i], particles.id[j])
                {
                    forces[i] += f;
                    forces[j] -= f;
                    sums.add_pair(request, || self.law.energy(r, d_ij), sep, f, i, j);
                }
            });
        }
        Ok(sums)
    }
}
