//! Between Python objects and JSON values: the summary and the fit go to
//! Python through their serde form, so that `jam.run(...)` returns exactly
//! what `summary.json` holds, and run settings come from Python through JSON
//! into [`jam_run::RunConfig`]'s serde form.

use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString};
use serde_json::{Map, Number, Value};

/// A JSON value as the Python object `json.loads` would give: `null` is
/// `None`, integers `int`, other numbers `float`, objects `dict`, arrays
/// `list`.
///
/// # Errors
/// When Python cannot allocate the objects.
pub fn json_to_py<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => number_to_py(py, n)?,
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(json_to_py(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, json_to_py(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// A JSON number as `int` when it is an integer, else `float` (as
/// `json.loads` reads the text serde_json writes: `1.0` stays a float).
fn number_to_py<'py>(py: Python<'py>, n: &Number) -> PyResult<Bound<'py, PyAny>> {
    if let Some(u) = n.as_u64() {
        return Ok(u.into_pyobject(py)?.into_any());
    }
    if let Some(i) = n.as_i64() {
        return Ok(i.into_pyobject(py)?.into_any());
    }
    match n.as_f64() {
        Some(f) => Ok(PyFloat::new(py, f).into_any()),
        None => Err(PyValueError::new_err(format!(
            "the number {n} has no Python form"
        ))),
    }
}

/// A Python setting as JSON: `None`, `bool`, `int`, `float` (finite),
/// `str` and path-like objects (`pathlib.Path`, as their string); `what`
/// names the setting in the error.
///
/// # Errors
/// `ValueError` naming the setting for any other type, a non-finite float
/// or an integer beyond 64 bits.
pub fn py_to_json(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Value> {
    if obj.is_none() {
        return Ok(Value::Null);
    }
    // `bool` is a subclass of `int` in Python: test it first.
    if obj.is_instance_of::<PyBool>() {
        return Ok(Value::Bool(obj.extract::<bool>()?));
    }
    if obj.is_instance_of::<PyInt>() {
        if let Ok(u) = obj.extract::<u64>() {
            return Ok(Value::from(u));
        }
        if let Ok(i) = obj.extract::<i64>() {
            return Ok(Value::from(i));
        }
        return Err(PyValueError::new_err(format!(
            "{what}: the integer {obj} does not fit in 64 bits"
        )));
    }
    if obj.is_instance_of::<PyFloat>() {
        let f = obj.extract::<f64>()?;
        return Number::from_f64(f).map(Value::Number).ok_or_else(|| {
            PyValueError::new_err(format!("{what} must be a finite number, got {f}"))
        });
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_cow()?.into_owned()));
    }
    // numpy integers and other objects with `__index__`.
    if obj.hasattr("__index__")?
        && let Ok(i) = obj.extract::<i64>()
    {
        return Ok(Value::from(i));
    }
    if obj.hasattr("__fspath__")? {
        let path: std::path::PathBuf = obj.extract()?;
        return Ok(Value::String(path.display().to_string()));
    }
    let ty = obj.get_type().name()?;
    Err(PyValueError::new_err(format!(
        "{what}: expected a number, a string, a path or None, got a {ty}"
    )))
}

/// A JSON object (the serde form of a struct) as a mutable map, or a
/// `ValueError` when it is none.
///
/// # Errors
/// When `value` is not an object.
pub fn object(value: Value, what: &str) -> PyResult<Map<String, Value>> {
    match value {
        Value::Object(map) => Ok(map),
        other => Err(PyValueError::new_err(format!(
            "{what} is not a JSON object: {other}"
        ))),
    }
}

/// A one-dimensional sequence of numbers as `f64`s: a list or tuple of
/// numbers (no numpy needed), or anything numpy turns into a 1-D `float64`
/// array (arrays of any real dtype included); `what` names it in errors.
///
/// # Errors
/// `ValueError` naming `what` when it is neither.
pub fn floats(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    use numpy::{AllowTypeChange, PyArrayLike1};
    use pyo3::types::PyTuple;
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<PyTuple>() {
        return obj
            .extract::<Vec<f64>>()
            .map_err(|_| PyValueError::new_err(format!("{what} must be a sequence of numbers")));
    }
    if obj.py().import("numpy").is_err() {
        return Err(PyValueError::new_err(format!(
            "{what} must be a list of numbers (numpy, for arrays, cannot be imported)"
        )));
    }
    let array: PyArrayLike1<'_, f64, AllowTypeChange> = obj.extract().map_err(|e| {
        PyValueError::new_err(format!(
            "{what} must be a one-dimensional array or sequence of numbers ({e})"
        ))
    })?;
    Ok(array.as_array().to_vec())
}

/// Counts as a numpy int64 array (numpy has no unsigned default integer;
/// a count beyond `i64::MAX` cannot occur).
pub fn counts_array<'py>(py: Python<'py>, counts: &[u64]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, counts.iter().map(|&c| c as i64).collect())
}
