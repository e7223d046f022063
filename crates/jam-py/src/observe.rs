//! Observers written in Python: objects with `name`, an optional `every`
//! and `measure(state)`, sampled by a run as its Rust [`Observable`]s are
//! (one column of `observables.csv` each, kept in checkpoints, summarised in
//! `summary.json`).

use std::sync::{Arc, Mutex, PoisonError};

use jam_integrate::{Frame, ObserverError};
use jam_run::Observable;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// What an observer's `measure` sees: one configuration of the run, with
/// the arrays in the run's memory order (`id` gives each disk's stable id).
///
/// - x, y: positions wrapped into [0, L), d_s (float64 arrays).
/// - vx, vy: nonaffine velocities dv = F / k_d, d_s/t0 (the affine flow
///   u(y) = shear_rate (y - L/2) excluded).
/// - diameter: diameters, d_s; species: 0 small, 1 big; id: stable ids.
/// - strain, step, time (t0), L (box side, d_s), shear_rate (1/t0).
#[pyclass(frozen, module = "jam", name = "State")]
pub struct State {
    /// Positions along the flow.
    #[pyo3(get)]
    x: Py<PyArray1<f64>>,
    /// Positions across the flow.
    #[pyo3(get)]
    y: Py<PyArray1<f64>>,
    /// Nonaffine velocity along the flow.
    #[pyo3(get)]
    vx: Py<PyArray1<f64>>,
    /// Nonaffine velocity across the flow.
    #[pyo3(get)]
    vy: Py<PyArray1<f64>>,
    /// Diameters.
    #[pyo3(get)]
    diameter: Py<PyArray1<f64>>,
    /// Species (0 small, 1 big).
    #[pyo3(get)]
    species: Py<PyArray1<i64>>,
    /// Stable ids.
    #[pyo3(get)]
    id: Py<PyArray1<i64>>,
    /// Strain.
    #[pyo3(get)]
    strain: f64,
    /// Step since the run's origin.
    #[pyo3(get)]
    step: u64,
    /// Time, t0.
    #[pyo3(get)]
    time: f64,
    /// Box side.
    #[pyo3(get, name = "L")]
    length: f64,
    /// Shear rate.
    #[pyo3(get)]
    shear_rate: f64,
}

#[pymethods]
impl State {
    fn __repr__(&self) -> String {
        format!(
            "jam.State(step={}, strain={}, L={}, n={})",
            self.step,
            self.strain,
            self.length,
            Python::attach(|py| self.x.bind(py).len().unwrap_or(0))
        )
    }
}

impl State {
    /// The state of one frame of the run.
    fn of(py: Python<'_>, f: &Frame<'_>) -> Self {
        let floats = |v: Vec<f64>| PyArray1::from_vec(py, v).unbind();
        let ints = |v: Vec<i64>| PyArray1::from_vec(py, v).unbind();
        let p = f.particles;
        Self {
            x: floats(f.positions.iter().map(|q| q.x).collect()),
            y: floats(f.positions.iter().map(|q| q.y).collect()),
            vx: floats(f.forces.iter().map(|q| q.x / f.k_d).collect()),
            vy: floats(f.forces.iter().map(|q| q.y / f.k_d).collect()),
            diameter: floats(p.diameter.clone()),
            species: ints(p.species.iter().map(|s| *s as i64).collect()),
            id: ints(p.id.iter().map(|&i| i as i64).collect()),
            strain: f.strain,
            step: f.step,
            time: f.time,
            length: f.bx.length,
            shear_rate: f.shear_rate,
        }
    }
}

/// The first Python exception an observer raised in a run, kept for the
/// `RuntimeError` that `jam.run` raises from it.
pub type Raised = Arc<Mutex<Option<PyErr>>>;

/// One Python observer, shared by its columns.
struct Shared {
    obj: Py<PyAny>,
    name: String,
    /// `None`: `measure` returns a float; else the keys of its dict.
    columns: Option<Vec<String>>,
    every: Option<f64>,
    sample_every: f64,
    /// The values of the last measurement, held between measurements.
    held: Option<Vec<f64>>,
    raised: Raised,
}

impl Shared {
    /// Whether `measure` is due at `strain`: at every sample without
    /// `every`; else at the first sample at or after each multiple of
    /// `every` (and at the first sample of a session, with nothing held).
    fn due(&self, strain: f64) -> bool {
        match (self.every, &self.held) {
            (None, _) | (_, None) => true,
            (Some(every), Some(_)) => {
                let tol = 1e-9;
                let now = (strain / every + tol).floor();
                let before = ((strain - self.sample_every) / every + tol).floor();
                now > before
            }
        }
    }

    /// Call `measure(state)` and read its value(s).
    fn measure(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
        let result = Python::attach(|py| -> PyResult<Vec<f64>> {
            let state = Py::new(py, State::of(py, f))?;
            let value = self.obj.bind(py).call_method1("measure", (state,))?;
            match &self.columns {
                None => {
                    if value.is_instance_of::<PyDict>() {
                        return Err(PyTypeError::new_err(format!(
                            "observer {}: measure returned a dict; declare its keys as the attribute `columns` (a list of str)",
                            self.name
                        )));
                    }
                    value.extract::<f64>().map(|v| vec![v]).map_err(|_| {
                        PyTypeError::new_err(format!(
                            "observer {}: measure must return a float, got {}",
                            self.name,
                            type_name(&value)
                        ))
                    })
                }
                Some(columns) => {
                    let dict = value.cast::<PyDict>().map_err(|_| {
                        PyTypeError::new_err(format!(
                            "observer {}: measure must return a dict with the keys {columns:?} (its `columns`), got {}",
                            self.name,
                            type_name(&value)
                        ))
                    })?;
                    if dict.len() != columns.len() {
                        return Err(PyValueError::new_err(format!(
                            "observer {}: measure returned {} keys, its columns are {columns:?}",
                            self.name,
                            dict.len()
                        )));
                    }
                    columns
                        .iter()
                        .map(|c| {
                            let v = dict.get_item(c)?.ok_or_else(|| {
                                PyValueError::new_err(format!(
                                    "observer {}: measure returned no key {c:?} (its columns are {columns:?})",
                                    self.name
                                ))
                            })?;
                            v.extract::<f64>().map_err(|_| {
                                PyTypeError::new_err(format!(
                                    "observer {}: the value of {c:?} must be a float, got {}",
                                    self.name,
                                    type_name(&v)
                                ))
                            })
                        })
                        .collect()
                }
            }
        });
        match result {
            Ok(values) => {
                self.held = Some(values);
                Ok(())
            }
            Err(e) => {
                let message = Python::attach(|py| {
                    let ty = e
                        .get_type(py)
                        .name()
                        .map(|n| n.to_string())
                        .unwrap_or_else(|_| "Exception".into());
                    format!(
                        "the Python observer {} raised {ty}: {} at step {} (strain {})",
                        self.name,
                        e.value(py),
                        f.step,
                        f.strain
                    )
                });
                let mut slot = self.raised.lock().unwrap_or_else(PoisonError::into_inner);
                if slot.is_none() {
                    *slot = Some(e);
                }
                Err(message.into())
            }
        }
    }
}

fn type_name(v: &Bound<'_, PyAny>) -> String {
    v.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// One column of a Python observer: an [`Observable`] of the run. The
/// first column of an observer calls `measure`; the others read its values.
pub struct PyColumn {
    shared: Arc<Mutex<Shared>>,
    column: usize,
    name: String,
}

impl Observable for PyColumn {
    fn name(&self) -> &str {
        &self.name
    }

    fn measure(&mut self, f: &Frame<'_>) -> Result<f64, ObserverError> {
        let mut shared = self.shared.lock().unwrap_or_else(PoisonError::into_inner);
        if self.column == 0 && shared.due(f.strain) {
            shared.measure(f)?;
        }
        shared
            .held
            .as_ref()
            .and_then(|v| v.get(self.column).copied())
            .ok_or_else(|| format!("observer {}: no value measured", shared.name).into())
    }
}

/// The columns of the Python observers `objs`, in order (an observer whose
/// `measure` returns a float is one column `name`; one with `columns` is
/// one column `name.key` per key), sampled every `sample_every` of strain.
///
/// # Errors
/// `ValueError` or `TypeError` naming the observer: no `name` (a str), no
/// callable `measure`, `every` not a positive number at least
/// `sample_every`, `columns` not a non-empty list of distinct str, or two
/// columns of the same name.
pub fn columns(
    objs: &Bound<'_, PyAny>,
    sample_every: f64,
    raised: &Raised,
) -> PyResult<Vec<PyColumn>> {
    let mut out: Vec<PyColumn> = Vec::new();
    for (k, obj) in objs.try_iter()?.enumerate() {
        let obj = obj?;
        let name = obj
            .getattr("name")
            .ok()
            .and_then(|n| n.cast::<PyString>().ok().map(|s| s.to_string()))
            .ok_or_else(|| {
                PyTypeError::new_err(format!(
                    "observer {k} ({}) has no attribute `name` that is a str",
                    type_name(&obj)
                ))
            })?;
        if name.is_empty() || name.contains([',', '\n', '"']) {
            return Err(PyValueError::new_err(format!(
                "observer {name:?}: a name must be non-empty, without commas, quotes or newlines (it is a CSV column)"
            )));
        }
        let measure_ok = obj
            .getattr("measure")
            .map(|m| m.is_callable())
            .unwrap_or(false);
        if !measure_ok {
            return Err(PyTypeError::new_err(format!(
                "observer {name}: no method measure(state)"
            )));
        }
        let every = match obj.getattr("every") {
            Ok(e) if !e.is_none() => {
                let e: f64 = e.extract().map_err(|_| {
                    PyTypeError::new_err(format!("observer {name}: every must be a number"))
                })?;
                if !(e.is_finite() && e >= sample_every * (1.0 - 1e-9)) {
                    return Err(PyValueError::new_err(format!(
                        "observer {name}: every ({e}) must be at least sample_every ({sample_every}): observers are measured with the statics"
                    )));
                }
                Some(e)
            }
            _ => None,
        };
        let columns = match obj.getattr("columns") {
            Ok(c) if !c.is_none() => {
                let c: Vec<String> = c.extract().map_err(|_| {
                    PyTypeError::new_err(format!("observer {name}: columns must be a list of str"))
                })?;
                if c.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "observer {name}: columns is empty"
                    )));
                }
                Some(c)
            }
            _ => None,
        };
        let names: Vec<String> = match &columns {
            None => vec![name.clone()],
            Some(c) => c.iter().map(|key| format!("{name}.{key}")).collect(),
        };
        let shared = Arc::new(Mutex::new(Shared {
            obj: obj.unbind(),
            name: name.clone(),
            columns,
            every,
            sample_every,
            held: None,
            raised: Arc::clone(raised),
        }));
        for (column, n) in names.into_iter().enumerate() {
            if n.contains([',', '\n', '"']) {
                return Err(PyValueError::new_err(format!(
                    "observer {name}: the column {n:?} has a comma, quote or newline"
                )));
            }
            if out.iter().any(|c| c.name == n) {
                return Err(PyValueError::new_err(format!(
                    "two observer columns are named {n}: give each observer its own name"
                )));
            }
            out.push(PyColumn {
                shared: Arc::clone(&shared),
                column,
                name: n,
            });
        }
    }
    Ok(out)
}
