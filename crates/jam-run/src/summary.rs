//! `summary.json` as a type: the steady-state means with blocking errors,
//! the transport coefficients, the fit of `g(x)` and the registered
//! observables, with the state point (`n`, `L`, `phi`, `rate`) beside them.

use std::collections::BTreeMap;
use std::path::Path;

use jam_corr::{LineAccumulator, LineCorrelations, WindowAccumulator, WindowCorrelations};
use jam_observables::{Measurement, block_average, transport_coefficient};
use serde::{Deserialize, Serialize};

use crate::config::RunConfig;
use crate::files::{write_atomic, write_json};
use crate::fitting::{self, FitSummary, RunFit};
use crate::plots;
use crate::sampling::{Accumulated, SampleRow};

/// A steady-state mean with its blocking error (docs/model.md,
/// "Observables"); all `None` and `error_message` set when the series could
/// not be averaged (too few samples, a non-finite value).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Mean over the samples.
    pub mean: Option<f64>,
    /// Its standard error from the blocking plateau.
    pub error: Option<f64>,
    /// Integrated autocorrelation time, in samples.
    pub tau_int_samples: Option<f64>,
    /// Effectively independent blocks.
    pub independent_blocks: Option<f64>,
    /// Samples averaged.
    pub samples: Option<usize>,
    /// Whether the blocking reached a plateau (else the error is a lower bound).
    pub plateau: Option<bool>,
    /// Why the error is only a lower bound, if it is.
    pub warning: Option<String>,
    /// Why there is no mean.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_message: Option<String>,
}

impl Measured {
    /// The blocking average of `series`.
    pub fn of(series: &[f64]) -> Self {
        match block_average(series) {
            Ok(b) => Self {
                mean: Some(b.mean),
                error: Some(b.std_error),
                tau_int_samples: Some(b.tau_int),
                independent_blocks: Some(b.independent_blocks),
                samples: Some(b.n_samples),
                plateau: Some(b.plateau),
                warning: b.warning(),
                error_message: None,
            },
            Err(e) => Self {
                error_message: Some(e.to_string()),
                ..Self::default()
            },
        }
    }
}

/// A transport coefficient `<stress>/rate` with its error.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transport {
    /// The coefficient.
    pub mean: Option<f64>,
    /// Its error.
    pub error: Option<f64>,
    /// Why there is none (too few samples, zero rate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_message: Option<String>,
}

impl Transport {
    /// `<series>/rate` with the blocking error of the mean.
    pub fn of(series: &[f64], rate: f64) -> Self {
        match block_average(series) {
            Ok(b) => Self::over_rate(b.measurement(), rate),
            Err(e) => Self::failed(e.to_string()),
        }
    }

    /// `mean / rate` with `error / |rate|`, the rate exact (a run's
    /// blocking mean here, the mean over replicas in a merge).
    pub(crate) fn over_rate(mean: Measurement, rate: f64) -> Self {
        match transport_coefficient(mean, rate) {
            Ok(m) => Self {
                mean: Some(m.value),
                error: Some(m.error),
                error_message: None,
            },
            Err(e) => Self::failed(e.to_string()),
        }
    }

    /// No coefficient, and why.
    pub(crate) fn failed(why: String) -> Self {
        Self {
            error_message: Some(why),
            ..Self::default()
        }
    }
}

/// The pooled line correlations and windows of a run or a merge, or why
/// there are none (no frame pooled: every one collided on the grid).
pub(crate) type Correlations = Result<(LineCorrelations, WindowCorrelations), String>;

/// The tables of the pooled accumulators.
pub(crate) fn correlations(line: &LineAccumulator, windows: &WindowAccumulator) -> Correlations {
    line.result()
        .and_then(|l| windows.result().map(|w| (l, w)))
        .map_err(|e| e.to_string())
}

/// Write `corr.csv`, `windows.csv` and `fit.json` into `dir`: the fit of
/// `g(x)` with a jackknife over `blocks` (a run's blocks of frames, a merge's
/// replicas), which `adjust` may amend before `fit.json` is written. Without
/// correlations, no file, and the fit says why.
pub(crate) fn write_correlations_and_fit(
    dir: &Path,
    corr: &Correlations,
    blocks: &[LineAccumulator],
    length: f64,
    adjust: impl FnOnce(&mut RunFit),
) -> Result<FitSummary, String> {
    match corr {
        Ok((line, windows)) => {
            write_atomic(&dir.join("corr.csv"), |w| line.to_csv(w))?;
            write_atomic(&dir.join("windows.csv"), |w| windows.to_csv(w))?;
            let mut fit = fitting::fit_with_jackknife(line, blocks, length);
            adjust(&mut fit);
            write_json(&dir.join("fit.json"), &fit.json)?;
            Ok(fit.summary)
        }
        Err(e) => Ok(FitSummary {
            error_message: Some(format!("no correlations: {e}")),
            ..FitSummary::default()
        }),
    }
}

/// The correlation plots (`g.svg`, `gxgy.svg`, `windows.svg`) in `dir`,
/// with the curve of `fit`; none without correlations.
pub(crate) fn plot_correlations(
    dir: &Path,
    corr: &Correlations,
    fit: &FitSummary,
    length: f64,
) -> Result<(), String> {
    if let Ok((line, windows)) = corr {
        let (x, _) = fitting::fit_points(line);
        let curve = fitting::curve(fit, &x, length);
        plots::corr_plots(dir, line, windows, curve, length)?;
    }
    Ok(())
}

/// A run's `summary.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Number of particles.
    pub n: usize,
    /// Box side `L` (units of the small diameter).
    #[serde(rename = "L")]
    pub length: f64,
    /// Packing fraction.
    pub phi: f64,
    /// Shear rate.
    pub rate: f64,
    /// Samples of the statics.
    pub samples: usize,
    /// Line-correlation frames pooled.
    pub corr_frames: u64,
    /// Window frames pooled.
    pub window_frames: u64,
    /// Frames left out because two centres shared a grid box.
    pub corr_frames_skipped: u64,
    /// Set when frames were left out.
    pub corr_warning: Option<String>,
    /// Energy per particle.
    #[serde(rename = "E")]
    pub energy: Measured,
    /// Pressure.
    pub p: Measured,
    /// Shear stress.
    pub sigma: Measured,
    /// Contact number.
    pub z: Measured,
    /// Contact number without rattlers.
    pub z_nr: Measured,
    /// `p / rate`.
    pub p_over_rate: Transport,
    /// `sigma / rate` (the viscosity).
    pub sigma_over_rate: Transport,
    /// The fit of `g(x)`.
    pub fit: FitSummary,
    /// The registered observables by name (absent when none was registered).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub observables: BTreeMap<String, Measured>,
}

/// Write the summary, the correlation tables, the fit and the plots.
pub(crate) fn summarise(
    dir: &Path,
    config: &RunConfig,
    length: f64,
    acc: &Accumulated,
) -> Result<Summary, String> {
    let col = |f: fn(&SampleRow) -> f64| acc.samples.iter().map(f).collect::<Vec<f64>>();
    let (p, sigma) = (col(|r| r.pressure), col(|r| r.sigma));
    let mut pooled_line = LineAccumulator::new();
    for b in &acc.line_blocks {
        pooled_line.merge(b).map_err(|e| e.to_string())?;
    }
    let mut pooled_windows = WindowAccumulator::new();
    for b in &acc.window_blocks {
        pooled_windows.merge(b).map_err(|e| e.to_string())?;
    }
    // Without any correlation frame (every one collided on the grid) the
    // statics are still summarised; the fit says why it is missing.
    let corr = correlations(&pooled_line, &pooled_windows);
    let fit = write_correlations_and_fit(dir, &corr, &acc.line_blocks, length, |_| {})?;
    let summary = Summary {
        n: config.n,
        length,
        phi: config.phi,
        rate: config.rate,
        samples: acc.samples.len(),
        corr_frames: acc.corr_frames,
        window_frames: acc.window_frames,
        corr_frames_skipped: acc.corr_skipped,
        corr_warning: (acc.corr_skipped > 0).then(|| format!(
            "{} correlation frames were left out: two particle centres shared a grid box; use a smaller --grid-h",
            acc.corr_skipped
        )),
        energy: Measured::of(&col(|r| r.energy)),
        p: Measured::of(&p),
        sigma: Measured::of(&sigma),
        z: Measured::of(&col(|r| r.z)),
        z_nr: Measured::of(&col(|r| r.z_nr)),
        p_over_rate: Transport::of(&p, config.rate),
        sigma_over_rate: Transport::of(&sigma, config.rate),
        fit,
        observables: acc
            .observables
            .iter()
            .map(|s| (s.name.clone(), Measured::of(&s.values)))
            .collect(),
    };
    let value = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
    write_json(&dir.join("summary.json"), &value)?;
    plots::timeseries_plots(dir, &acc.samples)?;
    plot_correlations(dir, &corr, &summary.fit, length)?;
    Ok(summary)
}
