//! `jam.read_frames` and `jam.statics`: stored frames (extended XYZ or
//! LAMMPS dumps) and their statics, read and computed with the GIL released;
//! per-particle values as numpy arrays.

use std::fs::File;
use std::io::{self, BufReader};
use std::path::{Path, PathBuf};

use jam_core::XyzFrame;
use jam_observables::Statics;
use jam_run::analysis::{StoredFramesError, read_stored_frames};
use numpy::PyArray1;
use pyo3::exceptions::{
    PyFileNotFoundError, PyImportError, PyOSError, PyPermissionError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Why a file's frames could not be read or analysed (kept apart from
/// Python errors so that the work runs without the GIL).
#[derive(Debug)]
pub enum FramesError {
    /// The file could not be opened.
    Open(PathBuf, io::Error),
    /// It could not be read or parsed.
    Read(PathBuf, StoredFramesError),
    /// Frame `.1` has no statics (a packing jam's model cannot hold).
    Statics(PathBuf, usize, String),
}

impl From<FramesError> for PyErr {
    fn from(e: FramesError) -> Self {
        match e {
            FramesError::Open(path, e) => {
                let message = format!("cannot open {}: {e}", path.display());
                match e.kind() {
                    io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
                    io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
                    _ => PyOSError::new_err(message),
                }
            }
            FramesError::Read(path, StoredFramesError::Io(e)) => {
                PyOSError::new_err(format!("cannot read {}: {e}", path.display()))
            }
            FramesError::Read(path, StoredFramesError::Xyz(jam_core::XyzError::Io(e))) => {
                PyOSError::new_err(format!("cannot read {}: {e}", path.display()))
            }
            FramesError::Read(path, e @ StoredFramesError::Dump(_)) => {
                PyValueError::new_err(format!("{} (LAMMPS dump): {e}", path.display()))
            }
            FramesError::Read(path, e) => PyValueError::new_err(format!("{}: {e}", path.display())),
            FramesError::Statics(path, k, e) => {
                PyValueError::new_err(format!("{} frame {k}: {e}", path.display()))
            }
        }
    }
}

/// Every frame of the file at `path`: extended XYZ, or a LAMMPS dump
/// ([`read_stored_frames`], as `jam analyze` reads files).
///
/// # Errors
/// [`FramesError::Open`] or [`FramesError::Read`].
pub fn load(path: &Path) -> Result<Vec<XyzFrame>, FramesError> {
    let file = File::open(path).map_err(|e| FramesError::Open(path.to_owned(), e))?;
    read_stored_frames(BufReader::new(file)).map_err(|e| FramesError::Read(path.to_owned(), e))
}

/// `ImportError` unless numpy can be imported (rust-numpy would panic on
/// its first array otherwise); `what` names the function.
///
/// # Errors
/// When `import numpy` fails.
pub fn require_numpy(py: Python<'_>, what: &str) -> PyResult<()> {
    py.import("numpy").map(|_| ()).map_err(|e| {
        PyImportError::new_err(format!(
            "{what} returns numpy arrays, and numpy cannot be imported ({e}): pip install numpy"
        ))
    })
}

/// The statics of one frame, as `jam analyze` computes them: the harmonic
/// law (`k_e = 1`) through the cell grid, refused (as `jam run` refuses it)
/// when the box is below two largest diameters.
///
/// # Errors
/// One line naming what is wrong with the frame.
pub fn statics_of(frame: &XyzFrame) -> Result<Statics, String> {
    jam_run::analysis::frame_statics(frame).map(|(s, _)| s)
}

/// One frame as a dict: scalars as Python numbers, per-particle values as
/// numpy arrays (`float64`; `id`, `species`, `type_id` as `int64`).
fn frame_dict<'py>(py: Python<'py>, f: &XyzFrame) -> PyResult<Bound<'py, PyDict>> {
    let p = &f.particles;
    let floats = |v: Vec<f64>| PyArray1::from_vec(py, v);
    let ints = |v: Vec<i64>| PyArray1::from_vec(py, v);
    let d = PyDict::new(py);
    d.set_item("n", p.len())?;
    d.set_item("L", f.length)?;
    d.set_item("strain", f.strain)?;
    d.set_item("lees_edwards_offset", f.lees_edwards_offset)?;
    d.set_item("shear_rate", f.shear_rate)?;
    d.set_item("time", f.time)?;
    d.set_item("step", f.step)?;
    d.set_item("phi", f.phi)?;
    d.set_item("id", ints(p.id.iter().map(|&i| i as i64).collect()))?;
    d.set_item("x", floats(p.pos.iter().map(|q| q.x).collect()))?;
    d.set_item("y", floats(p.pos.iter().map(|q| q.y).collect()))?;
    d.set_item("diameter", floats(p.diameter.clone()))?;
    let species: Vec<i64> = p.species.iter().map(|s| *s as i64).collect();
    d.set_item("species", ints(species.clone()))?;
    d.set_item("type_id", ints(species))?;
    match &f.velocity {
        Some(v) => {
            d.set_item("vx", floats(v.iter().map(|q| q.x).collect()))?;
            d.set_item("vy", floats(v.iter().map(|q| q.y).collect()))?;
        }
        None => {
            d.set_item("vx", py.None())?;
            d.set_item("vy", py.None())?;
        }
    }
    Ok(d)
}

/// Read every frame of an extended-XYZ file (as jam writes them:
/// `frames.xyz`, `checkpoint.xyz`; also files from ASE, OVITO or LAMMPS's
/// extended-XYZ writers, docs/model.md, "Extended XYZ") or of a LAMMPS
/// dump (told apart by content, as `jam analyze` does;
/// docs/interop/lammps_analyze.md) and return a list with one dict per
/// frame:
///
/// - n: number of disks.
/// - L: box side, in small diameters d_s.
/// - strain: the Lees–Edwards strain gamma (the authoritative one).
/// - lees_edwards_offset: delta = L (gamma - floor(gamma)), in [0, L).
/// - shear_rate: the rate the frame was sheared at, 1/t0 (0 when unknown).
/// - time: t, in t0 = k_d d_s^2 / k_e.
/// - step: integer step count.
/// - phi: packing fraction.
/// - id: stable particle ids (int64 array).
/// - x, y: positions in d_s, wrapped into [0, L) as written (float64 arrays).
/// - diameter: diameters in d_s (1 for small disks, `ratio` for big ones).
/// - species, type_id: 0 small, 1 big (int64 arrays; the same values).
/// - vx, vy: full velocities v = u(y) + dv in d_s/t0, with the affine flow
///   u(y) = shear_rate (y - L/2) along x included; None when the file has
///   no velocity column.
///
/// Per-particle entries are numpy arrays (numpy must be installed). An
/// empty file gives an empty list.
///
/// Raises FileNotFoundError / PermissionError / OSError when the file cannot
/// be read, ValueError naming the line and what was expected there when it
/// is not extended XYZ jam can hold.
#[pyfunction]
pub fn read_frames(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyList>> {
    require_numpy(py, "jam.read_frames")?;
    let frames = py.detach(|| load(&path))?;
    let list = PyList::empty(py);
    for f in &frames {
        list.append(frame_dict(py, f)?)?;
    }
    Ok(list)
}

/// The statics of every frame of an extended-XYZ file or LAMMPS dump, as `jam analyze
/// FILE --json` computes them (the harmonic contact law of the model with
/// k_e = 1, whatever wrote the file), one dict per frame:
///
/// - frame: index in the file (0-based); strain, step, L as the frame has
///   them.
/// - E: elastic energy per particle, U/N, in k_e.
/// - p: pressure (P_xx + P_yy)/2, in k_e/d_s^2 (elastic part only).
/// - P_xx, P_yy, P_xy: pressure tensor components
///   P_ab = (1/L^2) sum_{i<j} (r_ij)_a (F_ij)_b, k_e/d_s^2.
/// - pressure_tensor: the tensor as a nested list, `[[P_xx, P_xy], [P_yx, P_yy]]`.
/// - sigma: shear stress -P_xy (positive in steady shear at rate > 0).
/// - z: contact number 2 N_c / N.
/// - z_nr: contact number without rattlers, 2 N_c' / N' (0 when none remain).
/// - rattlers: N - N', the disks removed (repeatedly) for having fewer than
///   3 contacts.
/// - contacts: N_c.
///
/// Raises as `read_frames`, and ValueError naming the frame when a frame
/// cannot be analysed (a box below two largest diameters, bad diameters).
#[pyfunction]
pub fn statics(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyList>> {
    let rows = py.detach(|| -> Result<Vec<(f64, u64, f64, Statics)>, FramesError> {
        load(&path)?
            .iter()
            .enumerate()
            .map(|(k, f)| {
                statics_of(f)
                    .map(|s| (f.strain, f.step, f.length, s))
                    .map_err(|e| FramesError::Statics(path.clone(), k, e))
            })
            .collect()
    })?;
    let list = PyList::empty(py);
    for (k, (strain, step, length, s)) in rows.iter().enumerate() {
        let t = s.pressure_tensor;
        let d = PyDict::new(py);
        d.set_item("frame", k)?;
        d.set_item("strain", strain)?;
        d.set_item("step", step)?;
        d.set_item("L", length)?;
        d.set_item("E", s.energy)?;
        d.set_item("p", s.pressure)?;
        d.set_item("P_xx", t[0][0])?;
        d.set_item("P_yy", t[1][1])?;
        d.set_item("P_xy", t[0][1])?;
        d.set_item(
            "pressure_tensor",
            PyList::new(
                py,
                [
                    PyList::new(py, [t[0][0], t[0][1]])?,
                    PyList::new(py, [t[1][0], t[1][1]])?,
                ],
            )?,
        )?;
        d.set_item("sigma", s.shear_stress)?;
        d.set_item("z", s.z)?;
        d.set_item("z_nr", s.z_nr)?;
        d.set_item("rattlers", s.rattlers)?;
        d.set_item("contacts", s.contacts)?;
        list.append(d)?;
    }
    Ok(list)
}
