//! # jam-corr
//!
//! Spatial correlations of the nonaffine velocities `dv` of a sheared
//! configuration (docs/analysis.md, "Line correlations" and "Window correlations"):
//!
//! - **line correlations** along x̂ on an `n x n` grid with at most one
//!   particle centre per box ([`LineCorrelator`], [`LineAccumulator`],
//!   [`LineCorrelations`]): `g_x`, `g_y`, the paper's
//!   `g(x) = (C_xx - C_yy)/(<|dv|^2>/2)` and the diagonal pair
//!   `C_ne,se`, `C_se,ne`, by FFTs over the rows in `O(n^2 log n)` per frame;
//! - **window correlations** `C_rot(r)` and `C_div(r)` over annuli around a
//!   grid or list of centres ([`WindowCorrelator`], [`WindowAccumulator`],
//!   [`WindowCorrelations`]), parallel over centres with a deterministic
//!   reduction.
//!
//! Inputs are plain slices: positions (wrapped here through the Lees–Edwards
//! images of a [`jam_core::LeesEdwardsBox`]) and `dv = F / k_d`. Accumulators
//! pool sums over frames, merge by adding, subtract, and form
//! leave-one-block-out jackknife sets; ratios are formed only at the end.
//!
//! ```
//! use jam_corr::{GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator, WindowSpec};
//! use jam_core::LeesEdwardsBox;
//! use glam::DVec2;
//! // Particles at the centres of every other box of a 16 x 16 grid (h = 0.5).
//! let bx = LeesEdwardsBox::new(8.0, 0.25);
//! let mut pos = Vec::new();
//! let mut dv = Vec::new();
//! for j in 0..16 {
//!     for i in (j % 2..16).step_by(2) {
//!         pos.push(DVec2::new(0.25 + 0.5 * i as f64, 0.25 + 0.5 * j as f64));
//!         dv.push(DVec2::new(((i * 7 + j * 3) % 5) as f64 - 2.0, ((i + j * 5) % 3) as f64 - 1.0));
//!     }
//! }
//! let mut line = LineCorrelator::new(GridSpec::default());
//! let mut lines = LineAccumulator::new();
//! line.add_frame(&mut lines, &pos, &dv, &bx)?;
//! let lc = lines.result()?;
//! assert_eq!(lc.n, 16);
//! assert_eq!(lc.pairs[0], 128);
//! for k in 0..16 {
//!     if lc.pairs[k] > 0 {
//!         assert!((lc.c_ne_se[k] + lc.c_se_ne[k] - lc.g[k]).abs() < 1e-12);
//!     }
//! }
//! let mut win = WindowCorrelator::new(WindowSpec::default())?;
//! let mut wins = WindowAccumulator::new();
//! win.add_frame(&mut wins, &pos, &dv, &bx)?;
//! let wc = wins.result()?;
//! assert_eq!(wc.r, vec![0.5, 1.5, 2.5, 3.5]);
//! let mut csv = Vec::new();
//! wc.to_csv(&mut csv)?;
//! assert!(String::from_utf8_lossy(&csv).starts_with("r,c_rot,c_div,c_rot_over_c_div,windows\n"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod error;
pub mod grid;
mod jackknife;
pub mod line;
mod validate;
pub mod window;

pub use error::{CorrError, Result};
pub use grid::{GridSize, GridSpec, MAX_GRID_N, OnCollision};
pub use line::{LineAccumulator, LineCorrelations, LineCorrelator, line_correlations};
pub use window::{
    Centres, WindowAccumulator, WindowCorrelations, WindowCorrelator, WindowSpec,
    window_correlations,
};
