//! A Python virtual environment with pinned packages from PyPI, made once
//! under the target directory and kept: the tests that check jam against
//! other codes (ASE, HOOMD's gsd, LAMMPS) share this one way of making it.
//!
//! Needs `python3` with `venv` (or `JAM_TEST_PYTHON`) and, the first time,
//! access to PyPI: without them the calling test fails, saying so.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The last 15 lines of a process's output, for a failure message.
pub fn tail(bytes: &[u8]) -> String {
    let s = String::from_utf8_lossy(bytes);
    let lines: Vec<&str> = s.lines().collect();
    lines[lines.len().saturating_sub(15)..].join("\n")
}

/// The directory of a virtual environment `CARGO_TARGET_TMPDIR/name` with
/// `packages` (pip requirement strings, pinned) installed; made the first
/// time, reused after (a marker file says the install finished).
pub fn venv_with(name: &str, packages: &[&str]) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let done = dir.join("jam-installed");
    if done.exists() {
        return dir;
    }
    let base = std::env::var("JAM_TEST_PYTHON").unwrap_or_else(|_| "python3".into());
    let venv = Command::new(&base)
        .args(["-m", "venv", "--clear"])
        .arg(&dir)
        .output()
        .unwrap_or_else(|e| panic!("cannot run {base} to make a virtual environment: {e}"));
    assert!(
        venv.status.success(),
        "`{base} -m venv` failed (install python3-venv, or set JAM_TEST_PYTHON):\n{}",
        tail(&venv.stderr)
    );
    let pip = Command::new(dir.join("bin").join("python"))
        .args([
            "-m",
            "pip",
            "install",
            "--disable-pip-version-check",
            "--quiet",
            "--timeout",
            "30",
            "--retries",
            "2",
        ])
        .args(packages)
        .output()
        .unwrap_or_else(|e| panic!("cannot run pip in {}: {e}", dir.display()));
    assert!(
        pip.status.success(),
        "pip could not install {packages:?} (this test needs PyPI the first time; it does not pass without them):\n{}",
        tail(&pip.stderr)
    );
    std::fs::write(&done, packages.join("\n"))
        .unwrap_or_else(|e| panic!("{}: {e}", done.display()));
    dir
}
