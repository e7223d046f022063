//! Grid-binned line correlations along x̂ (docs/analysis.md, "Line correlations"), by FFTs over the rows.

use std::io::Write;
use std::sync::Arc;

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use rayon::prelude::*;
use realfft::num_complex::Complex;
use realfft::{ComplexToReal, RealFftPlanner, RealToComplex};

use crate::error::{CorrError, Result};
use crate::grid::{GridSpec, OnCollision, RowBinning, prepare_frame};
use crate::jackknife::leave_one_out;

/// Pooled sums behind the line correlations of one or many frames on one grid.
///
/// Holds, for `k = 0..n`, `S_xx(k)`, `S_yy(k)`, `S_xy(k)` (docs/analysis.md, "Line correlations"; summed over
/// rows and frames; `S_yx(k) = S_xy(n - k)`), the pair counts `M(k)`, the
/// number of occupied boxes and `sum |dv|^2` over them, and the frame count.
/// Ratios are formed only by [`result`](Self::result), so pooling is a ratio
/// of pooled sums.
///
/// An accumulator made by [`new`](Self::new) (or `Default`) is empty and has
/// no grid yet: the first frame or merged accumulator fixes `n` and `L`.
/// Accumulators merge by adding ([`merge`](Self::merge)), which is exact in the
/// counts; [`minus`](Self::minus) takes a part out again (round-off in the
/// float sums), and [`leave_one_out`](Self::leave_one_out) forms jackknife
/// "all but block b" accumulators by merging only.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineAccumulator {
    grid: Option<(usize, f64)>,
    frames: u64,
    occupied: u64,
    sum_dv2: f64,
    s_xx: Vec<f64>,
    s_yy: Vec<f64>,
    s_xy: Vec<f64>,
    pairs: Vec<u64>,
}

impl LineAccumulator {
    /// An empty accumulator without a grid.
    pub fn new() -> Self {
        Self::default()
    }

    /// Boxes per side, once a frame has fixed the grid.
    pub fn n(&self) -> Option<usize> {
        self.grid.map(|(n, _)| n)
    }

    /// Box side `L`, once a frame has fixed the grid.
    pub fn length(&self) -> Option<f64> {
        self.grid.map(|(_, l)| l)
    }

    /// Number of frames pooled.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Number of occupied boxes pooled over frames (`= M(0)`, the particle count).
    pub fn occupied(&self) -> u64 {
        self.occupied
    }

    /// `sum (dv_x^2 + dv_y^2)` over occupied boxes of all frames.
    pub fn sum_dv2(&self) -> f64 {
        self.sum_dv2
    }

    /// `S_xx(k)`, `k = 0..n` (empty before the first frame).
    pub fn s_xx(&self) -> &[f64] {
        &self.s_xx
    }

    /// `S_yy(k)`, `k = 0..n`.
    pub fn s_yy(&self) -> &[f64] {
        &self.s_yy
    }

    /// `S_xy(k) = sum m_i m_{i+k} dv_x(i) dv_y(i+k)`; `S_yx(k) = S_xy((n - k) mod n)`.
    pub fn s_xy(&self) -> &[f64] {
        &self.s_xy
    }

    /// Pair counts `M(k)`, `k = 0..n`.
    pub fn pairs(&self) -> &[u64] {
        &self.pairs
    }

    fn adopt_grid(&mut self, n: usize, length: f64) {
        self.grid = Some((n, length));
        self.s_xx = vec![0.0; n];
        self.s_yy = vec![0.0; n];
        self.s_xy = vec![0.0; n];
        self.pairs = vec![0; n];
    }

    fn check_same_grid(&self, other: &Self) -> Result<()> {
        match (self.grid, other.grid) {
            (Some((n1, l1)), Some((n2, l2))) if n1 != n2 || l1 != l2 => {
                Err(CorrError::Incompatible(format!(
                    "line correlations on a {n1} x {n1} grid in a box of side {l1} and on a \
                     {n2} x {n2} grid in a box of side {l2}; choose one grid for all frames \
                     (GridSpec::resolve_n, GridSpec::with_n)"
                )))
            }
            _ => Ok(()),
        }
    }

    /// Add `other`'s sums and counts to `self`. An empty accumulator adopts the
    /// other's grid; different grids or box sides are an error (and `self` is
    /// left unchanged).
    pub fn merge(&mut self, other: &Self) -> Result<()> {
        self.check_same_grid(other)?;
        let Some((n, length)) = other.grid else {
            return Ok(());
        };
        if self.grid.is_none() {
            self.adopt_grid(n, length);
        }
        self.frames += other.frames;
        self.occupied += other.occupied;
        self.sum_dv2 += other.sum_dv2;
        add_into(&mut self.s_xx, &other.s_xx);
        add_into(&mut self.s_yy, &other.s_yy);
        add_into(&mut self.s_xy, &other.s_xy);
        for (a, b) in self.pairs.iter_mut().zip(&other.pairs) {
            *a += b;
        }
        Ok(())
    }

    /// `self` with `other` taken out: the counts exactly, the float sums up to
    /// round-off. `other` must be a part of `self` (same grid, no more frames,
    /// pairs or boxes in any entry).
    pub fn minus(&self, other: &Self) -> Result<Self> {
        self.check_same_grid(other)?;
        let Some(_) = other.grid else {
            return Ok(self.clone());
        };
        let not_part = || {
            CorrError::Incompatible(
                "the accumulator to subtract holds more frames, boxes or pairs than this one"
                    .into(),
            )
        };
        if self.grid.is_none()
            || other.frames > self.frames
            || other.occupied > self.occupied
            || other.pairs.iter().zip(&self.pairs).any(|(o, s)| o > s)
        {
            return Err(not_part());
        }
        let mut out = self.clone();
        out.frames -= other.frames;
        out.occupied -= other.occupied;
        out.sum_dv2 -= other.sum_dv2;
        sub_from(&mut out.s_xx, &other.s_xx);
        sub_from(&mut out.s_yy, &other.s_yy);
        sub_from(&mut out.s_xy, &other.s_xy);
        for (a, b) in out.pairs.iter_mut().zip(&other.pairs) {
            *a -= b;
        }
        Ok(out)
    }

    /// Jackknife accumulators: entry `b` pools every block except `blocks[b]`,
    /// built by merging only (prefix and suffix sums, `O(B)` merges), so the
    /// counts are exact and no round-off from subtraction enters.
    pub fn leave_one_out(blocks: &[Self]) -> Result<Vec<Self>> {
        leave_one_out(blocks, |a, b| a.merge(b))
    }

    /// Form the correlations (docs/analysis.md, "Line correlations") from the pooled sums.
    ///
    /// Errors with [`CorrError::NoData`] when no frame or no occupied box was
    /// pooled, or when every `dv` is zero (`<|dv|^2> = 0` normalises nothing).
    /// A separation with no pairs (`M(k) = 0`) gets NaN values and `pairs = 0`.
    pub fn result(&self) -> Result<LineCorrelations> {
        let Some((n, length)) = self.grid else {
            return Err(CorrError::NoData("no frame was correlated"));
        };
        if self.frames == 0 {
            return Err(CorrError::NoData("no frame was correlated"));
        }
        if self.occupied == 0 {
            return Err(CorrError::NoData("no occupied grid box in any frame"));
        }
        let mean_dv2 = self.sum_dv2 / self.occupied as f64;
        if mean_dv2 <= 0.0 {
            return Err(CorrError::NoData("every dv is zero, <|dv|^2> = 0"));
        }
        let half = 0.5 * mean_dv2;
        let h = length / n as f64;
        let m0 = self.pairs[0] as f64;
        let cxx0 = self.s_xx[0] / m0;
        let cyy0 = self.s_yy[0] / m0;
        let mut out = LineCorrelations {
            n,
            h,
            frames: self.frames,
            occupied: self.occupied,
            mean_dv2,
            x: Vec::with_capacity(n),
            c_xx: Vec::with_capacity(n),
            c_yy: Vec::with_capacity(n),
            g_x: Vec::with_capacity(n),
            g_y: Vec::with_capacity(n),
            g: Vec::with_capacity(n),
            c_ne_se: Vec::with_capacity(n),
            c_se_ne: Vec::with_capacity(n),
            pairs: self.pairs.clone(),
        };
        for k in 0..n {
            let m = self.pairs[k];
            out.x.push(k as f64 * h);
            if m == 0 {
                for v in [
                    &mut out.c_xx,
                    &mut out.c_yy,
                    &mut out.g_x,
                    &mut out.g_y,
                    &mut out.g,
                    &mut out.c_ne_se,
                    &mut out.c_se_ne,
                ] {
                    v.push(f64::NAN);
                }
                continue;
            }
            let m = m as f64;
            let sxx = self.s_xx[k];
            let syy = self.s_yy[k];
            let sxy = self.s_xy[k];
            let syx = self.s_xy[(n - k) % n];
            let cxx = sxx / m;
            let cyy = syy / m;
            out.c_xx.push(cxx);
            out.c_yy.push(cyy);
            out.g_x.push(cxx / cxx0);
            out.g_y.push(cyy / cyy0);
            out.g.push((cxx - cyy) / half);
            // ne(i) se(i+k) = (x_i + y_i)(x_{i+k} - y_{i+k}) / 2, and so on.
            out.c_ne_se.push(0.5 * (sxx - sxy + syx - syy) / m / half);
            out.c_se_ne.push(0.5 * (sxx + sxy - syx - syy) / m / half);
        }
        Ok(out)
    }
}

fn add_into(a: &mut [f64], b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x += y;
    }
}

fn sub_from(a: &mut [f64], b: &[f64]) {
    for (x, y) in a.iter_mut().zip(b) {
        *x -= y;
    }
}

/// The line correlations as a table, one row per separation `x = k h`.
///
/// `c_xx`, `c_yy` are the raw `C_ab(k) = S_ab(k)/M(k)`; `g_x = C_xx/C_xx(0)`,
/// `g_y = C_yy/C_yy(0)`, `g = (C_xx - C_yy)/(<|dv|^2>/2)`, and
/// `c_ne_se`, `c_se_ne` are `C_ne,se/(<|dv|^2>/2)` and `C_se,ne/(<|dv|^2>/2)`
/// (their sum is `g`). Entries with `pairs[k] = 0` are NaN.
#[derive(Clone, Debug, PartialEq)]
pub struct LineCorrelations {
    /// Boxes per side.
    pub n: usize,
    /// Box side `h = L/n`.
    pub h: f64,
    /// Frames pooled.
    pub frames: u64,
    /// Occupied boxes pooled over frames.
    pub occupied: u64,
    /// `<|dv|^2>` over the occupied boxes of all frames.
    pub mean_dv2: f64,
    /// Separations `x = k h`, `k = 0..n`.
    pub x: Vec<f64>,
    /// `C_xx(k)`.
    pub c_xx: Vec<f64>,
    /// `C_yy(k)`.
    pub c_yy: Vec<f64>,
    /// `g_x = C_xx / C_xx(0)`.
    pub g_x: Vec<f64>,
    /// `g_y = C_yy / C_yy(0)`.
    pub g_y: Vec<f64>,
    /// The paper's `g(x) = (C_xx - C_yy) / (<|dv|^2>/2)`.
    pub g: Vec<f64>,
    /// `C_ne,se / (<|dv|^2>/2)`, `ne = (dv_x + dv_y)/sqrt 2`, `se = (dv_x - dv_y)/sqrt 2`.
    pub c_ne_se: Vec<f64>,
    /// `C_se,ne / (<|dv|^2>/2)`.
    pub c_se_ne: Vec<f64>,
    /// `M(k)`: the pairs of occupied boxes behind each value, over all frames.
    pub pairs: Vec<u64>,
}

impl LineCorrelations {
    /// Write the table as CSV with the header `x,g_x,g_y,g,c_ne_se,c_se_ne,pairs`
    /// (floats in Rust's shortest round-trip form, NaN as `NaN`).
    pub fn to_csv(&self, mut w: impl Write) -> std::io::Result<()> {
        writeln!(w, "x,g_x,g_y,g,c_ne_se,c_se_ne,pairs")?;
        for k in 0..self.x.len() {
            writeln!(
                w,
                "{},{},{},{},{},{},{}",
                self.x[k],
                self.g_x[k],
                self.g_y[k],
                self.g[k],
                self.c_ne_se[k],
                self.c_se_ne[k],
                self.pairs[k]
            )?;
        }
        Ok(())
    }
}

/// Number of fixed row blocks a frame is split into for the parallel FFTs
/// (at most; fewer when `n` is smaller). It does not depend on the thread
/// count, so neither do the bits of the result.
const ROW_BLOCKS: usize = 32;

/// One block of consecutive rows: its FFT buffers and partial sums.
struct RowBlock {
    rows: std::ops::Range<usize>,
    input: Vec<f64>,
    scratch: Vec<Complex<f64>>,
    spec_m: Vec<Complex<f64>>,
    spec_x: Vec<Complex<f64>>,
    spec_y: Vec<Complex<f64>>,
    /// Row sums of `|M_q|^2`, `|X_q|^2`, `|Y_q|^2`, `conj(X_q) Y_q`.
    acc_mm: Vec<Complex<f64>>,
    acc_xx: Vec<Complex<f64>>,
    acc_yy: Vec<Complex<f64>>,
    acc_xy: Vec<Complex<f64>>,
    row_m: Vec<f64>,
    row_x: Vec<f64>,
    row_y: Vec<f64>,
    /// Occupied boxes, `sum dv_x^2`, `sum dv_y^2`, `sum dv_x dv_y` of the block.
    occupied: u64,
    sxx0: f64,
    syy0: f64,
    sxy0: f64,
}

fn fft_error(e: realfft::FftError) -> CorrError {
    CorrError::Fft(e.to_string())
}

impl RowBlock {
    fn new(r2c: &Arc<dyn RealToComplex<f64>>, n: usize, rows: std::ops::Range<usize>) -> Self {
        let spec = r2c.make_output_vec();
        Self {
            rows,
            input: r2c.make_input_vec(),
            scratch: r2c.make_scratch_vec(),
            spec_m: spec.clone(),
            spec_x: spec.clone(),
            spec_y: spec.clone(),
            acc_mm: spec.clone(),
            acc_xx: spec.clone(),
            acc_yy: spec.clone(),
            acc_xy: spec,
            row_m: vec![0.0; n],
            row_x: vec![0.0; n],
            row_y: vec![0.0; n],
            occupied: 0,
            sxx0: 0.0,
            syy0: 0.0,
            sxy0: 0.0,
        }
    }

    /// Sum this block's rows into its partial spectra and k = 0 sums.
    fn correlate(
        &mut self,
        r2c: &Arc<dyn RealToComplex<f64>>,
        binning: &RowBinning,
        dv: &[DVec2],
    ) -> Result<()> {
        let zero = Complex::new(0.0, 0.0);
        for acc in [
            &mut self.acc_mm,
            &mut self.acc_xx,
            &mut self.acc_yy,
            &mut self.acc_xy,
        ] {
            acc.fill(zero);
        }
        let (mut occupied, mut sxx0, mut syy0, mut sxy0) = (0u64, 0.0, 0.0, 0.0);
        for j in self.rows.clone() {
            let members = binning.row_members(j);
            if members.is_empty() {
                continue;
            }
            for &p in members {
                let i = binning.col[p as usize] as usize;
                let v = dv[p as usize];
                self.row_m[i] = 1.0;
                self.row_x[i] = v.x;
                self.row_y[i] = v.y;
            }
            // Direct k = 0 sums, in box order (independent of particle order).
            for i in 0..self.row_m.len() {
                if self.row_m[i] != 0.0 {
                    let (x, y) = (self.row_x[i], self.row_y[i]);
                    occupied += 1;
                    sxx0 += x * x;
                    syy0 += y * y;
                    sxy0 += x * y;
                }
            }
            // The transforms overwrite their input, so copy each row in.
            self.input.copy_from_slice(&self.row_m);
            r2c.process_with_scratch(&mut self.input, &mut self.spec_m, &mut self.scratch)
                .map_err(fft_error)?;
            self.input.copy_from_slice(&self.row_x);
            r2c.process_with_scratch(&mut self.input, &mut self.spec_x, &mut self.scratch)
                .map_err(fft_error)?;
            self.input.copy_from_slice(&self.row_y);
            r2c.process_with_scratch(&mut self.input, &mut self.spec_y, &mut self.scratch)
                .map_err(fft_error)?;
            for q in 0..self.spec_m.len() {
                let (m, x, y) = (self.spec_m[q], self.spec_x[q], self.spec_y[q]);
                self.acc_mm[q].re += m.norm_sqr();
                self.acc_xx[q].re += x.norm_sqr();
                self.acc_yy[q].re += y.norm_sqr();
                self.acc_xy[q] += x.conj() * y;
            }
            for &p in members {
                let i = binning.col[p as usize] as usize;
                self.row_m[i] = 0.0;
                self.row_x[i] = 0.0;
                self.row_y[i] = 0.0;
            }
        }
        self.occupied = occupied;
        self.sxx0 = sxx0;
        self.syy0 = syy0;
        self.sxy0 = sxy0;
        Ok(())
    }
}

/// FFT plans and buffers for one row length `n`.
struct RowFft {
    n: usize,
    r2c: Arc<dyn RealToComplex<f64>>,
    c2r: Arc<dyn ComplexToReal<f64>>,
    blocks: Vec<RowBlock>,
    /// Block sums of the four spectra.
    total: [Vec<Complex<f64>>; 4],
    output: Vec<f64>,
    scratch_inv: Vec<Complex<f64>>,
    /// One frame's sums.
    frame: LineAccumulator,
}

impl RowFft {
    fn new(planner: &mut RealFftPlanner<f64>, n: usize, length: f64) -> Self {
        let r2c = planner.plan_fft_forward(n);
        let c2r = planner.plan_fft_inverse(n);
        let count = ROW_BLOCKS.min(n);
        let blocks = (0..count)
            .map(|b| RowBlock::new(&r2c, n, b * n / count..(b + 1) * n / count))
            .collect();
        let spec = r2c.make_output_vec();
        let mut frame = LineAccumulator::new();
        frame.adopt_grid(n, length);
        Self {
            n,
            blocks,
            total: [spec.clone(), spec.clone(), spec.clone(), spec],
            output: c2r.make_output_vec(),
            scratch_inv: c2r.make_scratch_vec(),
            r2c,
            c2r,
            frame,
        }
    }

    /// Inverse transform of `spectrum` divided by `n`, into `output`.
    fn inverse(
        c2r: &Arc<dyn ComplexToReal<f64>>,
        spectrum: &mut [Complex<f64>],
        output: &mut [f64],
        scratch: &mut [Complex<f64>],
    ) -> Result<()> {
        let n = output.len();
        // The DC (and for even n the Nyquist) term of a correlation of real
        // rows is real; clear the round-off so the inverse accepts it.
        spectrum[0].im = 0.0;
        if n.is_multiple_of(2)
            && let Some(last) = spectrum.last_mut()
        {
            last.im = 0.0;
        }
        c2r.process_with_scratch(spectrum, output, scratch)
            .map_err(fft_error)?;
        let inv = 1.0 / n as f64;
        for v in output.iter_mut() {
            *v *= inv;
        }
        Ok(())
    }

    /// One frame's sums from a successful binning, into `self.frame`.
    fn correlate(&mut self, binning: &RowBinning, dv: &[DVec2]) -> Result<()> {
        let r2c = &self.r2c;
        self.blocks
            .par_iter_mut()
            .map(|b| b.correlate(r2c, binning, dv))
            .collect::<Result<Vec<()>>>()?;
        // Deterministic reduction: blocks in order.
        let zero = Complex::new(0.0, 0.0);
        for t in self.total.iter_mut() {
            t.fill(zero);
        }
        let (mut occupied, mut sxx0, mut syy0, mut sxy0) = (0u64, 0.0, 0.0, 0.0);
        for b in &self.blocks {
            for (t, a) in self
                .total
                .iter_mut()
                .zip([&b.acc_mm, &b.acc_xx, &b.acc_yy, &b.acc_xy])
            {
                for (x, y) in t.iter_mut().zip(a) {
                    *x += y;
                }
            }
            occupied += b.occupied;
            sxx0 += b.sxx0;
            syy0 += b.syy0;
            sxy0 += b.sxy0;
        }
        let frame = &mut self.frame;
        frame.frames = 1;
        frame.occupied = occupied;
        frame.sum_dv2 = sxx0 + syy0;
        let [mm, xx, yy, xy] = &mut self.total;
        Self::inverse(&self.c2r, mm, &mut self.output, &mut self.scratch_inv)?;
        for (p, v) in frame.pairs.iter_mut().zip(&self.output) {
            // M(k) is an integer; the FFT leaves round-off of order 1e-16 N.
            *p = v.round().max(0.0) as u64;
        }
        Self::inverse(&self.c2r, xx, &mut frame.s_xx, &mut self.scratch_inv)?;
        Self::inverse(&self.c2r, yy, &mut frame.s_yy, &mut self.scratch_inv)?;
        Self::inverse(&self.c2r, xy, &mut frame.s_xy, &mut self.scratch_inv)?;
        // The zero-separation entries exactly, from the direct sums.
        frame.pairs[0] = occupied;
        frame.s_xx[0] = sxx0;
        frame.s_yy[0] = syy0;
        frame.s_xy[0] = sxy0;
        Ok(())
    }
}

/// Bins frames onto the grid and correlates them, keeping the FFT plans and
/// every buffer between frames (after the first frame on a grid, a frame
/// allocates nothing).
///
/// Per frame: wrap the positions, sort the particles into rows (a stable
/// counting sort, `O(N + n)`), check that no box holds two centres, then per
/// occupied row three real FFTs (of `m`, `m dv_x`, `m dv_y`) whose products
/// `|M|^2`, `|X|^2`, `|Y|^2`, `conj(X) Y` are summed over rows, and four
/// inverse FFTs per frame: `O(n^2 log n)`. The rows are split into at most
/// 32 fixed blocks of consecutive rows, transformed in parallel (rayon) and
/// summed in block order, so the bits do not depend on the thread count.
/// Memory is `O(N + n)`: the `n x n` grid is never stored.
///
/// ```
/// use jam_corr::{GridSpec, LineAccumulator, LineCorrelator};
/// use jam_core::LeesEdwardsBox;
/// use glam::DVec2;
/// let bx = LeesEdwardsBox::new(2.0, 0.0); // n = 4 boxes of side 0.5
/// let pos = [DVec2::new(0.25, 0.25), DVec2::new(0.75, 0.25)];
/// let dv = [DVec2::new(1.0, 2.0), DVec2::new(3.0, -1.0)];
/// let mut corr = LineCorrelator::new(GridSpec::default());
/// let mut acc = LineAccumulator::new();
/// corr.add_frame(&mut acc, &pos, &dv, &bx)?;
/// let lc = acc.result()?;
/// assert_eq!(lc.pairs, vec![2, 1, 0, 1]);
/// // C_xx(1) = 1 * 3 / 1, C_xx(0) = (1 + 9) / 2.
/// assert!((lc.g_x[1] - 0.6).abs() < 1e-12);
/// assert!(lc.g[2].is_nan()); // no pair at x = 2h
/// # Ok::<(), jam_corr::CorrError>(())
/// ```
pub struct LineCorrelator {
    spec: GridSpec,
    planner: RealFftPlanner<f64>,
    fft: Option<RowFft>,
    binning: RowBinning,
    wrapped: Vec<DVec2>,
}

impl std::fmt::Debug for LineCorrelator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LineCorrelator")
            .field("spec", &self.spec)
            .field("n", &self.fft.as_ref().map(|p| p.n))
            .finish_non_exhaustive()
    }
}

impl LineCorrelator {
    /// A correlator for the grid `spec` (checked at the first frame, when `L` is known).
    pub fn new(spec: GridSpec) -> Self {
        Self {
            spec,
            planner: RealFftPlanner::new(),
            fft: None,
            binning: RowBinning::default(),
            wrapped: Vec::new(),
        }
    }

    /// The grid specification.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Correlate one frame and add its sums to `acc`.
    ///
    /// `pos` may be unwrapped (they are wrapped through the Lees–Edwards
    /// images of `bx`); `dv[i]` is particle `i`'s nonaffine velocity.
    ///
    /// The grid: an accumulator that already holds a grid (from an earlier
    /// frame or merge) fixes `n` and `L`, and a collision on it is a
    /// [`CorrError::Collision`] whatever the policy, since a refined frame could
    /// not be pooled; for an empty accumulator `n` starts at
    /// [`GridSpec::base_n`] and a collision fails or refines as
    /// [`GridSpec::on_collision`] says. To refine for a whole set of frames,
    /// use [`GridSpec::resolve_n`] first and then [`GridSpec::with_n`].
    ///
    /// On error `acc` is unchanged.
    pub fn add_frame(
        &mut self,
        acc: &mut LineAccumulator,
        pos: &[DVec2],
        dv: &[DVec2],
        bx: &LeesEdwardsBox,
    ) -> Result<()> {
        prepare_frame(pos, dv, bx, &mut self.wrapped)?;
        let length = bx.length;
        let n = match acc.grid {
            Some((n, l)) => {
                if l != length {
                    return Err(CorrError::Incompatible(format!(
                        "a frame in a box of side {length} added to line correlations of a box of side {l}"
                    )));
                }
                self.binning
                    .bin(&self.wrapped, length, n)
                    .map_err(|c| c.into_error(length, n))?;
                n
            }
            None => self.bin_with_policy(length)?,
        };
        let rebuild = match &self.fft {
            Some(p) => p.n != n || p.frame.length() != Some(length),
            None => true,
        };
        if rebuild {
            self.fft = Some(RowFft::new(&mut self.planner, n, length));
        }
        let Some(fft) = self.fft.as_mut() else {
            return Err(CorrError::Fft("no FFT plan".into()));
        };
        fft.correlate(&self.binning, dv)?;
        acc.merge(&fft.frame)
    }

    /// One frame on its own: a fresh accumulator holding just this frame.
    pub fn frame(
        &mut self,
        pos: &[DVec2],
        dv: &[DVec2],
        bx: &LeesEdwardsBox,
    ) -> Result<LineAccumulator> {
        let mut acc = LineAccumulator::new();
        self.add_frame(&mut acc, pos, dv, bx)?;
        Ok(acc)
    }

    fn bin_with_policy(&mut self, length: f64) -> Result<usize> {
        let n_start = self.spec.base_n(length)?;
        let mut n = n_start;
        loop {
            match self.binning.bin(&self.wrapped, length, n) {
                Ok(()) => return Ok(n),
                Err(c) => match self.spec.on_collision {
                    OnCollision::Fail => return Err(c.into_error(length, n)),
                    OnCollision::Refine { max_n } if n < max_n => n += 1,
                    OnCollision::Refine { max_n } => return Err(c.exhausted(n_start, max_n)),
                },
            }
        }
    }
}

/// Line correlations of a single frame (a convenience over [`LineCorrelator`]).
///
/// ```
/// use jam_corr::{GridSpec, line_correlations};
/// use jam_core::LeesEdwardsBox;
/// use glam::DVec2;
/// let bx = LeesEdwardsBox::new(2.0, 0.3);
/// let pos = [DVec2::new(0.1, 0.1), DVec2::new(0.3, 0.3)];
/// let dv = [DVec2::X, DVec2::Y];
/// // Both centres fall in box (0, 0) of side 0.5.
/// let err = line_correlations(&pos, &dv, &bx, GridSpec::default()).unwrap_err();
/// assert!(err.to_string().contains("particles 0 and 1 share grid box (ix = 0, iy = 0)"));
/// // Refining to n = 7 (h = 2/7) separates them.
/// let lc = line_correlations(&pos, &dv, &bx, GridSpec::default().refine(64))?;
/// assert_eq!(lc.n, 7);
/// # Ok::<(), jam_corr::CorrError>(())
/// ```
pub fn line_correlations(
    pos: &[DVec2],
    dv: &[DVec2],
    bx: &LeesEdwardsBox,
    spec: GridSpec,
) -> Result<LineCorrelations> {
    LineCorrelator::new(spec).frame(pos, dv, bx)?.result()
}
