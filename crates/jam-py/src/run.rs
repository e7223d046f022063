//! `jam.run` and `jam.defaults`: a [`jam_run::Run`] of the harmonic model
//! from keyword settings, with observers written in Python
//! ([`crate::observe`]), with the GIL released while it steps.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::time::Duration;

use jam_run::{Run, RunConfig, RunError, RunOptions};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde_json::{Map, Value};

use crate::convert::{json_to_py, object, py_to_json};
use crate::observe::{PyColumn, Raised, columns};

/// [`RunConfig::default`] in its serde form (the keys of `run.json`'s
/// `config`): the settings `jam.run` accepts and their defaults.
///
/// # Errors
/// Never in practice (the default serialises); a `ValueError` otherwise.
pub fn default_settings() -> PyResult<Map<String, Value>> {
    let value = serde_json::to_value(RunConfig::default())
        .map_err(|e| PyValueError::new_err(format!("the default settings: {e}")))?;
    object(value, "the default settings")
}

/// The Python name of a setting: `from` is a keyword in Python, so it is
/// passed as `from_` (`from` is accepted too, through `**{"from": ...}`).
fn python_name(key: &str) -> &str {
    if key == "from" { "from_" } else { key }
}

/// The settings of `kwargs` over [`RunConfig::default`], each checked.
///
/// # Errors
/// `ValueError` naming every unknown setting (with the known ones), the
/// first setting of the wrong type, or the first value
/// [`RunConfig::validate`] refuses (with the Python names of the settings).
pub fn run_config(kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<RunConfig> {
    let defaults = default_settings()?;
    let mut given: Vec<(String, Value)> = Vec::new();
    let mut unknown: Vec<String> = Vec::new();
    if let Some(kwargs) = kwargs {
        for (k, v) in kwargs.iter() {
            let key: String = k.extract()?;
            let name = if key == "from_" {
                "from".to_owned()
            } else {
                key.clone()
            };
            if !defaults.contains_key(&name) {
                unknown.push(key);
                continue;
            }
            if given.iter().any(|(g, _)| *g == name) {
                return Err(PyValueError::new_err(
                    "from_ and from are the same setting: give one of them",
                ));
            }
            let value = py_to_json(python_name(&name), &v)?;
            given.push((name, value));
        }
    }
    if !unknown.is_empty() {
        unknown.sort();
        let known: Vec<&str> = defaults.keys().map(|k| python_name(k)).collect();
        return Err(PyValueError::new_err(format!(
            "unknown run setting{} {}; the settings are {}",
            if unknown.len() == 1 { "" } else { "s" },
            unknown.join(", "),
            known.join(", ")
        )));
    }
    let mut settings = defaults.clone();
    for (name, value) in given {
        // One setting at a time over the defaults, so that a type error
        // names the setting (serde's message alone does not).
        let mut one = defaults.clone();
        one.insert(name.clone(), value.clone());
        serde_json::from_value::<RunConfig>(Value::Object(one))
            .map_err(|e| PyValueError::new_err(format!("{}: {e}", python_name(&name))))?;
        settings.insert(name, value);
    }
    let config: RunConfig = serde_json::from_value(Value::Object(settings))
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    config
        .validate()
        .map_err(|e| PyValueError::new_err(python_flags(&e, &defaults)))?;
    Ok(config)
}

/// `message` with each `jam` flag of a setting (`--sample-every`) replaced by
/// the setting's Python name (`sample_every`).
fn python_flags(message: &str, settings: &Map<String, Value>) -> String {
    let mut flags: Vec<(String, &str)> = settings
        .keys()
        .map(|k| (format!("--{}", k.replace('_', "-")), python_name(k)))
        .collect();
    // Longest first, so that no flag is replaced inside a longer one.
    flags.sort_by_key(|(f, _)| std::cmp::Reverse(f.len()));
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    'scan: while !rest.is_empty() {
        for (flag, name) in &flags {
            if let Some(after) = rest.strip_prefix(flag.as_str())
                && !after.starts_with(|c: char| c.is_alphanumeric() || c == '-' || c == '_')
            {
                out.push_str(name);
                rest = after;
                continue 'scan;
            }
        }
        let mut chars = rest.chars();
        if let Some(c) = chars.next() {
            out.push(c);
        }
        rest = chars.as_str();
    }
    out
}

/// Run (or continue) a sheared simulation of the bidisperse harmonic disks in
/// the directory `out`, as `jam run --out OUT` does, and return its summary:
/// the dict that `OUT/summary.json` holds (the same keys and values, as
/// `json.load` reads that file).
///
/// Units: small diameter d_s = 1, contact stiffness k_e = 1, drag k_d = 1,
/// time t0 = k_d d_s^2 / k_e. Strains are dimensionless; the shear rate is
/// in 1/t0; the flow is u(y) = rate (y - L/2) along x.
///
/// Settings (keywords; the defaults are `jam.defaults()`, the main job):
///
/// - n: number of disks, ceil(n/2) small (diameter 1), the rest big
///   (diameter `ratio`).
/// - phi: packing fraction (0.8433 is phi_J).
/// - ratio: big over small diameter (1.4).
/// - rate: shear rate gammadot, 1/t0 (1e-3; 0 relaxes without shear).
/// - dt: time step, t0 (0.2).
/// - integrator: "heun" or "euler".
/// - seed: seed of the random start.
/// - transient: strain discarded before sampling (time units at rate 0);
///   must be below `strain`.
/// - strain: total strain of the run, transient included.
/// - sample_every: strain between samples of the statics.
/// - corr_every: strain between line-correlation frames (g_x, g_y, g).
/// - window_every: strain between window frames (C_rot, C_div); None: at
///   every line-correlation frame.
/// - frames_every: strain between frames written to frames.xyz (0: none).
/// - checkpoint_every: strain between checkpoints (one is also written at
///   the end).
/// - grid_h: largest grid box side h_max of the line correlations, d_s.
/// - centres: window centres per side.
/// - skin: neighbour-list skin, d_s.
/// - from_: start from the last frame of this extended-XYZ file (a str or
///   a path) instead of a random packing.
///
/// observers (keyword, not a setting): a list of Python objects, each with
/// `name` (str), `measure(state)` returning a float (the column `name` of
/// OUT/observables.csv), or a dict of floats with the keys its attribute
/// `columns` lists (columns `name.key`), and optionally `every`, a strain
/// interval (at least sample_every). `state` is a `jam.State`: numpy arrays
/// x, y (wrapped positions), vx, vy (nonaffine velocities), diameter,
/// species, id, and strain, step, time, L, shear_rate. Each observer is
/// measured at the samples of the statics after the transient (with
/// `every`: at the first sample at or after each multiple of `every`, and
/// at the first sample after a resume; the rows between repeat the last
/// value), kept in checkpoints (a resume needs the same observers) and
/// summarised in summary.json's `observables` with a blocking error. An
/// exception in `measure` stops the run: RuntimeError naming the observer,
/// step and strain, with the exception as its `__cause__`; the files written
/// so far are kept (timeseries.csv and observables.csv up to the last
/// sample, the checkpoints), and the same call continues from the last
/// checkpoint.
///
/// threads (keyword, not a setting of the run): worker threads, all cores
/// when None (as `jam run --threads`); the results do not depend on it.
/// The workers poll between steps: give a run no more threads than the
/// cores it has to itself.
///
/// Returned keys, as summary.json: n, L (box side, d_s), phi, rate,
/// samples, corr_frames, window_frames, E (energy per particle, k_e), p and
/// sigma (pressure and shear stress, k_e/d_s^2), z, z_nr, each a dict with
/// mean and blocking error (None where not measurable, with error_message),
/// p_over_rate and sigma_over_rate (eta_p and eta, k_e t0/d_s^2), fit (the
/// fit of g(x): model, xi, its jackknife error and start-shift systematic;
/// the full protocol is in OUT/fit.json) and observables. docs/cli.md lists
/// every key.
///
/// A directory that already holds this run (same settings) is continued
/// from its checkpoint, a finished one summarised again; one that holds a
/// run with other settings is refused. The GIL is released while the run
/// steps (other Python threads go on); Ctrl-C stops it after the current
/// step with a checkpoint written, and raises KeyboardInterrupt: calling
/// `jam.run` again with the same `out` and settings continues it.
///
/// Raises ValueError for an unknown setting (naming it), a value of the
/// wrong type or out of range; RuntimeError with jam's one-line reason when
/// the run fails (a directory that cannot be written, an unstable step).
#[pyfunction]
#[pyo3(signature = (out, *, threads = None, observers = None, **settings))]
pub fn run<'py>(
    py: Python<'py>,
    out: PathBuf,
    threads: Option<usize>,
    observers: Option<&Bound<'py, PyAny>>,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let config = run_config(settings)?;
    if threads == Some(0) {
        return Err(PyValueError::new_err("threads must be at least 1"));
    }
    let raised: Raised = Arc::default();
    let observers = match observers {
        Some(objs) if !objs.is_none() => {
            let cols = columns(objs, config.sample_every, &raised)?;
            if !cols.is_empty() {
                crate::frames::require_numpy(py, "jam.run with observers (jam.State)")?;
            }
            cols
        }
        _ => Vec::new(),
    };
    let stop = Arc::new(AtomicBool::new(false));
    let options = RunOptions {
        out: out.clone(),
        stop_after: None,
        stop: Some(Arc::clone(&stop)),
        progress: None,
    };
    let (result, interrupted) =
        py.detach(|| run_watched(config, options, threads, observers, &stop));
    let observer_error = raised
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner)
        .take();
    match result {
        Ok(summary) => {
            let value = serde_json::to_value(&summary)
                .map_err(|e| PyRuntimeError::new_err(format!("the summary: {e}")))?;
            json_to_py(py, &value)
        }
        Err(Failure::Run(e @ RunError::Stopped { .. })) => Err(match interrupted {
            Some(raised) => raised,
            None => PyRuntimeError::new_err(e.to_string()),
        }),
        Err(Failure::Run(e)) => {
            let err = PyRuntimeError::new_err(e.to_string());
            if let Some(cause) = observer_error {
                err.set_cause(py, Some(cause));
            }
            Err(err)
        }
        Err(Failure::Other(e)) => Err(PyRuntimeError::new_err(e)),
    }
}

/// Why [`run_watched`] returned no summary.
enum Failure {
    /// The run's own error.
    Run(RunError),
    /// The thread pool could not start, or the run panicked.
    Other(String),
}

/// How often the calling thread lets Python handle signals while a run steps.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// Run on a thread of its own, inside a rayon pool of `threads` workers
/// (all cores when `None`) as `jam run` does (the step loop must run inside
/// a pool: called from outside one, rayon allocates now and then). The
/// calling thread, holding no GIL, waits and lets Python run its signal
/// handlers every [`SIGNAL_POLL`]: one that raises (Ctrl-C:
/// KeyboardInterrupt) sets `stop`, so that the run writes a checkpoint and
/// returns [`RunError::Stopped`]; the raised error is returned beside it.
fn run_watched(
    config: RunConfig,
    options: RunOptions,
    threads: Option<usize>,
    observers: Vec<PyColumn>,
    stop: &AtomicBool,
) -> (Result<jam_run::Summary, Failure>, Option<PyErr>) {
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            let mut pool = rayon::ThreadPoolBuilder::new();
            if let Some(t) = threads {
                pool = pool.num_threads(t);
            }
            let result = match pool.build() {
                Ok(pool) => pool.install(|| {
                    let out = options.out.clone();
                    let mut run = Run::new(config, out).options(options);
                    for o in observers {
                        run = run.observe(o);
                    }
                    run.start_or_resume().map_err(Failure::Run)
                }),
                Err(e) => Err(Failure::Other(format!("cannot start the thread pool: {e}"))),
            };
            // The receiver waits until this is sent; it is never dropped first.
            let _ = tx.send(result);
        });
        let mut raised = None;
        let result = loop {
            match rx.recv_timeout(SIGNAL_POLL) {
                Ok(result) => break result,
                Err(RecvTimeoutError::Timeout) => {
                    if raised.is_none()
                        && let Err(e) = Python::attach(|py| py.check_signals())
                    {
                        raised = Some(e);
                        stop.store(true, Ordering::Relaxed);
                    }
                }
                // The worker ended without sending: it panicked.
                Err(RecvTimeoutError::Disconnected) => {
                    break Err(Failure::Other("the run ended without a result".into()));
                }
            }
        };
        let result = match (worker.join(), result) {
            (Err(panic), _) => Err(Failure::Other(format!(
                "the run panicked: {}",
                panic_message(panic.as_ref())
            ))),
            (Ok(()), result) => result,
        };
        (result, raised)
    })
}

/// The message of a panic payload.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> &str {
    payload
        .downcast_ref::<&str>()
        .copied()
        .or_else(|| payload.downcast_ref::<String>().map(String::as_str))
        .unwrap_or("(no message)")
}

/// The default settings of `jam.run` as a dict (the main job: N = 4096 at
/// phi = 0.8433, rate 1e-3, Heun at dt = 0.2, strain 10 with 1 of
/// transient); the key `from` is passed to `jam.run` as `from_`.
#[pyfunction]
pub fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyAny>> {
    json_to_py(py, &Value::Object(default_settings()?))
}

/// The box side L (in d_s) of a run of n disks at packing fraction phi,
/// ceil(n/2) small (diameter 1) and the rest big (diameter ratio):
/// L = sqrt(pi sum d^2 / (4 phi)), the formula `jam run` builds its box
/// with (jam_core::Bidisperse::box_length; docs/model.md, "Particles and
/// box"). Runs since jam records L also have it in summary.json and run.json.
#[pyfunction]
#[pyo3(signature = (n, phi, ratio = 1.4))]
pub fn box_length(n: usize, phi: f64, ratio: f64) -> PyResult<f64> {
    let b = jam_core::Bidisperse::new(n, phi).ratio(ratio);
    b.validate()
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

/// The steps `jam run` takes for a strain `interval` at `rate` and time
/// step `dt` (time units at zero rate): `interval / (|rate| dt)` as a whole
/// count, the nearest integer within 1e-9 of it and otherwise rounded up,
/// at least 1 for a positive interval and 0 for one `<= 0`
/// (jam_integrate::steps_for_interval). At 3e-4 and dt = 0.2 a frame every
/// 0.01 strain is 167 steps, not 166.67.
#[pyfunction]
pub fn steps_for_interval(interval: f64, rate: f64, dt: f64) -> u64 {
    jam_integrate::steps_for_interval(interval, rate, dt)
}

/// The strain one step advances, `|rate| dt` (the time `dt` at zero rate):
/// a count of steps times this is the strain it covered
/// (jam_integrate::strain_per_step).
#[pyfunction]
pub fn strain_per_step(rate: f64, dt: f64) -> f64 {
    jam_integrate::strain_per_step(rate, dt)
}
