//! `jam.correlations`: the line correlations (`g_x`, `g_y`, `g(x)`) and
//! windows (`C_rot`, `C_div`) of stored frames or of frames built in
//! Python, with the function `jam analyze --corr --windows` uses
//! ([`jam_run::analysis::FrameCorrelations`]).

use glam::DVec2;
use jam_core::{Particles, Species, XyzFrame};
use jam_corr::{LineCorrelations, WindowCorrelations};
use jam_run::analysis::FrameCorrelations;
use numpy::PyArray1;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};

use crate::convert::{counts_array, floats};
use crate::frames::{load, require_numpy};

/// A frame from a dict with the keys of `jam.read_frames`: `L`, `x`, `y`,
/// `diameter`, `vx`, `vy` needed; `strain` (0), `shear_rate` (0: `vx`,
/// `vy` are the nonaffine velocities), `species`/`type_id` (from the
/// diameters: the smallest is small), `id` (0..n) optional.
fn frame_from_dict(k: usize, d: &Bound<'_, PyDict>) -> PyResult<XyzFrame> {
    let what = |key: &str| format!("frame {k}: {key}");
    let get = |key: &str| -> PyResult<Bound<'_, PyAny>> {
        d.get_item(key)?
            .filter(|v| !v.is_none())
            .ok_or_else(|| PyValueError::new_err(format!("frame {k} has no {key}")))
    };
    let scalar = |key: &str, default: f64| -> PyResult<f64> {
        match d.get_item(key)? {
            Some(v) if !v.is_none() => v
                .extract::<f64>()
                .map_err(|_| PyValueError::new_err(format!("{} must be a number", what(key)))),
            _ => Ok(default),
        }
    };
    let length: f64 = get("L")?
        .extract()
        .map_err(|_| PyValueError::new_err(format!("{} must be a number", what("L"))))?;
    let strain = scalar("strain", 0.0)?;
    let shear_rate = scalar("shear_rate", 0.0)?;
    let x = floats(&what("x"), &get("x")?)?;
    let y = floats(&what("y"), &get("y")?)?;
    let diameter = floats(&what("diameter"), &get("diameter")?)?;
    let vx = floats(&what("vx"), &get("vx")?)?;
    let vy = floats(&what("vy"), &get("vy")?)?;
    let n = x.len();
    for (key, len) in [
        ("y", y.len()),
        ("diameter", diameter.len()),
        ("vx", vx.len()),
        ("vy", vy.len()),
    ] {
        if len != n {
            return Err(PyValueError::new_err(format!(
                "frame {k}: {key} has {len} entries, x has {n}"
            )));
        }
    }
    let species_key = ["species", "type_id"]
        .into_iter()
        .find(|key| d.get_item(key).ok().flatten().is_some_and(|v| !v.is_none()));
    let species: Vec<Species> = match species_key {
        Some(key) => floats(&what(key), &get(key)?)?
            .into_iter()
            .map(|s| match s {
                0.0 => Ok(Species::Small),
                1.0 => Ok(Species::Big),
                other => Err(PyValueError::new_err(format!(
                    "{}: expected 0 (small) or 1 (big), found {other}",
                    what(key)
                ))),
            })
            .collect::<PyResult<_>>()?,
        None => {
            let smallest = diameter.iter().copied().fold(f64::INFINITY, f64::min);
            diameter
                .iter()
                .map(|&d| {
                    if d > smallest {
                        Species::Big
                    } else {
                        Species::Small
                    }
                })
                .collect()
        }
    };
    if species.len() != n {
        return Err(PyValueError::new_err(format!(
            "frame {k}: species has {} entries, x has {n}",
            species.len()
        )));
    }
    let id: Vec<u32> = match d.get_item("id")? {
        Some(v) if !v.is_none() => floats(&what("id"), &v)?
            .into_iter()
            .map(|i| i as u32)
            .collect(),
        _ => (0..n as u32).collect(),
    };
    let particles = Particles {
        pos: x.iter().zip(&y).map(|(&a, &b)| DVec2::new(a, b)).collect(),
        diameter,
        species,
        id,
    };
    let mut frame = XyzFrame::new(particles, length, strain);
    frame.shear_rate = shear_rate;
    frame.velocity = Some(
        vx.iter()
            .zip(&vy)
            .map(|(&a, &b)| DVec2::new(a, b))
            .collect(),
    );
    Ok(frame)
}

/// The frames `arg` names: a path (str or path-like) to read, one frame
/// dict, or a list of them.
fn frames_of(py: Python<'_>, arg: &Bound<'_, PyAny>) -> PyResult<Vec<XyzFrame>> {
    if arg.is_instance_of::<pyo3::types::PyString>() || arg.hasattr("__fspath__")? {
        let path: std::path::PathBuf = arg.extract()?;
        return py.detach(|| load(&path)).map_err(PyErr::from);
    }
    if let Ok(d) = arg.cast::<PyDict>() {
        return Ok(vec![frame_from_dict(0, d)?]);
    }
    if arg.is_instance_of::<PyList>() || arg.is_instance_of::<PyTuple>() {
        let mut out = Vec::new();
        for (k, item) in arg.try_iter()?.enumerate() {
            let item = item?;
            let d = item.cast::<PyDict>().map_err(|_| {
                PyTypeError::new_err(format!(
                    "frame {k} is not a dict (as jam.read_frames gives)"
                ))
            })?;
            out.push(frame_from_dict(k, d)?);
        }
        return Ok(out);
    }
    Err(PyTypeError::new_err(
        "expected a path, a frame dict or a list of frame dicts",
    ))
}

pub(crate) fn line_dict<'py>(
    py: Python<'py>,
    r: &LineCorrelations,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let a = |v: &[f64]| PyArray1::from_slice(py, v);
    d.set_item("x", a(&r.x))?;
    d.set_item("g_x", a(&r.g_x))?;
    d.set_item("g_y", a(&r.g_y))?;
    d.set_item("g", a(&r.g))?;
    d.set_item("c_ne_se", a(&r.c_ne_se))?;
    d.set_item("c_se_ne", a(&r.c_se_ne))?;
    d.set_item("c_xx", a(&r.c_xx))?;
    d.set_item("c_yy", a(&r.c_yy))?;
    d.set_item("pairs", counts_array(py, &r.pairs))?;
    d.set_item("n", r.n)?;
    d.set_item("h", r.h)?;
    d.set_item("frames", r.frames)?;
    d.set_item("occupied", r.occupied)?;
    d.set_item("mean_dv2", r.mean_dv2)?;
    Ok(d)
}

pub(crate) fn windows_dict<'py>(
    py: Python<'py>,
    r: &WindowCorrelations,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let a = |v: &[f64]| PyArray1::from_slice(py, v);
    d.set_item("r", a(&r.r))?;
    d.set_item("c_rot", a(&r.c_rot))?;
    d.set_item("c_div", a(&r.c_div))?;
    d.set_item("c_rot_over_c_div", a(&r.ratio()))?;
    d.set_item("windows", counts_array(py, &r.windows))?;
    d.set_item("dr", r.dr)?;
    d.set_item("frames", r.frames)?;
    d.set_item("particles", r.particles)?;
    d.set_item("mean_dv2", r.mean_dv2)?;
    Ok(d)
}

/// The line correlations and windows of the nonaffine velocities of frames,
/// pooled over the frames, computed as a run computes them (the
/// correlators of jam-corr; the function `jam analyze --corr --windows`
/// calls; docs/analysis.md).
///
/// frames: a path to an extended-XYZ file or LAMMPS dump (its frames with
/// velocities are used, dv = v - u(y) with the frame's shear rate), one
/// frame dict, or a list of them (the dicts of jam.read_frames, possibly
/// edited, or built by hand: L, x, y, diameter, vx, vy needed; strain,
/// shear_rate (0: vx, vy are nonaffine), species or type_id, id optional).
/// grid_h: largest grid box side of the line correlations, d_s (the box
/// side is L/n with n the smallest power-of-two-friendly size at most
/// grid_h); centres: window centres per side; line, windows: which to
/// compute.
///
/// Returns a dict:
///
/// - frames: frames pooled (those with velocities); L: their box side.
/// - corr (None unless line): the columns of corr.csv as numpy arrays, x
///   (k h, d_s), g_x, g_y, g (the paper's g(x) = (C_xx - C_yy)/(<|dv|^2>/2)),
///   c_ne_se, c_se_ne, c_xx, c_yy, pairs (int64; NaN where 0), and n (grid
///   boxes per side), h, frames, occupied, mean_dv2.
/// - windows (None unless windows): the columns of windows.csv, r (annulus
///   midpoints, d_s), c_rot, c_div, c_rot_over_c_div, windows (int64), and
///   dr, frames, particles, mean_dv2.
///
/// Raises as jam.read_frames for a path; ValueError when no frame has
/// velocities, for frames of different box sides, a malformed frame dict,
/// or two disk centres in one grid box (use a smaller grid_h).
#[pyfunction]
#[pyo3(signature = (frames, *, grid_h = 0.5, centres = 16, line = true, windows = true))]
pub fn correlations<'py>(
    py: Python<'py>,
    frames: &Bound<'py, PyAny>,
    grid_h: f64,
    centres: usize,
    line: bool,
    windows: bool,
) -> PyResult<Bound<'py, PyDict>> {
    require_numpy(py, "jam.correlations")?;
    if !(grid_h.is_finite() && grid_h > 0.0) {
        return Err(PyValueError::new_err(format!(
            "grid_h must be a positive number, got {grid_h}"
        )));
    }
    if !line && !windows {
        return Err(PyValueError::new_err(
            "nothing to compute: line and windows are both False",
        ));
    }
    let frames = frames_of(py, frames)?;
    let result = py.detach(|| -> Result<_, String> {
        let mut pooled = FrameCorrelations::new(grid_h, centres, line, windows)?;
        let mut length = None;
        for (k, f) in frames.iter().enumerate() {
            if pooled.add(f).map_err(|e| format!("frame {k}: {e}"))? {
                length.get_or_insert(f.length);
            }
        }
        let Some(length) = length else {
            return Err(
                "no frame has velocities (a velo column, or vx vy in a LAMMPS dump)".into(),
            );
        };
        let l = if line { Some(pooled.line()?) } else { None };
        let w = if windows {
            Some(pooled.windows()?)
        } else {
            None
        };
        Ok((pooled.frames(), length, l, w))
    });
    let (count, length, l, w) = result.map_err(PyValueError::new_err)?;
    let d = PyDict::new(py);
    d.set_item("frames", count)?;
    d.set_item("L", length)?;
    match &l {
        Some(r) => d.set_item("corr", line_dict(py, r)?)?,
        None => d.set_item("corr", py.None())?,
    }
    match &w {
        Some(r) => d.set_item("windows", windows_dict(py, r)?)?,
        None => d.set_item("windows", py.None())?,
    }
    Ok(d)
}
