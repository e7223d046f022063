//! The error type of jam-corr.

use thiserror::Error;

/// Everything that can go wrong when binning, correlating or pooling.
///
/// Every variant says what was wrong and, where there is one, what to do
/// instead. No routine of this crate returns NaN in place of an error for
/// missing data: see [`CorrError::NoData`].
#[derive(Debug, Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CorrError {
    /// `positions` and `dv` have different lengths.
    #[error(
        "{positions} positions but {dv} nonaffine velocities: the slices must have one entry per particle"
    )]
    LengthMismatch {
        /// Length of the positions slice.
        positions: usize,
        /// Length of the `dv` slice.
        dv: usize,
    },
    /// A coordinate of a position, a velocity or a window centre is NaN or infinite.
    #[error("non-finite {what} of entry {index}: ({x}, {y})")]
    NonFinite {
        /// Which input: `"position"`, `"dv"` or `"window centre"`.
        what: &'static str,
        /// Index of the offending entry in its slice.
        index: usize,
        /// Its x component.
        x: f64,
        /// Its y component.
        y: f64,
    },
    /// A parameter is out of range (zero, negative, NaN or infinite).
    #[error("invalid {name} = {value}: {expected}")]
    InvalidParameter {
        /// The parameter as the user spells it (`h_max`, `L`, `dr`, ...).
        name: &'static str,
        /// Its value, printed.
        value: String,
        /// What was expected instead.
        expected: &'static str,
    },
    /// The grid asked for has more than [`MAX_GRID_N`](crate::MAX_GRID_N) boxes per side.
    #[error("grid of {n} x {n} boxes is too fine (at most {max} per side): use a larger h_max")]
    GridTooFine {
        /// Boxes per side that were asked for.
        n: usize,
        /// The cap, [`MAX_GRID_N`](crate::MAX_GRID_N).
        max: usize,
    },
    /// Two particle centres fell into the same grid box.
    #[error(
        "particles {first} and {second} share grid box (ix = {ix}, iy = {iy}) of the {n} x {n} grid \
         (box side h = {h}); no particle is dropped: use a smaller h_max, or OnCollision::Refine \
         (for a set of frames, GridSpec::resolve_n)"
    )]
    Collision {
        /// Column of the box (along x), `0..n`.
        ix: usize,
        /// Row of the box (along y), `0..n`.
        iy: usize,
        /// Boxes per side of the grid that failed.
        n: usize,
        /// Box side `L/n`.
        h: f64,
        /// The particle that occupied the box first (the lower index).
        first: usize,
        /// The particle that found the box occupied.
        second: usize,
    },
    /// Refinement reached its limit and every grid tried had a doubly occupied box.
    #[error(
        "no grid from {n_start} to {max_n} boxes per side has at most one particle per box; \
         on the last ({max_n}) particles {first} and {second} share box (ix = {ix}, iy = {iy}): \
         raise max_n or look for coincident particles"
    )]
    RefinementExhausted {
        /// The first grid tried.
        n_start: usize,
        /// The last grid tried (`OnCollision::Refine { max_n }`).
        max_n: usize,
        /// Column of the shared box on the last grid.
        ix: usize,
        /// Row of the shared box on the last grid.
        iy: usize,
        /// The particle that occupied the box first (the lower index).
        first: usize,
        /// The particle that found the box occupied.
        second: usize,
    },
    /// Two accumulators (or an accumulator and a frame) with different grids,
    /// box sides or window parameters cannot be pooled.
    #[error("incompatible accumulators: {0}")]
    Incompatible(String),
    /// Nothing to form a ratio from (no frames, no occupied boxes, no particles).
    #[error("no data: {0}")]
    NoData(&'static str),
    /// The FFT library refused a buffer (an internal error: please report it).
    #[error("FFT failed: {0}")]
    Fft(String),
}

/// Result alias of this crate.
pub type Result<T, E = CorrError> = std::result::Result<T, E>;
