//! Import the built module in CPython and use it (tests/check_module.py):
//! a tiny run whose returned dict equals its summary.json, its checkpoint
//! read back, statics, exact exp1/exp2 curves fitted back, the refusals,
//! the GIL released while running, Ctrl-C.
//!
//! The module is the cdylib of this package, which cargo builds before any
//! integration test of it (the library is compiled once with both crate
//! types, `cdylib` and `rlib`), into the `deps` directory this test's own
//! executable lies in: `target/<profile>/deps/libjam_py.so`. It is copied
//! into a temporary directory as `jam.abi3.so`, the name CPython imports as
//! `jam`. No cargo is run from here (it would wait on the build lock).
//!
//! The interpreter is `$PYO3_PYTHON` when set (the one PyO3 built against),
//! else `python3`. A missing interpreter fails the test: it is not skipped.
//! numpy is optional here: without it check_module.py checks that the
//! array-returning functions raise `ImportError` naming numpy, and checks
//! everything else; the numpy-facing API (arrays, observers, correlations,
//! load_run, the stubs) is tested by the pytest tests, which
//! `run_pytest.sh` runs against the package `pip install` builds.

use std::env::consts::{DLL_PREFIX, DLL_SUFFIX};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

type Result<T> = std::result::Result<T, Box<dyn std::error::Error>>;

/// The cdylib cargo built beside this test's executable.
fn built_module() -> Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let deps = exe
        .parent()
        .ok_or_else(|| format!("{} has no parent directory", exe.display()))?;
    let name = format!("{DLL_PREFIX}jam_py{DLL_SUFFIX}");
    // `deps` first: it is the copy built for this test; the uplifted one in
    // the profile directory may be older.
    let candidates = [deps.join(&name), deps.join("..").join(&name)];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            format!(
                "the Python module was not built: none of {:?} exists",
                candidates
            )
            .into()
        })
}

/// The file name CPython imports as the module `jam`.
fn module_file_name() -> &'static str {
    if cfg!(windows) {
        "jam.pyd"
    } else {
        "jam.abi3.so"
    }
}

#[test]
fn the_module_imports_and_runs_in_cpython() -> Result<()> {
    let built = built_module()?;
    let dir = tempfile::tempdir()?;
    let module_dir = dir.path().join("module");
    let work = dir.path().join("work");
    std::fs::create_dir_all(&module_dir)?;
    std::fs::create_dir_all(&work)?;
    std::fs::copy(&built, module_dir.join(module_file_name()))?;
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/check_module.py");
    let python = std::env::var("PYO3_PYTHON").unwrap_or_else(|_| "python3".into());
    let started = Instant::now();
    let output = Command::new(&python)
        .arg(&script)
        .arg(&module_dir)
        .arg(&work)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .output()
        .map_err(|e| {
            format!(
                "cannot start `{python}` ({e}): the Python bindings' test needs CPython >= 3.9 \
                 on PATH as python3 (or PYO3_PYTHON)"
            )
        })?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        output.status.success(),
        "{} {} failed ({}) with {} from {}:\n{stdout}\n{stderr}",
        python,
        script.display(),
        output.status,
        module_dir.join(module_file_name()).display(),
        built.display()
    );
    assert!(
        stdout.contains("python checks passed"),
        "{stdout}\n{stderr}"
    );
    eprintln!(
        "python checks passed in {:.2} s with {}",
        started.elapsed().as_secs_f64(),
        built.display()
    );
    Ok(())
}
