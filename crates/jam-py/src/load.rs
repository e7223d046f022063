//! `jam.load_run` and `jam.load_sweep`: a run or sweep directory as numpy
//! arrays (or pandas frames) and dicts. The JSON files are read with
//! [`jam_run::files::read_json`] (what `jam sweep` and `jam merge` read
//! them with); jam-run has no reader of its CSV tables (it keeps their
//! contents in checkpoints), so they are parsed here, line-numbered.

use std::path::{Path, PathBuf};

use numpy::PyArray1;
use pyo3::exceptions::{PyFileNotFoundError, PyImportError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde_json::Value;

use crate::convert::json_to_py;
use crate::frames::require_numpy;

/// Columns of jam's tables that hold integers (int64 arrays).
const INTEGER_COLUMNS: [&str; 4] = ["step", "rattlers", "pairs", "windows"];

/// One column of a table.
#[derive(Debug, PartialEq)]
pub enum Column {
    /// Numbers (an empty cell is NaN).
    Float(Vec<f64>),
    /// Integers.
    Int(Vec<i64>),
    /// Anything else (`sweep.csv`'s `model`).
    Text(Vec<String>),
}

/// A CSV table as jam writes them: a header, then rows of as many cells
/// (no quoting), blank lines skipped; columns in header order.
///
/// # Errors
/// One line naming the 1-based line: an empty text, a row of another
/// length, a cell of an integer column that is no integer.
pub fn parse_csv(text: &str) -> Result<Vec<(String, Column)>, String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines.next().ok_or("the file is empty (no header)")?;
    let names: Vec<String> = header.split(',').map(|h| h.trim().to_owned()).collect();
    let mut cells: Vec<Vec<&str>> = vec![Vec::new(); names.len()];
    for (k, line) in lines {
        let row: Vec<&str> = line.split(',').map(str::trim).collect();
        if row.len() != names.len() {
            return Err(format!(
                "line {}: expected {} cells (the header's), found {}",
                k + 1,
                names.len(),
                row.len()
            ));
        }
        for (c, cell) in row.into_iter().enumerate() {
            cells[c].push(cell);
        }
    }
    let mut out = Vec::with_capacity(names.len());
    for (name, column) in names.into_iter().zip(cells) {
        let parsed = if INTEGER_COLUMNS.contains(&name.as_str()) {
            let mut v = Vec::with_capacity(column.len());
            for (row, cell) in column.iter().enumerate() {
                v.push(cell.parse::<i64>().map_err(|_| {
                    format!(
                        "line {}: expected an integer in column {name}, found {cell:?}",
                        row + 2
                    )
                })?);
            }
            Column::Int(v)
        } else {
            let numbers: Option<Vec<f64>> = column
                .iter()
                .map(|c| {
                    if c.is_empty() {
                        Some(f64::NAN)
                    } else {
                        c.parse::<f64>().ok()
                    }
                })
                .collect();
            match numbers {
                Some(v) => Column::Float(v),
                None => Column::Text(column.iter().map(|c| (*c).to_owned()).collect()),
            }
        };
        out.push((name, parsed));
    }
    Ok(out)
}

/// A table as a dict of numpy arrays (text columns as lists of str), or a
/// `pandas.DataFrame` of them.
fn table<'py>(py: Python<'py>, path: &Path, as_pandas: bool) -> PyResult<Bound<'py, PyAny>> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| PyValueError::new_err(format!("cannot read {}: {e}", path.display())))?;
    let columns =
        parse_csv(&text).map_err(|e| PyValueError::new_err(format!("{}: {e}", path.display())))?;
    let d = PyDict::new(py);
    for (name, column) in columns {
        match column {
            Column::Float(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Int(v) => d.set_item(name, PyArray1::from_vec(py, v))?,
            Column::Text(v) => d.set_item(name, PyList::new(py, v)?)?,
        }
    }
    if as_pandas {
        Ok(pandas(py)?.call_method1("DataFrame", (d,))?)
    } else {
        Ok(d.into_any())
    }
}

/// numpy importable (else an ImportError naming `what`), and pandas too
/// with `as_pandas`.
fn require_modules(py: Python<'_>, what: &str, as_pandas: bool) -> PyResult<()> {
    require_numpy(py, what)?;
    if as_pandas {
        pandas(py)?;
    }
    Ok(())
}

fn pandas(py: Python<'_>) -> PyResult<Bound<'_, PyModule>> {
    py.import("pandas").map_err(|e| {
        PyImportError::new_err(format!(
            "as_pandas=True needs pandas, which cannot be imported ({e}): pip install pandas"
        ))
    })
}

/// A JSON file as Python objects, `None` when absent.
fn json_file<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyAny>> {
    if !path.exists() {
        return Ok(py.None().into_bound(py));
    }
    let value: Value = jam_run::files::read_json(path).map_err(PyValueError::new_err)?;
    json_to_py(py, &value)
}

/// The run directory `dir` as a dict (see [`load_run`]).
fn run_dict<'py>(py: Python<'py>, dir: &Path, as_pandas: bool) -> PyResult<Bound<'py, PyDict>> {
    if !dir.is_dir() {
        return Err(PyFileNotFoundError::new_err(format!(
            "{} is not a directory",
            dir.display()
        )));
    }
    if !dir.join("run.json").exists() && !dir.join("summary.json").exists() {
        return Err(PyValueError::new_err(format!(
            "{} holds no run (no run.json or summary.json)",
            dir.display()
        )));
    }
    let d = PyDict::new(py);
    d.set_item("dir", dir.display().to_string())?;
    for (key, file) in [
        ("run", "run.json"),
        ("summary", "summary.json"),
        ("fit", "fit.json"),
    ] {
        d.set_item(key, json_file(py, &dir.join(file))?)?;
    }
    for (key, file) in [
        ("timeseries", "timeseries.csv"),
        ("corr", "corr.csv"),
        ("windows", "windows.csv"),
        ("observables", "observables.csv"),
    ] {
        let path = dir.join(file);
        if path.exists() {
            d.set_item(key, table(py, &path, as_pandas)?)?;
        } else {
            d.set_item(key, py.None())?;
        }
    }
    Ok(d)
}

/// Load a run directory (written by jam.run or `jam run`) as arrays:
///
/// - dir: the directory (str).
/// - run: run.json (the settings, config, L); summary: summary.json (as
///   jam.run returns it); fit: fit.json (the whole fit protocol). None
///   when the file is absent (an unfinished run has no summary.json).
/// - timeseries: timeseries.csv's columns (step, strain, time, E, p, P_xx,
///   P_yy, P_xy, sigma, z, z_nr, rattlers), one entry per sample.
/// - corr: corr.csv's columns (x, g_x, g_y, g, c_ne_se, c_se_ne, pairs).
/// - windows: windows.csv's columns (r, c_rot, c_div, c_rot_over_c_div,
///   windows).
/// - observables: observables.csv's columns (step, strain, then one per
///   observable), None when the run had none.
///
/// Each table is a dict of numpy arrays (float64; step, rattlers, pairs
/// and windows int64; NaN where a cell is NaN or empty), or with
/// as_pandas=True a pandas.DataFrame (pandas must be installed).
///
/// Raises FileNotFoundError when dir is not a directory, ValueError when it
/// holds no run or a file is malformed (naming the file and line).
#[pyfunction]
#[pyo3(signature = (dir, *, as_pandas = false))]
pub fn load_run(py: Python<'_>, dir: PathBuf, as_pandas: bool) -> PyResult<Bound<'_, PyDict>> {
    require_modules(py, "jam.load_run", as_pandas)?;
    run_dict(py, &dir, as_pandas)
}

/// Load a sweep directory (written by `jam sweep`) as arrays:
///
/// - dir: the directory; sweep: sweep.json (its runs' summaries and the
///   power-law fits, `power_laws`).
/// - table: sweep.csv's columns (phi, rate, model (list of str), E, E_err,
///   p, p_err, sigma, sigma_err, p_over_rate, p_over_rate_err, xi, xi_err,
///   xi_sys, ell, ell_err, ell_sys, B_over_A, B_over_A_err, B_over_A_sys;
///   NaN where a run has no value), as load_run's tables.
/// - runs: one dict per run of sweep.json, in its order: phi, rate, and
///   what load_run gives for its directory (phi-PHI/rate-RATE).
///
/// Raises FileNotFoundError without sweep.json, ValueError for a malformed
/// file or a run directory that holds no run.
#[pyfunction]
#[pyo3(signature = (dir, *, as_pandas = false))]
pub fn load_sweep(py: Python<'_>, dir: PathBuf, as_pandas: bool) -> PyResult<Bound<'_, PyDict>> {
    require_modules(py, "jam.load_sweep", as_pandas)?;
    let json_path = dir.join("sweep.json");
    if !json_path.exists() {
        return Err(PyFileNotFoundError::new_err(format!(
            "{} holds no sweep (no sweep.json)",
            dir.display()
        )));
    }
    let sweep: Value = jam_run::files::read_json(&json_path).map_err(PyValueError::new_err)?;
    let d = PyDict::new(py);
    d.set_item("dir", dir.display().to_string())?;
    d.set_item("sweep", json_to_py(py, &sweep)?)?;
    let csv = dir.join("sweep.csv");
    if csv.exists() {
        d.set_item("table", table(py, &csv, as_pandas)?)?;
    } else {
        d.set_item("table", py.None())?;
    }
    let runs = PyList::empty(py);
    for (k, r) in sweep["runs"].as_array().into_iter().flatten().enumerate() {
        let (Some(phi), Some(rate)) = (r["phi"].as_f64(), r["rate"].as_f64()) else {
            return Err(PyValueError::new_err(format!(
                "{}: run {k} has no phi and rate",
                json_path.display()
            )));
        };
        let run_dir = jam_run::sweep::run_dir(&dir, phi, rate);
        let one = run_dict(py, &run_dir, as_pandas)?;
        one.set_item("phi", phi)?;
        one.set_item("rate", rate)?;
        runs.append(one)?;
    }
    d.set_item("runs", runs)?;
    Ok(d)
}
