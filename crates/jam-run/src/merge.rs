//! Replicas of one state point merged into one measurement (`jam merge`):
//! the pooled correlation tables, the fit of `g(x)` with a jackknife over
//! replicas, and the statics with errors from the scatter between replicas
//! (docs/cluster.md, "Replicas and merging").
//!
//! A replica is a finished run directory (made by `jam run` with its own
//! `--seed`, or `--from` its own starting configuration). [`merge`] reads
//! each one's `checkpoint.json` (its accumulators and samples) and writes
//! `corr.csv`, `windows.csv`, `fit.json`, `summary.json` (the typed
//! [`MergedSummary`]) and the correlation plots in the output directory.
//! The result does not depend on the order in which the directories are
//! given: the replicas are sorted by seed, then starting file, then path,
//! and pooled in that order.
//!
//! ```no_run
//! use std::path::{Path, PathBuf};
//! let dirs: Vec<PathBuf> = (1..=8).map(|s| PathBuf::from(format!("runs/seed-{s}"))).collect();
//! let merged = jam_run::merge::merge(&dirs, Path::new("runs/merged"))?;
//! println!("p = {:?} +- {:?} from {} replicas", merged.p.mean, merged.p.error, merged.replicas);
//! println!("xi = {:?} +- {:?}", merged.fit.xi, merged.fit.xi_error);
//! # Ok::<(), jam_run::RunError>(())
//! ```

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use jam_core::{Harmonic, PairLaw};
use jam_corr::{LineAccumulator, WindowAccumulator};
use jam_observables::{Measurement, block_average};
use serde::{Deserialize, Serialize};

use crate::RunError;
use crate::checkpoint::Checkpoint;
use crate::files::{DirLock, write_json};
use crate::fitting::FitSummary;
use crate::sampling::SampleRow;
use crate::schedule::Schedule;
use crate::summary::{Transport, correlations, plot_correlations, write_correlations_and_fit};

/// What every replica of one state point shares: the physics and the
/// correlation measurement. A merge refuses replicas that differ in any of
/// these (naming the first difference); the seed, the starting file, the
/// strain and the transient may differ.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StatePoint {
    /// Number of particles (counted in the checkpoint, so also right for a
    /// run started `--from` a file).
    pub n: usize,
    /// Box side `L` (units of the small diameter).
    #[serde(rename = "L")]
    pub length: f64,
    /// Packing fraction (as the run was configured).
    pub phi: f64,
    /// Diameter ratio.
    pub ratio: f64,
    /// Shear rate.
    pub rate: f64,
    /// Time step.
    pub dt: f64,
    /// The stepper.
    pub integrator: String,
    /// The pair law's name as the run recorded it
    /// ([`PairLaw::name`]; runs made before other
    /// laws could be run are harmonic).
    pub pair_law: String,
    /// Strain between samples of the statics (the weights of the means are
    /// sample counts, so the samples must stand for equal strains).
    pub sample_every: f64,
    /// Strain between line-correlation frames.
    pub corr_every: f64,
    /// Strain between window frames (as the run used it: `corr_every` for
    /// runs made before the setting existed).
    pub window_every: f64,
    /// Largest grid box side of the line correlations.
    pub grid_h: f64,
    /// Window centres per side.
    pub centres: usize,
}

impl StatePoint {
    /// The state point of a run, from its checkpoint (`N` counted in the
    /// particles, the pair law as recorded, harmonic for older runs).
    pub fn of(ck: &Checkpoint) -> Self {
        let c = &ck.config;
        Self {
            n: ck.id.len(),
            length: ck.length,
            phi: c.phi,
            ratio: c.ratio,
            rate: c.rate,
            dt: c.dt,
            integrator: c.integrator.clone(),
            pair_law: ck
                .pair_law
                .clone()
                .unwrap_or_else(|| Harmonic::default().name()),
            sample_every: c.sample_every,
            corr_every: c.corr_every,
            window_every: c.window_every.unwrap_or(c.corr_every),
            grid_h: c.grid_h,
            centres: c.centres,
        }
    }

    /// The first setting in which `other` differs, as `name a vs b`
    /// (`None` when they are the same state point).
    pub fn first_difference(&self, other: &Self) -> Option<String> {
        let (Ok(serde_json::Value::Object(a)), Ok(serde_json::Value::Object(b))) =
            (serde_json::to_value(self), serde_json::to_value(other))
        else {
            return (self != other).then(|| "the state point".to_string());
        };
        a.iter().find_map(|(k, va)| {
            let vb = b.get(k).unwrap_or(&serde_json::Value::Null);
            (va != vb).then(|| format!("{k} {va} vs {vb}"))
        })
    }
}

/// One replica of a merge, as its run recorded it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Replica {
    /// The run directory, as given to [`merge`].
    pub dir: String,
    /// Seed of its random start (not used when it started from a file).
    pub seed: u64,
    /// Its starting file, if any.
    pub from: Option<String>,
    /// Its transient (strain).
    pub transient: f64,
    /// Its total strain, transient included.
    pub strain: f64,
    /// Samples of the statics.
    pub samples: usize,
    /// Line-correlation frames pooled.
    pub corr_frames: u64,
    /// Window frames pooled.
    pub window_frames: u64,
    /// Correlation frames it left out (two centres in one grid box).
    pub corr_frames_skipped: u64,
}

/// A mean over replicas with its error from the scatter between them.
///
/// With replica means `m_r` over `n_r` samples (`N = sum n_r`, `R`
/// replicas), the mean is the sample-weighted `M = sum n_r m_r / N` (the mean
/// of every sample of every replica), and the error is the standard error of
/// that weighted mean estimated from the between-replica scatter,
///
/// `error^2 = sum n_r (m_r - M)^2 / ((R - 1) N)`,
///
/// which is unbiased when `Var(m_r) = s^2 / n_r` for one `s` (replicas long
/// against the correlation time) and reduces to `sum (m_r - M)^2 / (R (R-1))`
/// for equal `n_r`. Being estimated from `R` values, it is itself uncertain
/// by about `error / sqrt(2 (R - 1))` ([`error_uncertainty`](Self::error_uncertainty)).
///
/// [`drift`](Self::drift) checks the transients: each replica's mean over
/// the second half of its samples minus that over the first half, averaged
/// and given an error the same way; a drift beyond 3 errors sets
/// [`warning`](Self::warning) (the replicas still remember their starts).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MergedMeasured {
    /// The sample-weighted mean over replicas.
    pub mean: Option<f64>,
    /// Its standard error from the scatter between replica means.
    pub error: Option<f64>,
    /// The uncertainty of [`error`](Self::error), `error / sqrt(2 (R - 1))`.
    pub error_uncertainty: Option<f64>,
    /// For comparison: the replicas' own blocking errors combined,
    /// `sqrt(sum (n_r e_r)^2) / N` (a lower bound where a replica's
    /// blocking found no plateau, or where the replicas are too short to
    /// see the slowest fluctuations, which the error between replicas sees).
    pub blocking_error: Option<f64>,
    /// Second-half mean minus first-half mean, weighted over replicas.
    pub drift: Option<f64>,
    /// Its error between replicas.
    pub drift_error: Option<f64>,
    /// Set when the drift exceeds 3 of its errors.
    pub warning: Option<String>,
    /// Samples behind the mean, over all replicas.
    pub samples: usize,
    /// Each replica's mean (its `summary.json` mean), in replica order.
    pub replica_means: Vec<f64>,
    /// Why there is no mean or error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub error_message: Option<String>,
}

/// The `n`-weighted mean of `values` and its error from their scatter,
/// `sqrt(sum n (v - M)^2 / ((R - 1) sum n))` ([`MergedMeasured`]).
fn weighted(values: &[f64], counts: &[f64]) -> (f64, f64) {
    let total: f64 = counts.iter().sum();
    let mean = values.iter().zip(counts).map(|(v, n)| n * v).sum::<f64>() / total;
    let scatter = values
        .iter()
        .zip(counts)
        .map(|(v, n)| n * (v - mean) * (v - mean))
        .sum::<f64>();
    let r = values.len() as f64;
    (mean, (scatter / ((r - 1.0) * total)).sqrt())
}

fn plain_mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

impl MergedMeasured {
    /// The merge of the series of each replica (in replica order, named by
    /// `dirs` in messages).
    fn of(series: &[Vec<f64>], dirs: &[String]) -> Self {
        let failed = |e: String| Self {
            error_message: Some(e),
            ..Self::default()
        };
        if series.len() < 2 {
            return failed("an error between replicas needs at least 2 replicas".into());
        }
        let mut means = Vec::with_capacity(series.len());
        let mut counts = Vec::with_capacity(series.len());
        let mut errors = Vec::with_capacity(series.len());
        let mut drifts = Vec::with_capacity(series.len());
        for (s, dir) in series.iter().zip(dirs) {
            match block_average(s) {
                Ok(b) => {
                    means.push(b.mean);
                    counts.push(b.n_samples as f64);
                    errors.push(b.std_error);
                    let (first, second) = s.split_at(s.len() / 2);
                    drifts.push(plain_mean(second) - plain_mean(first));
                }
                Err(e) => return failed(format!("{dir}: {e}")),
            }
        }
        let total: f64 = counts.iter().sum();
        let (mean, error) = weighted(&means, &counts);
        let (drift, drift_error) = weighted(&drifts, &counts);
        let blocking = errors
            .iter()
            .zip(&counts)
            .map(|(e, n)| (n * e) * (n * e))
            .sum::<f64>()
            .sqrt()
            / total;
        let warning = (drift.abs() > 3.0 * drift_error).then(|| {
            format!(
                "the replicas' second halves differ from their first halves by {drift:.3e} ({:.1} errors): their transients may be too short",
                drift / drift_error
            )
        });
        Self {
            mean: Some(mean),
            error: Some(error),
            error_uncertainty: Some(error / (2.0 * (means.len() - 1) as f64).sqrt()),
            blocking_error: Some(blocking),
            drift: Some(drift),
            drift_error: Some(drift_error),
            warning,
            samples: series.iter().map(Vec::len).sum(),
            replica_means: means,
            error_message: None,
        }
    }

    /// `mean / rate` with `error / |rate|`, the rate exact.
    fn over_rate(&self, rate: f64) -> Transport {
        match (self.mean, self.error) {
            (Some(value), Some(error)) => Transport::over_rate(Measurement { value, error }, rate),
            _ => Transport::failed(
                self.error_message
                    .clone()
                    .unwrap_or_else(|| "no mean".into()),
            ),
        }
    }
}

/// `summary.json` of a merge: the replicas, the state point they share,
/// the statics with errors between replicas and the fit of the pooled
/// `g(x)` with a jackknife over replicas.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MergedSummary {
    /// Number of replicas `R`.
    #[serde(rename = "R")]
    pub replicas: usize,
    /// The replica directories, in replica order (sorted by seed, starting
    /// file, path).
    pub replica_dirs: Vec<String>,
    /// What each replica's run recorded, in the same order.
    pub replica_runs: Vec<Replica>,
    /// The state point every replica shares.
    pub state: StatePoint,
    /// Samples of the statics, over all replicas.
    pub samples: usize,
    /// Line-correlation frames pooled, over all replicas.
    pub corr_frames: u64,
    /// Window frames pooled.
    pub window_frames: u64,
    /// Correlation frames the replicas left out.
    pub corr_frames_skipped: u64,
    /// Energy per particle.
    #[serde(rename = "E")]
    pub energy: MergedMeasured,
    /// Pressure.
    pub p: MergedMeasured,
    /// Shear stress.
    pub sigma: MergedMeasured,
    /// Contact number.
    pub z: MergedMeasured,
    /// Contact number without rattlers.
    pub z_nr: MergedMeasured,
    /// `p / rate` with the error between replicas.
    pub p_over_rate: Transport,
    /// `sigma / rate`.
    pub sigma_over_rate: Transport,
    /// The fit of the pooled `g(x)` (the run's protocol); `*_error` from a
    /// jackknife over replicas (`error_source`, `jackknife_blocks` = `R`).
    pub fit: FitSummary,
    /// The registered observables by name (as the runs'
    /// [`Summary::observables`](crate::Summary::observables)), each merged
    /// like the statics; absent when the replicas registered none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub observables: BTreeMap<String, MergedMeasured>,
}

/// Where the errors of a merged fit come from.
pub const REPLICA_ERROR_SOURCE: &str = "jackknife over replicas";

/// One replica as read from its directory.
struct Loaded {
    dir: String,
    ck: Checkpoint,
    state: StatePoint,
}

/// Read the replica in `dir`: a finished run (with `summary.json`) whose
/// last checkpoint is at its last step.
fn load(dir: &Path) -> Result<Loaded, RunError> {
    let name = dir.display().to_string();
    let fail = |why: String| Err(RunError::Failed(why));
    if !dir.is_dir() {
        return fail(format!("{name} is not a directory"));
    }
    let ck_path = dir.join("checkpoint.json");
    if !ck_path.exists() {
        return fail(format!("{name} holds no run (no checkpoint.json)"));
    }
    if !dir.join("summary.json").exists() {
        return fail(format!(
            "{name} is not a finished run (no summary.json): finish it with `jam run --resume {name}` before merging"
        ));
    }
    let ck = Checkpoint::load(&ck_path)?;
    let total = Schedule::new(&ck.config)
        .map_err(|e| RunError::Failed(format!("{name}: {e}")))?
        .total;
    if ck.step != total {
        return fail(format!(
            "{name} is not a finished run (its checkpoint is at step {} of {total}): finish it with `jam run --resume {name}` before merging",
            ck.step
        ));
    }
    let state = StatePoint::of(&ck);
    Ok(Loaded {
        dir: name,
        ck,
        state,
    })
}

/// The replicas' order: seed, then starting file, then path.
fn order(a: &Loaded, b: &Loaded) -> std::cmp::Ordering {
    let key = |l: &Loaded| (l.ck.config.seed, l.ck.config.from.clone(), l.dir.clone());
    key(a).cmp(&key(b))
}

/// Refuse replicas of different state points, one directory given twice,
/// and two runs of one trajectory (the same seed without a starting file,
/// or the same starting file).
fn check(replicas: &[Loaded]) -> Result<(), RunError> {
    let first = &replicas[0];
    for r in &replicas[1..] {
        if let Some(d) = first.state.first_difference(&r.state) {
            return Err(RunError::Failed(format!(
                "{} and {} are runs of different state points ({d}): merge only replicas of one state point",
                first.dir, r.dir
            )));
        }
    }
    let names =
        |l: &Loaded| -> Vec<String> { l.ck.observables.iter().map(|o| o.name.clone()).collect() };
    for r in &replicas[1..] {
        if names(first) != names(r) {
            return Err(RunError::Failed(format!(
                "{} and {} were sampled with different observables ([{}] vs [{}]): merge only replicas that registered the same ones",
                first.dir,
                r.dir,
                names(first).join(", "),
                names(r).join(", ")
            )));
        }
    }
    for (i, a) in replicas.iter().enumerate() {
        for b in &replicas[i + 1..] {
            let same_dir = match (fs::canonicalize(&a.dir), fs::canonicalize(&b.dir)) {
                (Ok(x), Ok(y)) => x == y,
                _ => a.dir == b.dir,
            };
            if same_dir {
                return Err(RunError::Failed(format!(
                    "{} and {} are the same directory: give each replica once",
                    a.dir, b.dir
                )));
            }
            let (ca, cb) = (&a.ck.config, &b.ck.config);
            let start = match (&ca.from, &cb.from) {
                (None, None) if ca.seed == cb.seed => Some(format!("seed {}", ca.seed)),
                (Some(x), Some(y)) if x == y => Some(format!("--from {x}")),
                _ => None,
            };
            if let Some(start) = start {
                return Err(RunError::Failed(format!(
                    "{} and {} start from the same configuration ({start}): they follow one trajectory, not independent replicas",
                    a.dir, b.dir
                )));
            }
            if let Some(strain) = shared_trajectory(&a.ck.samples, &b.ck.samples) {
                return Err(RunError::Failed(format!(
                    "{} and {} follow one trajectory (p and sigma equal to 1e-6 at strain {strain} and after): a run from a frame of its own state point continues that trajectory for many strain units; start replicas as docs/cluster.md says (\"Replicas and merging\")",
                    a.dir, b.dir
                )));
            }
        }
    }
    Ok(())
}

/// Samples at one strain whose `p` and `sigma` agree to this relative
/// difference are the same state (independent runs agree this well in both
/// about once in 10^10 samples).
const SAME_STATE: f64 = 1e-6;

/// Samples in the same state that make two runs one trajectory.
const SAME_STATE_SAMPLES: usize = 3;

/// The first strain from which the samples of `a` and `b` show one
/// trajectory: [`SAME_STATE_SAMPLES`] samples at equal strains (to 1e-9)
/// with `p` and `sigma` equal to [`SAME_STATE`]. Runs started from frames
/// of one trajectory at its own state point share their strains (a run
/// keeps its starting frame's strain) and follow it long after their start.
fn shared_trajectory(a: &[SampleRow], b: &[SampleRow]) -> Option<f64> {
    let mut sorted: Vec<&SampleRow> = b.iter().collect();
    sorted.sort_by(|x, y| x.strain.total_cmp(&y.strain));
    let close = |x: f64, y: f64| (x - y).abs() <= SAME_STATE * x.abs().max(y.abs());
    let mut same = a.iter().filter(|ra| {
        let tol = 1e-9 * ra.strain.abs().max(1.0);
        let from = sorted.partition_point(|rb| rb.strain < ra.strain - tol);
        sorted[from..]
            .iter()
            .take_while(|rb| rb.strain <= ra.strain + tol)
            .any(|rb| close(ra.pressure, rb.pressure) && close(ra.sigma, rb.sigma))
    });
    let first = same.next()?.strain;
    (same.count() + 1 >= SAME_STATE_SAMPLES).then_some(first)
}

/// Every registered observable (the same names in every replica, checked
/// by [`check`]) merged across the replicas like the statics.
fn observables(replicas: &[Loaded], dirs: &[String]) -> BTreeMap<String, MergedMeasured> {
    let Some(first) = replicas.first() else {
        return BTreeMap::new();
    };
    first
        .ck
        .observables
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let series: Vec<Vec<f64>> = replicas
                .iter()
                .map(|r| r.ck.observables[k].values.clone())
                .collect();
            (o.name.clone(), MergedMeasured::of(&series, dirs))
        })
        .collect()
}

/// Pool `blocks` into one accumulator, in block order; an error names
/// `dir`.
pub(crate) fn pooled<T: Default>(
    blocks: &[T],
    dir: &str,
    merge: impl Fn(&mut T, &T) -> Result<(), jam_corr::CorrError>,
) -> Result<T, RunError> {
    let mut acc = T::default();
    for b in blocks {
        merge(&mut acc, b).map_err(|e| RunError::Failed(format!("{dir}: {e}")))?;
    }
    Ok(acc)
}

/// Merge the finished replicas in `dirs` into the directory `out`.
///
/// Each replica's correlation blocks (`line_blocks`, `window_blocks` of its
/// `checkpoint.json`) are pooled into one accumulator per replica, and
/// those into one over all replicas, in replica order (seed, starting file,
/// path: not the order of `dirs`), so the result is the same for any order
/// of `dirs` and any thread count. `g(x)` is fitted with the run's protocol
/// ([`fitting::fit_with_jackknife`](crate::fitting::fit_with_jackknife))
/// with the replicas as jackknife blocks, so its errors come from the
/// spread between replicas; the statics are
/// [`MergedMeasured`]. Writes `corr.csv`, `windows.csv`, `fit.json`,
/// `summary.json` (the returned [`MergedSummary`]) and `g.svg`, `gxgy.svg`,
/// `windows.svg` in `out`, which is created and locked for the merge.
///
/// # Errors
/// [`RunError::Failed`], in one line naming the directory: fewer than 2
/// replicas; a directory that is not a finished run (no `summary.json`, or
/// a checkpoint short of the last step); replicas of different state points
/// ([`StatePoint`], the differing setting named); a directory given twice,
/// or two replicas with the same start or samples (one trajectory); an
/// `out` that holds a run (a replica, say); a file that cannot be read or
/// written.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergedSummary, RunError> {
    if dirs.len() < 2 {
        return Err(RunError::Failed(format!(
            "merging needs at least 2 replicas, got {}: errors come from the spread between replicas",
            dirs.len()
        )));
    }
    let mut replicas = dirs
        .iter()
        .map(|d| load(d))
        .collect::<Result<Vec<_>, _>>()?;
    replicas.sort_by(order);
    check(&replicas)?;
    if out.join("run.json").exists() || out.join("checkpoint.json").exists() {
        return Err(RunError::Failed(format!(
            "{} holds a run (run.json); write the merge into another directory",
            out.display()
        )));
    }
    fs::create_dir_all(out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let _lock = DirLock::acquire(out)?;

    let dir_names: Vec<String> = replicas.iter().map(|r| r.dir.clone()).collect();
    let mut lines = Vec::with_capacity(replicas.len());
    let mut line = LineAccumulator::new();
    let mut windows = WindowAccumulator::new();
    for r in &replicas {
        let l = pooled(&r.ck.line_blocks, &r.dir, LineAccumulator::merge)?;
        let w = pooled(&r.ck.window_blocks, &r.dir, WindowAccumulator::merge)?;
        line.merge(&l)
            .map_err(|e| RunError::Failed(format!("{}: {e}", r.dir)))?;
        windows
            .merge(&w)
            .map_err(|e| RunError::Failed(format!("{}: {e}", r.dir)))?;
        lines.push(l);
    }
    let state = replicas[0].state.clone();
    let length = state.length;
    let corr = correlations(&line, &windows);
    if corr.is_err() {
        // No tables of an earlier merge into `out` may stand beside this summary.
        for stale in ["corr.csv", "windows.csv", "fit.json"] {
            let _ = fs::remove_file(out.join(stale));
        }
    }
    let fit = write_correlations_and_fit(out, &corr, &lines, length, |fit| {
        if fit.summary.model.is_some() {
            fit.summary.error_source = Some(REPLICA_ERROR_SOURCE.into());
        }
        fit.json["jackknife"] =
            serde_json::to_value(&fit.summary).unwrap_or(serde_json::Value::Null);
    })?;

    let column = |f: fn(&SampleRow) -> f64| -> Vec<Vec<f64>> {
        replicas
            .iter()
            .map(|r| r.ck.samples.iter().map(f).collect())
            .collect()
    };
    let stat = |f: fn(&SampleRow) -> f64| MergedMeasured::of(&column(f), &dir_names);
    let (p, sigma) = (stat(|r| r.pressure), stat(|r| r.sigma));
    let summary = MergedSummary {
        replicas: replicas.len(),
        replica_dirs: dir_names.clone(),
        replica_runs: replicas
            .iter()
            .map(|r| {
                let c = &r.ck.config;
                Replica {
                    dir: r.dir.clone(),
                    seed: c.seed,
                    from: c.from.clone(),
                    transient: c.transient,
                    strain: c.strain,
                    samples: r.ck.samples.len(),
                    corr_frames: r.ck.corr_frames,
                    window_frames: r.ck.window_frames.unwrap_or(r.ck.corr_frames),
                    corr_frames_skipped: r.ck.corr_skipped,
                }
            })
            .collect(),
        samples: replicas.iter().map(|r| r.ck.samples.len()).sum(),
        corr_frames: replicas.iter().map(|r| r.ck.corr_frames).sum(),
        window_frames: replicas
            .iter()
            .map(|r| r.ck.window_frames.unwrap_or(r.ck.corr_frames))
            .sum(),
        corr_frames_skipped: replicas.iter().map(|r| r.ck.corr_skipped).sum(),
        energy: stat(|r| r.energy),
        p_over_rate: p.over_rate(state.rate),
        sigma_over_rate: sigma.over_rate(state.rate),
        p,
        sigma,
        z: stat(|r| r.z),
        z_nr: stat(|r| r.z_nr),
        fit,
        state,
        observables: observables(&replicas, &dir_names),
    };
    let value = serde_json::to_value(&summary).map_err(|e| e.to_string())?;
    write_json(&out.join("summary.json"), &value)?;
    plot_correlations(out, &corr, &summary.fit, length)?;
    Ok(summary)
}
