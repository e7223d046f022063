//! The `n x n` grid of docs/analysis.md ("Line correlations") and the binning of particle centres onto it.

use glam::DVec2;
use jam_core::LeesEdwardsBox;

use crate::error::{CorrError, Result};
use crate::validate::{check_box, check_inputs, check_positive};

/// Largest number of boxes per side a grid may have (`2^14`).
///
/// A row costs `O(n log n)` and a frame `O(n^2 log n)`; beyond this the cost
/// (and any per-box array) explodes, so a finer grid is refused with
/// [`CorrError::GridTooFine`].
pub const MAX_GRID_N: usize = 1 << 14;

/// What to do when two particle centres fall into the same grid box.
///
/// No particle is ever dropped silently.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OnCollision {
    /// Fail with [`CorrError::Collision`], naming the box and both particles.
    #[default]
    Fail,
    /// Try `n + 1`, `n + 2`, ... up to and including `max_n` boxes per side and
    /// keep the first grid with at most one centre per box; fail with
    /// [`CorrError::RefinementExhausted`] if none has.
    Refine {
        /// The finest grid to try (at most [`MAX_GRID_N`]).
        max_n: usize,
    },
}

/// How the number of boxes per side is chosen.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridSize {
    /// The largest box side: `n = ceil(L / h_max)`, so `h = L/n <= h_max`.
    MaxSide(f64),
    /// Exactly this many boxes per side.
    Boxes(usize),
}

/// The grid of the line correlations: its size and the collision policy.
///
/// The default is `h_max = 0.5` and [`OnCollision::Fail`].
///
/// ```
/// use jam_corr::{GridSpec, GridSize, OnCollision};
/// let spec = GridSpec::default();
/// assert_eq!(spec.size, GridSize::MaxSide(0.5));
/// assert_eq!(spec.base_n(601.1)?, 1203);
/// let fine = GridSpec::with_h_max(0.25).refine(3000);
/// assert_eq!(fine.on_collision, OnCollision::Refine { max_n: 3000 });
/// # Ok::<(), jam_corr::CorrError>(())
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridSpec {
    /// How `n` is chosen.
    pub size: GridSize,
    /// What a doubly occupied box does.
    pub on_collision: OnCollision,
}

impl Default for GridSpec {
    fn default() -> Self {
        Self {
            size: GridSize::MaxSide(0.5),
            on_collision: OnCollision::Fail,
        }
    }
}

impl GridSpec {
    /// Boxes of side at most `h_max`, failing on a collision.
    pub fn with_h_max(h_max: f64) -> Self {
        Self {
            size: GridSize::MaxSide(h_max),
            on_collision: OnCollision::Fail,
        }
    }

    /// Exactly `n` boxes per side, failing on a collision.
    pub fn with_n(n: usize) -> Self {
        Self {
            size: GridSize::Boxes(n),
            on_collision: OnCollision::Fail,
        }
    }

    /// The same size, refining up to `max_n` boxes per side on a collision.
    pub fn refine(self, max_n: usize) -> Self {
        Self {
            on_collision: OnCollision::Refine { max_n },
            ..self
        }
    }

    /// The first grid tried for a box of side `length`: `ceil(L / h_max)` or
    /// the fixed `n`. Errors for a non-positive `h_max`, `L` or `n`, and for
    /// `n > MAX_GRID_N`.
    pub fn base_n(&self, length: f64) -> Result<usize> {
        check_positive("L", length)?;
        let n = match self.size {
            GridSize::MaxSide(h_max) => {
                check_positive("h_max", h_max)?;
                let n = (length / h_max).ceil();
                if n > MAX_GRID_N as f64 {
                    return Err(CorrError::GridTooFine {
                        n: if n < usize::MAX as f64 {
                            n as usize
                        } else {
                            usize::MAX
                        },
                        max: MAX_GRID_N,
                    });
                }
                (n as usize).max(1)
            }
            GridSize::Boxes(n) => {
                if n == 0 {
                    return Err(CorrError::InvalidParameter {
                        name: "n",
                        value: "0".into(),
                        expected: "at least one box per side",
                    });
                }
                n
            }
        };
        check_n(n)?;
        if let OnCollision::Refine { max_n } = self.on_collision {
            check_n(max_n)?;
        }
        Ok(n)
    }

    /// The smallest `n >= base_n(L)` (at most `max_n` under
    /// [`OnCollision::Refine`]) on which *every* frame has at most one particle
    /// centre per box, so that all frames can be pooled on one grid.
    ///
    /// All frames must have the same box side. A finer grid is not always
    /// free of collisions where a coarser one was (the boxes do not nest), so
    /// every frame is checked again at the final `n`.
    ///
    /// ```
    /// use jam_corr::GridSpec;
    /// use jam_core::LeesEdwardsBox;
    /// use glam::DVec2;
    /// let bx = LeesEdwardsBox::new(2.0, 0.0);
    /// // 0.1 and 0.45 share a box of side 0.5 but not one of side 2/5.
    /// let a = [DVec2::new(0.1, 0.1), DVec2::new(0.45, 0.1)];
    /// let b = [DVec2::new(1.1, 1.1)];
    /// let n = GridSpec::default().refine(10).resolve_n(&[(&a[..], bx), (&b[..], bx)])?;
    /// assert_eq!(n, 5);
    /// # Ok::<(), jam_corr::CorrError>(())
    /// ```
    pub fn resolve_n(&self, frames: &[(&[DVec2], LeesEdwardsBox)]) -> Result<usize> {
        let Some((_, first_box)) = frames.first() else {
            return Err(CorrError::NoData("no frames to choose a grid for"));
        };
        let length = first_box.length;
        let n_start = self.base_n(length)?;
        let mut binning = RowBinning::default();
        let mut wrapped = Vec::new();
        let mut n = n_start;
        'grid: loop {
            for (pos, bx) in frames {
                check_box(bx)?;
                if bx.length != length {
                    return Err(CorrError::Incompatible(format!(
                        "frames with box sides {length} and {} cannot share one grid",
                        bx.length
                    )));
                }
                wrap_into(pos, bx, &mut wrapped)?;
                if let Err(c) = binning.bin(&wrapped, length, n) {
                    match self.on_collision {
                        OnCollision::Refine { max_n } if n < max_n => {
                            n += 1;
                            continue 'grid;
                        }
                        OnCollision::Refine { max_n } => {
                            return Err(c.exhausted(n_start, max_n));
                        }
                        OnCollision::Fail => return Err(c.into_error(length, n)),
                    }
                }
            }
            return Ok(n);
        }
    }
}

fn check_n(n: usize) -> Result<()> {
    if n > MAX_GRID_N {
        Err(CorrError::GridTooFine { n, max: MAX_GRID_N })
    } else {
        Ok(())
    }
}

/// Wrap `pos` into `[0, L)^2` through the Lees–Edwards images, into `out`,
/// checking that every coordinate is finite.
pub(crate) fn wrap_into(pos: &[DVec2], bx: &LeesEdwardsBox, out: &mut Vec<DVec2>) -> Result<()> {
    out.clear();
    out.reserve(pos.len());
    for (index, p) in pos.iter().enumerate() {
        if !p.is_finite() {
            return Err(CorrError::NonFinite {
                what: "position",
                index,
                x: p.x,
                y: p.y,
            });
        }
        out.push(bx.wrap(*p));
    }
    Ok(())
}

/// Validate one frame's inputs and wrap its positions (shared by both correlators).
pub(crate) fn prepare_frame(
    pos: &[DVec2],
    dv: &[DVec2],
    bx: &LeesEdwardsBox,
    wrapped: &mut Vec<DVec2>,
) -> Result<()> {
    check_box(bx)?;
    check_inputs(pos, dv)?;
    wrap_into(pos, bx, wrapped)
}

/// Box index along one axis of a coordinate in `[0, L)`: `floor(x n / L)`,
/// clamped to `n - 1` against rounding.
#[inline]
pub(crate) fn box_index(x: f64, length: f64, n: usize) -> usize {
    let c = (x / length * n as f64) as usize;
    c.min(n - 1)
}

/// Two particles found in one box.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Clash {
    pub ix: usize,
    pub iy: usize,
    pub first: usize,
    pub second: usize,
}

impl Clash {
    pub(crate) fn into_error(self, length: f64, n: usize) -> CorrError {
        CorrError::Collision {
            ix: self.ix,
            iy: self.iy,
            n,
            h: length / n as f64,
            first: self.first,
            second: self.second,
        }
    }

    pub(crate) fn exhausted(self, n_start: usize, max_n: usize) -> CorrError {
        CorrError::RefinementExhausted {
            n_start,
            max_n,
            ix: self.ix,
            iy: self.iy,
            first: self.first,
            second: self.second,
        }
    }
}

/// Particles sorted into rows (a stable counting sort), with their columns,
/// and the check that no box holds two centres. Buffers are reused.
#[derive(Debug, Default, Clone)]
pub(crate) struct RowBinning {
    /// Boxes per side of the last successful binning.
    pub n: usize,
    /// `row_start[j]..row_start[j + 1]` indexes `order` for row `j`.
    pub row_start: Vec<usize>,
    /// Particle indices, row by row, in input order within a row.
    pub order: Vec<u32>,
    /// Column of each particle (by particle index).
    pub col: Vec<u32>,
    /// Row of each particle (by particle index).
    row: Vec<u32>,
    /// Occupant of each box of the current row (`u32::MAX` = empty).
    occupant: Vec<u32>,
}

impl RowBinning {
    /// Bin wrapped positions onto an `n x n` grid over `[0, L)^2`. On a
    /// collision returns the first one found (lowest row; within it the first
    /// particle, in input order, that finds its box taken).
    pub(crate) fn bin(&mut self, wrapped: &[DVec2], length: f64, n: usize) -> Result<(), Clash> {
        let count = wrapped.len();
        self.n = 0;
        self.col.clear();
        self.row.clear();
        self.row_start.clear();
        self.row_start.resize(n + 1, 0);
        for p in wrapped {
            let ix = box_index(p.x, length, n);
            let iy = box_index(p.y, length, n);
            self.col.push(ix as u32);
            self.row.push(iy as u32);
            self.row_start[iy + 1] += 1;
        }
        for j in 0..n {
            self.row_start[j + 1] += self.row_start[j];
        }
        self.order.clear();
        self.order.resize(count, 0);
        // Stable counting sort: `fill[j]` is the next free slot of row j.
        let mut fill = std::mem::take(&mut self.occupant);
        fill.clear();
        fill.extend(self.row_start[..n].iter().map(|&s| s as u32));
        for (p, &iy) in self.row.iter().enumerate() {
            let slot = &mut fill[iy as usize];
            self.order[*slot as usize] = p as u32;
            *slot += 1;
        }
        // Collision check, row by row.
        let mut occupant = fill;
        occupant.clear();
        occupant.resize(n, u32::MAX);
        let mut clash = None;
        'rows: for j in 0..n {
            let members = &self.order[self.row_start[j]..self.row_start[j + 1]];
            for &p in members {
                let ix = self.col[p as usize] as usize;
                if occupant[ix] != u32::MAX {
                    clash = Some(Clash {
                        ix,
                        iy: j,
                        first: occupant[ix] as usize,
                        second: p as usize,
                    });
                    break 'rows;
                }
                occupant[ix] = p;
            }
            for &p in members {
                occupant[self.col[p as usize] as usize] = u32::MAX;
            }
        }
        self.occupant = occupant;
        match clash {
            Some(c) => Err(c),
            None => {
                self.n = n;
                Ok(())
            }
        }
    }

    /// Particle indices of row `j`, in input order.
    #[inline]
    pub(crate) fn row_members(&self, j: usize) -> &[u32] {
        &self.order[self.row_start[j]..self.row_start[j + 1]]
    }
}
