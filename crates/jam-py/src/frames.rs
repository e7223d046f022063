//! `jam.read_frames` and `jam.statics`: extended-XYZ frames and their
//! statics, read and computed with the GIL released.

use std::fs::File;
use std::io::{self, BufReader};
use std::path::{Path, PathBuf};

use jam_core::{XyzError, XyzFrame, read_frames as read_xyz};
use jam_observables::Statics;
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Why a file's frames could not be read or analysed (kept apart from
/// Python errors so that the work runs without the GIL).
#[derive(Debug)]
pub enum FramesError {
    /// The file could not be opened.
    Open(PathBuf, io::Error),
    /// It could not be read or parsed.
    Read(PathBuf, XyzError),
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
            FramesError::Read(path, XyzError::Io(e)) => {
                PyOSError::new_err(format!("cannot read {}: {e}", path.display()))
            }
            FramesError::Read(path, e) => PyValueError::new_err(format!("{}: {e}", path.display())),
            FramesError::Statics(path, k, e) => {
                PyValueError::new_err(format!("{} frame {k}: {e}", path.display()))
            }
        }
    }
}

/// Every frame of the extended-XYZ file at `path`.
///
/// # Errors
/// [`FramesError::Open`] or [`FramesError::Read`].
pub fn load(path: &Path) -> Result<Vec<XyzFrame>, FramesError> {
    let file = File::open(path).map_err(|e| FramesError::Open(path.to_owned(), e))?;
    read_xyz(BufReader::new(file)).map_err(|e| FramesError::Read(path.to_owned(), e))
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

/// One frame as a dict of Python objects.
fn frame_dict<'py>(py: Python<'py>, f: &XyzFrame) -> PyResult<Bound<'py, PyDict>> {
    let p = &f.particles;
    let d = PyDict::new(py);
    d.set_item("n", p.len())?;
    d.set_item("L", f.length)?;
    d.set_item("strain", f.strain)?;
    d.set_item("lees_edwards_offset", f.lees_edwards_offset)?;
    d.set_item("shear_rate", f.shear_rate)?;
    d.set_item("time", f.time)?;
    d.set_item("step", f.step)?;
    d.set_item("phi", f.phi)?;
    d.set_item("id", PyList::new(py, p.id.iter().copied())?)?;
    d.set_item("x", PyList::new(py, p.pos.iter().map(|q| q.x))?)?;
    d.set_item("y", PyList::new(py, p.pos.iter().map(|q| q.y))?)?;
    d.set_item("diameter", PyList::new(py, p.diameter.iter().copied())?)?;
    d.set_item(
        "species",
        PyList::new(py, p.species.iter().map(|s| *s as u8))?,
    )?;
    match &f.velocity {
        Some(v) => {
            d.set_item("vx", PyList::new(py, v.iter().map(|q| q.x))?)?;
            d.set_item("vy", PyList::new(py, v.iter().map(|q| q.y))?)?;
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
/// extended-XYZ writers, docs/model.md, "Extended XYZ") and return a list
/// with one dict per frame:
///
/// - n: number of disks.
/// - L: box side, in small diameters d_s.
/// - strain: the Lees–Edwards strain gamma (the authoritative one).
/// - lees_edwards_offset: delta = L (gamma - floor(gamma)), in [0, L).
/// - shear_rate: the rate the frame was sheared at, 1/t0 (0 when unknown).
/// - time: t, in t0 = k_d d_s^2 / k_e.
/// - step: integer step count.
/// - phi: packing fraction.
/// - id: stable particle ids (int).
/// - x, y: positions in d_s, wrapped into [0, L) as written.
/// - diameter: diameters in d_s (1 for small disks, `ratio` for big ones).
/// - species: 0 small, 1 big.
/// - vx, vy: full velocities v = u(y) + dv in d_s/t0, with the affine flow
///   u(y) = shear_rate (y - L/2) along x included; None when the file has
///   no velocity column.
///
/// Per-particle entries are plain lists (numpy.asarray makes arrays of
/// them). An empty file gives an empty list.
///
/// Raises FileNotFoundError / PermissionError / OSError when the file cannot
/// be read, ValueError naming the line and what was expected there when it
/// is not extended XYZ jam can hold.
#[pyfunction]
pub fn read_frames(py: Python<'_>, path: PathBuf) -> PyResult<Bound<'_, PyList>> {
    let frames = py.detach(|| load(&path))?;
    let list = PyList::empty(py);
    for f in &frames {
        list.append(frame_dict(py, f)?)?;
    }
    Ok(list)
}

/// The statics of every frame of an extended-XYZ file, as `jam analyze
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
