//! Python bindings of jam: the module `jam` (docs/python.md).
//!
//! - `jam.run(out, observers=[...], **settings)`: a run of [`jam_run::Run`]
//!   in a directory, with observers written in Python, returning the
//!   summary as `summary.json` holds it;
//! - `jam.read_frames(path)`: the frames of an extended-XYZ file or LAMMPS
//!   dump, per-particle values as numpy arrays;
//! - `jam.statics(path)`: their statics, as `jam analyze` computes them;
//! - `jam.correlations(frames)`: `g_x`, `g_y`, `g(x)`, `C_rot`, `C_div`,
//!   as `jam analyze --corr --windows` computes them;
//! - `jam.fit(x, g, L)`: the fit protocol of a run
//!   ([`jam_fit::Protocol::PAPER`]) on a `g(x)`; `jam.power_law(x, y)`;
//!   `jam.jackknife_error(estimates)` ([`jam_fit::jackknife_error`]);
//! - `jam.load_run(dir)`, `jam.load_sweep(dir)`: a run's or sweep's files
//!   as numpy arrays (pandas optional);
//! - `jam.defaults()`: the default settings of a run.
//!
//! The Rust crate is `jam_py` (the root package already owns the crate name
//! `jam`); the Python module it defines is `jam` (`PyInit_jam`). Build it
//! with `maturin develop --release -m crates/jam-py/Cargo.toml`, or copy
//! the cdylib built by `cargo build --release -p jam-py`
//! (`target/release/libjam_py.so`) to `jam.abi3.so` on `sys.path`.
//!
//! Every error becomes a Python exception (`ValueError` for bad input,
//! `RuntimeError` for a failed run, `OSError` and its subclasses for files).

// PyO3's `#[pymodule]` and `#[pyfunction]` expand to `unsafe` FFI glue
// (the `extern "C"` module initialiser and argument trampolines); no
// `unsafe` is written by hand in this crate.
#![allow(unsafe_code)]

pub mod blocks;
pub mod convert;
pub mod corr;
pub mod fit;
pub mod frames;
pub mod load;
pub mod observe;
pub mod run;

/// Athermal shear-driven jamming of frictionless bidisperse disks in 2D
/// (jam): run a sheared simulation (with observers written in Python), read
/// frames, compute statics and correlations, fit correlation functions and
/// power laws, load run directories as numpy arrays. Units: small diameter d_s = 1, contact stiffness
/// k_e = 1, drag k_d = 1, time t0 = k_d d_s^2 / k_e. See docs/python.md.
#[pyo3::pymodule(name = "jam")]
pub mod module {
    use pyo3::prelude::*;

    #[pymodule_export]
    use crate::blocks::jackknife_tables;
    #[pymodule_export]
    use crate::corr::correlations;
    #[pymodule_export]
    use crate::fit::{fit, jackknife_error, power_law};
    #[pymodule_export]
    use crate::frames::{read_frames, statics};
    #[pymodule_export]
    use crate::load::{load_run, load_sweep};
    #[pymodule_export]
    use crate::observe::State;
    #[pymodule_export]
    use crate::run::{box_length, defaults, run, steps_for_interval, strain_per_step};

    /// Adds `__version__` (the jam workspace version).
    #[pymodule_init]
    fn init(m: &Bound<'_, PyModule>) -> PyResult<()> {
        m.add("__version__", env!("CARGO_PKG_VERSION"))
    }
}
