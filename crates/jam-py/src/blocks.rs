//! `jam.jackknife_tables`: the pooled and leave-one-block-out correlation
//! tables of a run's jackknife blocks (`line_blocks`, `window_blocks` of its
//! `checkpoint.json`, or a `blocks.json` extracted from one), computed by
//! jam-corr's accumulators (docs/analysis.md, "Accumulators, merging,
//! jackknife"), so that a script refits or remeasures each leave-one-out
//! table without its own copy of the sums.

use std::path::PathBuf;

use jam_corr::{LineAccumulator, WindowAccumulator};
use jam_run::blocks::{BlockFilter, BlockSet};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::corr::{line_dict, windows_dict};
use crate::frames::require_numpy;

/// The blocks under `key` of the JSON document, or none when the key is
/// absent.
fn blocks_of<T: DeserializeOwned>(doc: &Value, key: &str, path: &str) -> PyResult<Vec<T>> {
    let Some(v) = doc.get(key) else {
        return Ok(Vec::new());
    };
    serde_json::from_value(v.clone())
        .map_err(|e| PyValueError::new_err(format!("{path}: {key}: {e}")))
}

/// The pooled and leave-one-block-out tables of a run's jackknife blocks.
///
/// path: a run's checkpoint.json, or a file with the same `line_blocks`
/// and/or `window_blocks` arrays (docs/extract_blocks.py's blocks.json, or
/// a blocks file of docs/pool_runs.sh), or a directory: a run's (its
/// complete blocks) or a pool's (its blocks.json, or its blocks-*.json
/// pooled in name order; docs/cluster.md, "Blocks files").
///
/// Returns a dict with `blocks` (the number of blocks), `pooled` and
/// `leave_one_out` (a list, one entry per block, the pooled table without
/// that block); each entry is a dict with `corr` (the columns of corr.csv,
/// as jam.correlations gives them) and `windows` (those of windows.csv),
/// None where the file has no such blocks. A jackknife error of any
/// quantity q computed from the tables is then
/// jam.jackknife_error([q(t) for t in leave_one_out]).
///
/// Raises OSError when the file cannot be read, ValueError when it is not
/// JSON, its blocks are malformed, it has neither kind, a directory holds
/// no complete block or blocks that do not pool, there are fewer than two
/// blocks, or a block holds no frame.
#[pyfunction]
pub fn jackknife_tables<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    require_numpy(py, "jam.jackknife_tables")?;
    let name = path.display().to_string();
    let (line, windows): (Vec<LineAccumulator>, Vec<WindowAccumulator>) = if path.is_dir() {
        // A run or pool directory: jam_run's reading (and pooling) of it.
        let set = BlockSet::load(&path, BlockFilter::Full)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        (set.line_blocks, set.window_blocks)
    } else {
        let text = std::fs::read_to_string(&path)
            .map_err(|e| PyOSError::new_err(format!("{name}: {e}")))?;
        let doc: Value = serde_json::from_str(&text)
            .map_err(|e| PyValueError::new_err(format!("{name}: not JSON: {e}")))?;
        (
            blocks_of(&doc, "line_blocks", &name)?,
            blocks_of(&doc, "window_blocks", &name)?,
        )
    };
    if line.is_empty() && windows.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{name}: no line_blocks or window_blocks"
        )));
    }
    let n = line.len().max(windows.len());
    if n < 2 || (!line.is_empty() && !windows.is_empty() && line.len() != windows.len()) {
        return Err(PyValueError::new_err(format!(
            "{name}: a jackknife needs two or more blocks of each kind, got {} line and {} window blocks",
            line.len(),
            windows.len()
        )));
    }
    let err = |e: jam_corr::CorrError| PyValueError::new_err(format!("{name}: {e}"));
    let pooled_line = pooled(&line, LineAccumulator::merge).map_err(err)?;
    let pooled_windows = pooled(&windows, WindowAccumulator::merge).map_err(err)?;
    let loo_line = if line.is_empty() {
        Vec::new()
    } else {
        LineAccumulator::leave_one_out(&line).map_err(err)?
    };
    let loo_windows = if windows.is_empty() {
        Vec::new()
    } else {
        WindowAccumulator::leave_one_out(&windows).map_err(err)?
    };
    let table = |l: Option<&LineAccumulator>, w: Option<&WindowAccumulator>| -> PyResult<_> {
        let d = PyDict::new(py);
        match l {
            Some(a) => d.set_item("corr", line_dict(py, &a.result().map_err(err)?)?)?,
            None => d.set_item("corr", py.None())?,
        }
        match w {
            Some(a) => d.set_item("windows", windows_dict(py, &a.result().map_err(err)?)?)?,
            None => d.set_item("windows", py.None())?,
        }
        Ok(d)
    };
    let out = PyDict::new(py);
    out.set_item("blocks", n)?;
    out.set_item(
        "pooled",
        table(pooled_line.as_ref(), pooled_windows.as_ref())?,
    )?;
    let list = PyList::empty(py);
    for k in 0..n {
        list.append(table(loo_line.get(k), loo_windows.get(k))?)?;
    }
    out.set_item("leave_one_out", list)?;
    Ok(out)
}

/// All blocks merged, or none without blocks.
fn pooled<T: Default>(
    blocks: &[T],
    merge: fn(&mut T, &T) -> Result<(), jam_corr::CorrError>,
) -> Result<Option<T>, jam_corr::CorrError> {
    if blocks.is_empty() {
        return Ok(None);
    }
    let mut all = T::default();
    for b in blocks {
        merge(&mut all, b)?;
    }
    Ok(Some(all))
}
