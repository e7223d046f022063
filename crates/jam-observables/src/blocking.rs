//! Time averages with honest error bars: Flyvbjerg–Petersen blocking.
//!
//! Samples of a steady-state observable (pressure, shear stress, energy, ...)
//! taken along one trajectory are correlated, so the naive standard error
//! `s / sqrt(n)` is too small. Blocking (H. Flyvbjerg and H. G. Petersen,
//! J. Chem. Phys. 91, 461 (1989)) replaces the series by the means of
//! consecutive pairs again and again; once the blocks are longer than the
//! correlation time their means are independent and the naive error of the
//! blocked series stops growing: it reaches a *plateau*, whose height is the
//! error of the mean. [`block_average`] does the blocking, picks the plateau by
//! the rule documented there, and says ([`BlockingEstimate::plateau`],
//! [`BlockingEstimate::warning`]) when the series is too short for one.
//!
//! ```
//! use jam_observables::blocking::block_average;
//!
//! // A correlated series: 1024 runs of 16 equal samples, each run's value
//! // uniform in [-0.5, 0.5) from a hash of the run index.
//! let uniform = |k: u64| {
//!     let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
//!     z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
//!     z ^= z >> 31;
//!     (z >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
//! };
//! let series: Vec<f64> = (0..16 * 1024).map(|t| uniform(t / 16)).collect();
//! let est = block_average(&series)?;
//! assert!(est.plateau);
//! // 1024 independent values, not 16384: the error is 4 times the naive one.
//! assert!((est.std_error / est.naive_std_error - 4.0).abs() < 0.8);
//! assert!((est.independent_blocks - 1024.0).abs() < 400.0);
//! println!("mean = {} +/- {}", est.mean, est.std_error);
//! if let Some(why) = est.warning() {
//!     eprintln!("warning: {why}");
//! }
//! # Ok::<(), jam_observables::StatsError>(())
//! ```

pub use crate::error::StatsError;
use crate::transport::Measurement;

/// Fewest samples [`block_average`] accepts.
pub const MIN_SAMPLES: usize = 4;

/// Fewest blocks a level needs to be taken as the plateau (its error estimate
/// is then uncertain by at most `1/sqrt(2 * 7)`, about 27%).
pub const MIN_PLATEAU_BLOCKS: usize = 8;

/// The plateau level's block size must be at least this many integrated
/// autocorrelation times (estimated at that level), which keeps the downward
/// bias of the blocked variance below about `1/8`, i.e. the error bar's below
/// about 6%.
pub const PLATEAU_BLOCKS_PER_TAU: f64 = 8.0;

/// Without a plateau the reported error comes from the largest level with at
/// least this many blocks.
pub const MIN_FALLBACK_BLOCKS: usize = 4;

/// One level of the blocking transformation.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockLevel {
    /// Samples per block (`2^level`).
    pub block_size: usize,
    /// Blocks at this level (`floor(n / block_size)`; trailing samples that do
    /// not fill a block are left out of this level).
    pub n_blocks: usize,
    /// Naive standard error of the mean of the block means,
    /// `sqrt(sum (m_b - m)^2 / (n_blocks (n_blocks - 1)))`.
    pub std_error: f64,
    /// Statistical uncertainty of [`BlockLevel::std_error`] for independent
    /// blocks, `std_error / sqrt(2 (n_blocks - 1))`.
    pub std_error_uncertainty: f64,
}

/// Mean of a correlated series with its blocking error bar.
///
/// Convert to a [`Measurement`] with [`BlockingEstimate::measurement`] to
/// form ratios such as transport coefficients.
#[derive(Debug, Clone, PartialEq)]
pub struct BlockingEstimate {
    /// Mean of all samples.
    pub mean: f64,
    /// Standard error of the mean, from level [`BlockingEstimate::chosen_level`].
    /// A lower bound when [`BlockingEstimate::plateau`] is false.
    pub std_error: f64,
    /// Error assuming independent samples, `s / sqrt(n)` with `s^2` the
    /// sample variance (denominator `n - 1`).
    pub naive_std_error: f64,
    /// Integrated autocorrelation time in samples,
    /// `tau_int = (std_error / naive_std_error)^2 / 2`, i.e. the convention
    /// `tau_int = 1/2 + sum_{t >= 1} rho(t)`: 0.5 for white noise,
    /// `(1 + a) / (2 (1 - a))` for an AR(1) process with coefficient `a`.
    /// Multiply by the sampling interval for a time or strain. 0.5 for a
    /// constant series; below 0.5 for anticorrelated samples; a lower bound
    /// when [`BlockingEstimate::plateau`] is false.
    pub tau_int: f64,
    /// Effective number of independent samples, `n / (2 tau_int)` (an upper
    /// bound when [`BlockingEstimate::plateau`] is false).
    pub independent_blocks: f64,
    /// Number of samples.
    pub n_samples: usize,
    /// Whether the blocked error reached a plateau (see [`block_average`]).
    /// When false the series is too short for its correlation time and
    /// [`BlockingEstimate::std_error`] is only a lower bound.
    pub plateau: bool,
    /// Index into [`BlockingEstimate::levels`] of the level whose error is
    /// reported.
    pub chosen_level: usize,
    /// Every blocking level with at least 2 blocks, level 0 (block size 1)
    /// first. Plot `std_error` against `block_size` to see the plateau.
    pub levels: Vec<BlockLevel>,
}

impl BlockingEstimate {
    /// The mean with its error bar, for error propagation.
    pub fn measurement(&self) -> Measurement {
        Measurement {
            value: self.mean,
            error: self.std_error,
        }
    }

    /// Why not to trust [`BlockingEstimate::std_error`], or `None` when the
    /// blocking found a plateau.
    ///
    /// Without a plateau the series is too short compared with its
    /// correlation time: a plateau needs at least
    /// `MIN_PLATEAU_BLOCKS * PLATEAU_BLOCKS_PER_TAU * tau_int = 64 tau_int`
    /// samples, up to twice that since block sizes are powers of two, and
    /// `tau_int` reported without a plateau is itself a lower bound. Run
    /// longer; sampling more often than once per `tau_int` adds little.
    pub fn warning(&self) -> Option<String> {
        if self.plateau {
            return None;
        }
        let level = self.levels.get(self.chosen_level)?;
        Some(format!(
            "blocking error has no plateau: {} samples are too few for their correlation time \
             (tau_int >= {:.3} samples); std_error = {:.6e} (from {} blocks of {}) is only a \
             lower bound, and the mean may still remember the initial state; run several times \
             longer",
            self.n_samples, self.tau_int, self.std_error, level.n_blocks, level.block_size
        ))
    }
}

/// Mean of a time series with a Flyvbjerg–Petersen blocking error bar.
///
/// Level `k` averages consecutive pairs of level `k - 1` (block size `2^k`,
/// an odd trailing block is dropped); levels continue while at least 2 blocks
/// remain. Each level gives the naive error of its block means,
/// `e_k = sqrt(sum (m_b - m)^2 / (n_b (n_b - 1)))`, with uncertainty
/// `u_k = e_k / sqrt(2 (n_b - 1))`, and a running autocorrelation time
/// `tau_k = (e_k / e_0)^2 / 2`.
///
/// **Plateau rule.** The reported level is the smallest `k` such that
/// 1. it has at least [`MIN_PLATEAU_BLOCKS`] blocks;
/// 2. its blocks are long compared with the correlation time they imply:
///    `2^k >= PLATEAU_BLOCKS_PER_TAU * tau_k` (while blocks are shorter than
///    the correlation time, `tau_k` grows like `2^k / 2`, so this fails by a
///    wide margin);
/// 3. no higher level with at least [`MIN_PLATEAU_BLOCKS`] blocks lies
///    significantly above it: `e_j <= e_k + 2 u_j` for all such `j > k`
///    (catches a second, slower relaxation).
///
/// Then `plateau = true`. If no level qualifies the series is too short;
/// `plateau = false` and the error of the largest level with at least
/// [`MIN_FALLBACK_BLOCKS`] blocks is reported as a lower bound (see
/// [`BlockingEstimate::warning`]). Rule 2 is Sokal's self-consistent window
/// (`W >= c tau(W)`) applied to block sizes. On AR(1) series of `2^15`
/// samples with `tau_int` from 1.5 to 50 it picks errors about 5% low
/// (the residual blocking bias) with about 65% of means within one error bar
/// of the truth. A constant series gets error 0,
/// `tau_int = 0.5` and `plateau = true`.
///
/// Cost `O(n)` time, one `n`-sample buffer.
///
/// # Errors
/// [`StatsError::EmptySeries`] for no samples, [`StatsError::NonFiniteSample`]
/// naming the first NaN or infinite sample, [`StatsError::TooFewSamples`] for
/// fewer than [`MIN_SAMPLES`].
///
/// # Example
/// ```
/// use jam_observables::blocking::block_average;
///
/// let series: Vec<f64> = (0..1000).map(|i| if i % 2 == 0 { 1.0 } else { 3.0 }).collect();
/// let est = block_average(&series)?;
/// assert!((est.mean - 2.0).abs() < 1e-12);
/// assert!(est.plateau);
/// # Ok::<(), jam_observables::StatsError>(())
/// ```
pub fn block_average(series: &[f64]) -> Result<BlockingEstimate, StatsError> {
    if series.is_empty() {
        return Err(StatsError::EmptySeries);
    }
    if let Some((index, &value)) = series.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StatsError::NonFiniteSample { index, value });
    }
    let n = series.len();
    if n < MIN_SAMPLES {
        return Err(StatsError::TooFewSamples {
            n,
            min: MIN_SAMPLES,
        });
    }

    let first = series[0];
    if series.iter().all(|&x| x == first) {
        return Ok(constant_estimate(first, n));
    }

    // Work in units of max |x| so that squares neither overflow nor underflow.
    let scale = series.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let nf = n as f64;
    let mut mean = series.iter().map(|x| x / scale).sum::<f64>() / nf;
    mean += series.iter().map(|x| x / scale - mean).sum::<f64>() / nf;
    let mut blocks: Vec<f64> = series.iter().map(|x| x / scale - mean).collect();

    let mut levels = Vec::new();
    let mut block_size = 1_usize;
    while blocks.len() >= 2 {
        let nb = blocks.len();
        let nbf = nb as f64;
        let m = blocks.iter().sum::<f64>() / nbf;
        let ss: f64 = blocks.iter().map(|b| (b - m) * (b - m)).sum();
        let err = scale * (ss / (nbf * (nbf - 1.0))).sqrt();
        levels.push(BlockLevel {
            block_size,
            n_blocks: nb,
            std_error: err,
            std_error_uncertainty: err / (2.0 * (nbf - 1.0)).sqrt(),
        });
        let half = nb / 2;
        for i in 0..half {
            blocks[i] = 0.5 * (blocks[2 * i] + blocks[2 * i + 1]);
        }
        blocks.truncate(half);
        block_size *= 2;
    }

    let naive = levels[0].std_error;
    let (chosen_level, plateau) = match find_plateau(&levels, naive) {
        Some(k) => (k, true),
        None => {
            let k = levels
                .iter()
                .rposition(|l| l.n_blocks >= MIN_FALLBACK_BLOCKS)
                .unwrap_or(0);
            (k, false)
        }
    };
    let std_error = levels[chosen_level].std_error;
    let ratio = if naive > 0.0 { std_error / naive } else { 1.0 };
    let tau_int = 0.5 * ratio * ratio;
    Ok(BlockingEstimate {
        mean: scale * mean,
        std_error,
        naive_std_error: naive,
        tau_int,
        independent_blocks: nf / (2.0 * tau_int),
        n_samples: n,
        plateau,
        chosen_level,
        levels,
    })
}

/// The plateau level by the rule documented on [`block_average`].
fn find_plateau(levels: &[BlockLevel], naive: f64) -> Option<usize> {
    if naive <= 0.0 {
        // Every sample equals the mean to within rounding.
        return Some(0);
    }
    let trusted = levels
        .iter()
        .take_while(|l| l.n_blocks >= MIN_PLATEAU_BLOCKS)
        .count();
    (0..trusted).find(|&k| {
        let level = &levels[k];
        let r = level.std_error / naive;
        let tau_k = 0.5 * r * r;
        if (level.block_size as f64) < PLATEAU_BLOCKS_PER_TAU * tau_k {
            return false;
        }
        levels[k + 1..trusted]
            .iter()
            .all(|h| h.std_error <= level.std_error + 2.0 * h.std_error_uncertainty)
    })
}

fn constant_estimate(value: f64, n: usize) -> BlockingEstimate {
    let mut levels = Vec::new();
    let mut block_size = 1;
    while n / block_size >= 2 {
        levels.push(BlockLevel {
            block_size,
            n_blocks: n / block_size,
            std_error: 0.0,
            std_error_uncertainty: 0.0,
        });
        block_size *= 2;
    }
    BlockingEstimate {
        mean: value,
        std_error: 0.0,
        naive_std_error: 0.0,
        tau_int: 0.5,
        independent_blocks: n as f64,
        n_samples: n,
        plateau: true,
        chosen_level: 0,
        levels,
    }
}
