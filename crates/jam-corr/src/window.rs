//! Window correlations `C_rot(r)` and `C_div(r)` (docs/analysis.md, "Window correlations").

use std::io::Write;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use rayon::prelude::*;

use crate::error::{CorrError, Result};
use crate::grid::{box_index, prepare_frame};
use crate::jackknife::leave_one_out;
use crate::validate::{check_box, check_positive};

/// Where the windows are centred.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Centres {
    /// An `m x m` grid: centre `c = j m + i` at `((i + 1/2) L/m, (j + 1/2) L/m)`.
    Grid(usize),
    /// Explicit centres (wrapped into the box through the Lees–Edwards images).
    List(Vec<DVec2>),
}

/// Parameters of the window correlations: annulus width and centres.
///
/// Default: `dr = 1`, a `32 x 32` grid of centres.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowSpec {
    /// Annulus width `dr`: bin `k` holds `k dr <= rho < (k + 1) dr`.
    pub dr: f64,
    /// The window centres.
    pub centres: Centres,
}

impl Default for WindowSpec {
    fn default() -> Self {
        Self {
            dr: 1.0,
            centres: Centres::Grid(32),
        }
    }
}

impl WindowSpec {
    /// Number of annuli in a box of side `length`: the largest `K` with
    /// `K dr <= L/2`, so that every reported `r = (k + 1/2) dr` has
    /// `r + dr/2 <= L/2`. Errors when `dr > L/2` or either is not positive.
    pub fn annuli(&self, length: f64) -> Result<usize> {
        check_positive("L", length)?;
        check_positive("dr", self.dr)?;
        let half = 0.5 * length;
        let mut k = (half / self.dr).floor();
        while k > 0.0 && k * self.dr > half {
            k -= 1.0;
        }
        if k < 1.0 {
            return Err(CorrError::InvalidParameter {
                name: "dr",
                value: format!("{}", self.dr),
                expected: "at most L/2, so that one annulus fits",
            });
        }
        Ok(k as usize)
    }

    fn check(&self) -> Result<()> {
        check_positive("dr", self.dr)?;
        match &self.centres {
            Centres::Grid(0) => Err(CorrError::InvalidParameter {
                name: "m",
                value: "0".into(),
                expected: "at least one window centre per side",
            }),
            Centres::Grid(_) => Ok(()),
            Centres::List(list) => {
                if list.is_empty() {
                    return Err(CorrError::InvalidParameter {
                        name: "centres",
                        value: "[]".into(),
                        expected: "at least one window centre",
                    });
                }
                match list.iter().enumerate().find(|(_, c)| !c.is_finite()) {
                    Some((index, c)) => Err(CorrError::NonFinite {
                        what: "window centre",
                        index,
                        x: c.x,
                        y: c.y,
                    }),
                    None => Ok(()),
                }
            }
        }
    }

    fn centre_points(&self, bx: &LeesEdwardsBox, out: &mut Vec<DVec2>) {
        out.clear();
        match &self.centres {
            Centres::Grid(m) => {
                let step = bx.length / *m as f64;
                for j in 0..*m {
                    for i in 0..*m {
                        out.push(DVec2::new((i as f64 + 0.5) * step, (j as f64 + 0.5) * step));
                    }
                }
            }
            Centres::List(list) => out.extend(list.iter().map(|c| bx.wrap(*c))),
        }
    }
}

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
struct WindowParams {
    length: f64,
    dr: f64,
    annuli: usize,
    centres: Centres,
}

/// Pooled sums behind `C_rot` and `C_div` of one or many frames.
///
/// Per annulus `k`: `sum Omega^2/N_r` and `sum D^2/N_r` over every
/// (centre, frame) pair with `N_r > 0`, and the number of those pairs; over
/// all frames: `sum |dv|^2` and the particle count. An empty accumulator
/// (`new`, `Default`) adopts the parameters of the first frame or merge;
/// pooling requires equal `L`, `dr` and centres. See
/// [`LineAccumulator`](crate::LineAccumulator) for the merging rules, which
/// are the same here.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct WindowAccumulator {
    params: Option<WindowParams>,
    frames: u64,
    particles: u64,
    sum_dv2: f64,
    sum_rot: Vec<f64>,
    sum_div: Vec<f64>,
    windows: Vec<u64>,
}

impl WindowAccumulator {
    /// An empty accumulator.
    pub fn new() -> Self {
        Self::default()
    }

    /// Frames pooled.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Particles pooled over frames.
    pub fn particles(&self) -> u64 {
        self.particles
    }

    /// `sum |dv|^2` over all particles of all frames.
    pub fn sum_dv2(&self) -> f64 {
        self.sum_dv2
    }

    /// `sum Omega^2 / N_r` per annulus.
    pub fn sum_rot(&self) -> &[f64] {
        &self.sum_rot
    }

    /// `sum D^2 / N_r` per annulus.
    pub fn sum_div(&self) -> &[f64] {
        &self.sum_div
    }

    /// Number of (centre, frame) pairs with `N_r > 0`, per annulus.
    pub fn windows(&self) -> &[u64] {
        &self.windows
    }

    /// Annulus width, once set.
    pub fn dr(&self) -> Option<f64> {
        self.params.as_ref().map(|p| p.dr)
    }

    /// Box side, once set.
    pub fn length(&self) -> Option<f64> {
        self.params.as_ref().map(|p| p.length)
    }

    fn adopt(&mut self, params: WindowParams) {
        let k = params.annuli;
        self.params = Some(params);
        self.sum_rot = vec![0.0; k];
        self.sum_div = vec![0.0; k];
        self.windows = vec![0; k];
    }

    fn check_same(&self, other: &Self) -> Result<()> {
        match (&self.params, &other.params) {
            (Some(a), Some(b)) if a != b => Err(CorrError::Incompatible(format!(
                "window correlations with L = {}, dr = {}, {} annuli, {} and with L = {}, dr = {}, \
                 {} annuli, {}",
                a.length,
                a.dr,
                a.annuli,
                describe(&a.centres),
                b.length,
                b.dr,
                b.annuli,
                describe(&b.centres)
            ))),
            _ => Ok(()),
        }
    }

    /// Add `other`'s sums and counts (see [`LineAccumulator::merge`](crate::LineAccumulator::merge)).
    pub fn merge(&mut self, other: &Self) -> Result<()> {
        self.check_same(other)?;
        let Some(params) = &other.params else {
            return Ok(());
        };
        if self.params.is_none() {
            self.adopt(params.clone());
        }
        self.frames += other.frames;
        self.particles += other.particles;
        self.sum_dv2 += other.sum_dv2;
        for k in 0..self.windows.len() {
            self.sum_rot[k] += other.sum_rot[k];
            self.sum_div[k] += other.sum_div[k];
            self.windows[k] += other.windows[k];
        }
        Ok(())
    }

    /// `self` with the part `other` taken out (see [`LineAccumulator::minus`](crate::LineAccumulator::minus)).
    pub fn minus(&self, other: &Self) -> Result<Self> {
        self.check_same(other)?;
        if other.params.is_none() {
            return Ok(self.clone());
        }
        if self.params.is_none()
            || other.frames > self.frames
            || other.particles > self.particles
            || other.windows.iter().zip(&self.windows).any(|(o, s)| o > s)
        {
            return Err(CorrError::Incompatible(
                "the accumulator to subtract holds more frames, particles or windows than this one"
                    .into(),
            ));
        }
        let mut out = self.clone();
        out.frames -= other.frames;
        out.particles -= other.particles;
        out.sum_dv2 -= other.sum_dv2;
        for k in 0..out.windows.len() {
            out.sum_rot[k] -= other.sum_rot[k];
            out.sum_div[k] -= other.sum_div[k];
            out.windows[k] -= other.windows[k];
        }
        Ok(out)
    }

    /// Jackknife accumulators by merging only (see
    /// [`LineAccumulator::leave_one_out`](crate::LineAccumulator::leave_one_out)).
    pub fn leave_one_out(blocks: &[Self]) -> Result<Vec<Self>> {
        leave_one_out(blocks, |a, b| a.merge(b))
    }

    /// Form `C_rot(r)` and `C_div(r)` from the pooled sums.
    ///
    /// Errors with [`CorrError::NoData`] when no frame or no particle was
    /// pooled or every `dv` is zero. An annulus without any window
    /// (`windows = 0`) gets NaN.
    pub fn result(&self) -> Result<WindowCorrelations> {
        let Some(params) = &self.params else {
            return Err(CorrError::NoData("no frame was correlated"));
        };
        if self.frames == 0 {
            return Err(CorrError::NoData("no frame was correlated"));
        }
        if self.particles == 0 {
            return Err(CorrError::NoData("no particle in any frame"));
        }
        let mean_dv2 = self.sum_dv2 / self.particles as f64;
        if mean_dv2 <= 0.0 {
            return Err(CorrError::NoData("every dv is zero, <|dv|^2> = 0"));
        }
        let half = 0.5 * mean_dv2;
        let k = params.annuli;
        let mut out = WindowCorrelations {
            dr: params.dr,
            frames: self.frames,
            particles: self.particles,
            mean_dv2,
            r: (0..k).map(|i| (i as f64 + 0.5) * params.dr).collect(),
            c_rot: Vec::with_capacity(k),
            c_div: Vec::with_capacity(k),
            windows: self.windows.clone(),
        };
        for i in 0..k {
            let w = self.windows[i];
            if w == 0 {
                out.c_rot.push(f64::NAN);
                out.c_div.push(f64::NAN);
            } else {
                let w = w as f64;
                out.c_rot.push(self.sum_rot[i] / w / half);
                out.c_div.push(self.sum_div[i] / w / half);
            }
        }
        Ok(out)
    }
}

fn describe(c: &Centres) -> String {
    match c {
        Centres::Grid(m) => format!("a {m} x {m} grid of centres"),
        Centres::List(l) => format!("a list of {} centres", l.len()),
    }
}

/// `C_rot(r)` and `C_div(r)` as a table, one row per annulus.
#[derive(Clone, Debug, PartialEq)]
pub struct WindowCorrelations {
    /// Annulus width.
    pub dr: f64,
    /// Frames pooled.
    pub frames: u64,
    /// Particles pooled over frames.
    pub particles: u64,
    /// `<|dv|^2>` over all particles of all frames.
    pub mean_dv2: f64,
    /// Annulus midpoints `r = (k + 1/2) dr`.
    pub r: Vec<f64>,
    /// `C_rot(r) = <Omega^2/N_r> / (<|dv|^2>/2)`.
    pub c_rot: Vec<f64>,
    /// `C_div(r) = <D^2/N_r> / (<|dv|^2>/2)`.
    pub c_div: Vec<f64>,
    /// (centre, frame) pairs with `N_r > 0` behind each value.
    pub windows: Vec<u64>,
}

impl WindowCorrelations {
    /// `C_rot(r) / C_div(r)` per annulus.
    pub fn ratio(&self) -> Vec<f64> {
        self.c_rot
            .iter()
            .zip(&self.c_div)
            .map(|(a, b)| a / b)
            .collect()
    }

    /// Write the table as CSV with the header `r,c_rot,c_div,c_rot_over_c_div,windows`.
    pub fn to_csv(&self, mut w: impl Write) -> std::io::Result<()> {
        writeln!(w, "r,c_rot,c_div,c_rot_over_c_div,windows")?;
        for k in 0..self.r.len() {
            writeln!(
                w,
                "{},{},{},{},{}",
                self.r[k],
                self.c_rot[k],
                self.c_div[k],
                self.c_rot[k] / self.c_div[k],
                self.windows[k]
            )?;
        }
        Ok(())
    }
}

/// One (centre, annulus) entry: first the raw sums `Omega`, `D`, `N_r`, then
/// in place `Omega^2/N_r`, `D^2/N_r`.
#[derive(Clone, Copy, Debug, Default)]
struct Ring {
    rot: f64,
    div: f64,
    count: u64,
}

/// Particles of a frame sorted into `nc x nc` cells of the wrapped box
/// (struct of arrays, cell by cell, `cell = cy nc + cx`), with the coordinate
/// extremes of each row and each column of cells.
#[derive(Default)]
struct Cells {
    nc: usize,
    start: Vec<usize>,
    px: Vec<f64>,
    py: Vec<f64>,
    vx: Vec<f64>,
    vy: Vec<f64>,
    /// Smallest and largest y of the particles in each row of cells.
    y_lo: Vec<f64>,
    y_hi: Vec<f64>,
    /// Smallest and largest x of the particles in each column of cells.
    x_lo: Vec<f64>,
    x_hi: Vec<f64>,
    key: Vec<u32>,
    fill: Vec<usize>,
}

/// Centres handled per parallel pass (bounds the per-centre buffers).
const CENTRE_CHUNK: usize = 4096;

/// Target cell side of the window cell grid (in units of `d_s`).
const CELL_SIDE: f64 = 4.0;

impl Cells {
    fn build(&mut self, wrapped: &[DVec2], dv: &[DVec2], length: f64) {
        let nc = ((length / CELL_SIDE).floor() as usize).clamp(1, 1024);
        let cells = nc * nc;
        self.nc = nc;
        self.key.clear();
        self.start.clear();
        self.start.resize(cells + 1, 0);
        for v in [&mut self.y_lo, &mut self.x_lo] {
            v.clear();
            v.resize(nc, f64::INFINITY);
        }
        for v in [&mut self.y_hi, &mut self.x_hi] {
            v.clear();
            v.resize(nc, f64::NEG_INFINITY);
        }
        for p in wrapped {
            let (cx, cy) = (box_index(p.x, length, nc), box_index(p.y, length, nc));
            let k = cy * nc + cx;
            self.key.push(k as u32);
            self.start[k + 1] += 1;
            self.x_lo[cx] = self.x_lo[cx].min(p.x);
            self.x_hi[cx] = self.x_hi[cx].max(p.x);
            self.y_lo[cy] = self.y_lo[cy].min(p.y);
            self.y_hi[cy] = self.y_hi[cy].max(p.y);
        }
        for c in 0..cells {
            self.start[c + 1] += self.start[c];
        }
        let count = wrapped.len();
        for v in [&mut self.px, &mut self.py, &mut self.vx, &mut self.vy] {
            v.clear();
            v.resize(count, 0.0);
        }
        self.fill.clear();
        self.fill.extend_from_slice(&self.start[..cells]);
        for ((p, v), &k) in wrapped.iter().zip(dv).zip(&self.key) {
            let k = k as usize;
            let slot = self.fill[k];
            self.fill[k] += 1;
            self.px[slot] = p.x;
            self.py[slot] = p.y;
            self.vx[slot] = v.x;
            self.vy[slot] = v.y;
        }
    }
}

/// Computes the window sums of frames, parallel over centres, keeping its
/// buffers between frames.
///
/// Per frame the wrapped particles are sorted into cells of side about 4.
/// For a centre, the image numbers `ny = round(dy/L)` and `nx = round(dx/L)`
/// of [`LeesEdwardsBox::minimum_image`] are monotone in the particle's
/// coordinates, so when they agree at the extremes of a row (for `ny`) and of
/// a column (for `nx`) of cells they hold for every particle there, and the
/// separation is evaluated with exactly the operations of `minimum_image`
/// (the same bits). Rows and cells that straddle `|dy| = L/2` or
/// `|dx| = L/2` fall back to `minimum_image` per particle; cells entirely at
/// `rho >= K dr` are skipped. Each centre's sums are computed by one thread
/// in a fixed particle order (cell by cell) and stored in that centre's slot;
/// the slots are then summed sequentially in centre order (in passes of at
/// most 4096 centres, which bounds the memory), so the result has the same
/// bits for any number of threads. Cost `O(centres x N)` per frame.
///
/// ```
/// use jam_corr::{Centres, WindowAccumulator, WindowCorrelator, WindowSpec};
/// use jam_core::LeesEdwardsBox;
/// use glam::DVec2;
/// let bx = LeesEdwardsBox::new(10.0, 0.0);
/// let spec = WindowSpec { dr: 1.0, centres: Centres::List(vec![DVec2::new(5.0, 5.0)]) };
/// // Two particles in the annulus 1 <= rho < 2.
/// let pos = [DVec2::new(6.5, 5.0), DVec2::new(5.0, 3.5)];
/// let dv = [DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0)];
/// let mut corr = WindowCorrelator::new(spec)?;
/// let mut acc = WindowAccumulator::new();
/// corr.add_frame(&mut acc, &pos, &dv, &bx)?;
/// let wc = acc.result()?;
/// // Omega = 0 + 1, D = 1 - 1, N_r = 2, <|dv|^2>/2 = 0.75.
/// assert!((wc.c_rot[1] - 0.5 / 0.75).abs() < 1e-12);
/// assert_eq!(wc.c_div[1], 0.0);
/// assert_eq!(wc.windows[..2], [0, 1]);
/// # Ok::<(), jam_corr::CorrError>(())
/// ```
pub struct WindowCorrelator {
    spec: WindowSpec,
    wrapped: Vec<DVec2>,
    centres: Vec<DVec2>,
    rings: Vec<Ring>,
    cells: Cells,
    frame: WindowAccumulator,
}

impl std::fmt::Debug for WindowCorrelator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WindowCorrelator")
            .field("spec", &self.spec)
            .field("cells_per_side", &self.cells.nc)
            .finish_non_exhaustive()
    }
}

/// Annulus geometry shared by all centres of a frame.
#[derive(Clone, Copy)]
struct Annuli {
    count: usize,
    dr: f64,
    /// Slightly above `(K dr)^2`: a cheap first test, the bin index decides.
    rmax2: f64,
}

impl Annuli {
    #[inline]
    fn add(&self, rings: &mut [Ring], s: DVec2, vx: f64, vy: f64) {
        let rho2 = s.x * s.x + s.y * s.y;
        if rho2 >= self.rmax2 || rho2 == 0.0 {
            return;
        }
        let rho = rho2.sqrt();
        // The default dr = 1 needs no division (same bin, exactly).
        let k = if self.dr == 1.0 {
            rho as usize
        } else {
            (rho / self.dr) as usize
        };
        if k >= self.count {
            return;
        }
        let inv = 1.0 / rho;
        let ring = &mut rings[k];
        // n̂ = s / rho, t̂ = (-n_y, n_x).
        ring.rot += (s.x * vy - s.y * vx) * inv;
        ring.div += (s.x * vx + s.y * vy) * inv;
        ring.count += 1;
    }
}

/// The x image of one column of cells for one `ny`: `nx` of
/// `minimum_image`, its product `L nx`, and the smallest `|s_x|` in the
/// column; `uniform` is false when `nx` differs across the column (or it is empty).
#[derive(Clone, Copy, Default)]
struct ColumnImage {
    uniform: bool,
    lift_x: f64,
    mx: f64,
}

/// Nearest point to 0 of the interval `[a, b]`, as a distance.
#[inline]
fn near(a: f64, b: f64) -> f64 {
    if a <= 0.0 && b >= 0.0 {
        0.0
    } else {
        a.abs().min(b.abs())
    }
}

/// One centre's raw annulus sums over every particle.
///
/// `minimum_image(p - c)` computes `ny = round(dy/L)`, then
/// `dx = (p.x - c.x) - ny delta`, `nx = round(dx/L)`, `s = (dx - L nx, dy - ny L)`.
/// Each step is monotone in the particle's coordinates, so `ny` is the same
/// for a whole row of cells when it agrees at the row's y extremes, and `nx`
/// (for that `ny`) the same for a whole column when it agrees at the column's
/// x extremes; then the separation is evaluated with exactly those
/// operations. Otherwise `minimum_image` is called per particle.
fn centre_sums(
    cells: &Cells,
    bx: &LeesEdwardsBox,
    c: DVec2,
    an: Annuli,
    columns: &mut Vec<ColumnImage>,
    rings: &mut [Ring],
) {
    let l = bx.length;
    let delta = bx.lees_edwards_offset();
    let nc = cells.nc;
    // Wrapped positions and centres: dy in (-L, L), so ny is -1, 0 or 1.
    columns.clear();
    for ny in [-1.0, 0.0, 1.0] {
        let shift = ny * delta;
        for cx in 0..nc {
            let (lo, hi) = (cells.x_lo[cx], cells.x_hi[cx]);
            if lo > hi {
                columns.push(ColumnImage::default());
                continue;
            }
            let (dx_lo, dx_hi) = (lo - c.x - shift, hi - c.x - shift);
            let nx = (dx_lo / l).round();
            let lift_x = l * nx;
            columns.push(ColumnImage {
                uniform: nx == (dx_hi / l).round(),
                lift_x,
                mx: near(dx_lo - lift_x, dx_hi - lift_x),
            });
        }
    }
    for cy in 0..nc {
        let (lo, hi) = (cells.y_lo[cy], cells.y_hi[cy]);
        if lo > hi {
            continue; // an empty row of cells
        }
        let row = cy * nc..(cy + 1) * nc;
        let (dy_lo, dy_hi) = (lo - c.y, hi - c.y);
        let ny = (dy_lo / l).round();
        if ny != (dy_hi / l).round() || ny.abs() > 1.0 {
            for i in cells.start[row.start]..cells.start[row.end] {
                let s = bx.minimum_image(DVec2::new(cells.px[i], cells.py[i]) - c);
                an.add(rings, s, cells.vx[i], cells.vy[i]);
            }
            continue;
        }
        let lift_y = ny * l;
        let my = near(dy_lo - lift_y, dy_hi - lift_y);
        let my2 = my * my;
        if my2 >= an.rmax2 {
            continue;
        }
        let shift = ny * delta;
        let images = &columns[(ny + 1.0) as usize * nc..][..nc];
        for (cx, img) in images.iter().enumerate() {
            let cell = row.start + cx;
            let range = cells.start[cell]..cells.start[cell + 1];
            if range.is_empty() {
                continue;
            }
            if !img.uniform {
                for i in range {
                    let s = bx.minimum_image(DVec2::new(cells.px[i], cells.py[i]) - c);
                    an.add(rings, s, cells.vx[i], cells.vy[i]);
                }
                continue;
            }
            if img.mx * img.mx + my2 >= an.rmax2 {
                continue;
            }
            for i in range {
                // Exactly the operations of LeesEdwardsBox::minimum_image
                // with this row's ny and this column's nx.
                let dx = cells.px[i] - c.x - shift;
                let s = DVec2::new(dx - img.lift_x, cells.py[i] - c.y - lift_y);
                an.add(rings, s, cells.vx[i], cells.vy[i]);
            }
        }
    }
}

impl WindowCorrelator {
    /// A correlator for `spec` (the annuli are checked against `L` per frame).
    pub fn new(spec: WindowSpec) -> Result<Self> {
        spec.check()?;
        Ok(Self {
            spec,
            wrapped: Vec::new(),
            centres: Vec::new(),
            rings: Vec::new(),
            cells: Cells::default(),
            frame: WindowAccumulator::new(),
        })
    }

    /// The window parameters.
    pub fn spec(&self) -> &WindowSpec {
        &self.spec
    }

    /// Correlate one frame and add its sums to `acc` (unchanged on error).
    pub fn add_frame(
        &mut self,
        acc: &mut WindowAccumulator,
        pos: &[DVec2],
        dv: &[DVec2],
        bx: &LeesEdwardsBox,
    ) -> Result<()> {
        check_box(bx)?;
        let annuli = self.spec.annuli(bx.length)?;
        prepare_frame(pos, dv, bx, &mut self.wrapped)?;
        let params = WindowParams {
            length: bx.length,
            dr: self.spec.dr,
            annuli,
            centres: self.spec.centres.clone(),
        };
        if self.frame.params.as_ref() != Some(&params) {
            self.frame.adopt(params);
        }
        acc.check_same(&self.frame)?;
        self.spec.centre_points(bx, &mut self.centres);
        self.cells.build(&self.wrapped, dv, bx.length);
        // Centres go in fixed chunks (memory stays bounded for any number of
        // centres); within a chunk in parallel, reduced in centre order.
        let chunk = CENTRE_CHUNK.min(self.centres.len());
        self.rings.clear();
        self.rings.resize(chunk * annuli, Ring::default());
        let dr = self.spec.dr;
        let an = Annuli {
            count: annuli,
            dr,
            rmax2: (annuli as f64 * dr * (1.0 + 1e-12)).powi(2),
        };
        let cells = &self.cells;
        let box_ = *bx;
        let frame = &mut self.frame;
        frame.frames = 1;
        frame.particles = dv.len() as u64;
        frame.sum_dv2 = dv.iter().map(|v| v.length_squared()).sum();
        frame.sum_rot.fill(0.0);
        frame.sum_div.fill(0.0);
        frame.windows.fill(0);
        for centres in self.centres.chunks(chunk) {
            let rings = &mut self.rings[..centres.len() * annuli];
            rings.fill(Ring::default());
            rings
                .par_chunks_mut(annuli)
                .zip(centres.par_iter())
                .for_each_init(Vec::new, |columns, (rings, &c)| {
                    centre_sums(cells, &box_, c, an, columns, rings);
                    for ring in rings.iter_mut() {
                        if ring.count > 0 {
                            let inv_n = 1.0 / ring.count as f64;
                            ring.rot = ring.rot * ring.rot * inv_n;
                            ring.div = ring.div * ring.div * inv_n;
                        }
                    }
                });
            // Deterministic reduction: centres in order.
            for rings in rings.chunks(annuli) {
                for (k, ring) in rings.iter().enumerate() {
                    if ring.count > 0 {
                        frame.sum_rot[k] += ring.rot;
                        frame.sum_div[k] += ring.div;
                        frame.windows[k] += 1;
                    }
                }
            }
        }
        acc.merge(&self.frame)
    }

    /// One frame on its own: a fresh accumulator holding just this frame.
    pub fn frame(
        &mut self,
        pos: &[DVec2],
        dv: &[DVec2],
        bx: &LeesEdwardsBox,
    ) -> Result<WindowAccumulator> {
        let mut acc = WindowAccumulator::new();
        self.add_frame(&mut acc, pos, dv, bx)?;
        Ok(acc)
    }
}

/// `C_rot` and `C_div` of a single frame (a convenience over [`WindowCorrelator`]).
pub fn window_correlations(
    pos: &[DVec2],
    dv: &[DVec2],
    bx: &LeesEdwardsBox,
    spec: WindowSpec,
) -> Result<WindowCorrelations> {
    WindowCorrelator::new(spec)?.frame(pos, dv, bx)?.result()
}
