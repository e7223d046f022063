//! `jam analyze` on LAMMPS's own dumps gives LAMMPS's own numbers.
//!
//! The test makes a Python virtual environment under the target directory
//! and installs a pinned LAMMPS (and the MPICH library its binary links)
//! from PyPI into it, the first time only. LAMMPS then shears jam's model
//! (docs/interop/lammps_shear.in: harmonic one-sided contacts, overdamped,
//! the flow a remap of a tilted periodic box that flips at a tilt of L/2),
//! dumps frames three ways (`x y`, scaled `xs ys` with `radius` in another
//! column order, unwrapped `xu yu zu` without velocities), reads the first
//! dump back with `rerun` and prints, for each frame, its pair energy, the
//! pressure tensor of the pair virial and the per-atom stress summed.
//! `jam analyze --json` on each dump must give LAMMPS's `E`, `p`, `P_xx`,
//! `P_yy`, `P_xy` and `sigma` to round-off on every frame; this file also
//! checks, by its own brute force, that frames with a tilt have contacts
//! through the sheared boundary, and that `--corr --windows` run on a dump.
//!
//! Needs `python3` with `venv` (or `JAM_TEST_PYTHON`) and, the first time,
//! access to PyPI: without them the test fails, saying so.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use serde_json::Value;

/// The LAMMPS release on PyPI the test is pinned to (22 Jul 2025, update 4).
const LAMMPS: &str = "2025.7.22.4.0";
/// The MPICH wheel that provides the `libmpi.so.12` LAMMPS's binary links.
const MPICH: &str = "5.0.2";
/// Largest relative difference allowed between jam's and LAMMPS's numbers
/// (17-digit dumps: the positions are LAMMPS's bits; the sums differ in
/// their order and in `K (d - r)^2` against `(1/2)(1 - r/d)^2`).
const TOLERANCE: f64 = 1e-10;

#[path = "../../jam-core/tests/support/pyvenv.rs"]
mod pyvenv;
use pyvenv::tail;

/// A virtual environment with the pinned LAMMPS, made once under the
/// target dir; returns its directory.
fn lammps_venv() -> PathBuf {
    let start = Instant::now();
    let dir = pyvenv::venv_with(
        &format!("lammps-{LAMMPS}-venv"),
        &[&format!("lammps=={LAMMPS}"), &format!("mpich=={MPICH}")],
    );
    eprintln!(
        "LAMMPS {LAMMPS} ready in {:.1} s",
        start.elapsed().as_secs_f64()
    );
    dir
}

/// Run docs/interop/lammps_shear.in in `work`; returns LAMMPS's banner line.
fn run_lammps(venv: &Path, work: &Path) -> String {
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/interop/lammps_shear.in");
    let lib = venv.join("lib");
    let ld = match std::env::var("LD_LIBRARY_PATH") {
        Ok(old) if !old.is_empty() => format!("{}:{old}", lib.display()),
        _ => lib.display().to_string(),
    };
    let out = Command::new(venv.join("bin").join("lmp"))
        .current_dir(work)
        .env("LD_LIBRARY_PATH", ld)
        .env("OMP_NUM_THREADS", "1")
        .arg("-in")
        .arg(&input)
        .args(["-log", "none"])
        .output()
        .unwrap_or_else(|e| panic!("cannot run LAMMPS's lmp in {}: {e}", venv.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).to_string();
    assert!(
        out.status.success(),
        "LAMMPS failed on {}:\n{}\n{}",
        input.display(),
        tail(&out.stdout),
        tail(&out.stderr)
    );
    stdout
        .lines()
        .find(|l| l.starts_with("LAMMPS ("))
        .unwrap_or("LAMMPS (version not printed)")
        .to_string()
}

/// One frame of LAMMPS's reference.txt.
#[derive(Debug)]
struct Reference {
    step: u64,
    pe: f64,
    p: f64,
    pxx: f64,
    pyy: f64,
    pxy: f64,
    /// The per-atom stress summed: minus the virial, `-P_ab L^2`.
    stress_sum: [f64; 3],
    xy: f64,
    area: f64,
}

fn references(path: &Path) -> Vec<Reference> {
    let text = std::fs::read_to_string(path).unwrap();
    text.lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with("step") && !l.trim().is_empty())
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            assert_eq!(v.len(), 11, "{l}");
            Reference {
                step: v[0] as u64,
                pe: v[1],
                p: v[2],
                pxx: v[3],
                pyy: v[4],
                pxy: v[5],
                stress_sum: [v[6], v[7], v[8]],
                xy: v[9],
                area: v[10],
            }
        })
        .collect()
}

fn jam(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_jam"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "jam {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b { 0.0 } else { (a - b).abs() / b.abs() }
}

/// The atoms of each frame of `frames.dump` (columns
/// `id type x y vx vy diameter`) with its box: `(L, xy, [(x, y, d)])`.
fn dump_frames(path: &Path) -> Vec<(f64, f64, Vec<[f64; 3]>)> {
    let text = std::fs::read_to_string(path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let mut frames = Vec::new();
    let mut k = 0;
    while k < lines.len() {
        assert_eq!(lines[k], "ITEM: TIMESTEP");
        let n: usize = lines[k + 3].parse().unwrap();
        assert_eq!(lines[k + 4], "ITEM: BOX BOUNDS xy xz yz pp pp pp");
        let b = |i: usize| -> Vec<f64> {
            lines[k + 5 + i]
                .split_whitespace()
                .map(|x| x.parse().unwrap())
                .collect()
        };
        let (bx, by) = (b(0), b(1));
        let (l, xy) = (by[1] - by[0], bx[2]);
        assert_eq!(lines[k + 8], "ITEM: ATOMS id type x y vx vy diameter");
        let atoms = lines[k + 9..k + 9 + n]
            .iter()
            .map(|a| {
                let v: Vec<f64> = a.split_whitespace().map(|x| x.parse().unwrap()).collect();
                [v[2], v[3], v[6]]
            })
            .collect();
        frames.push((l, xy, atoms));
        k += 9 + n;
    }
    frames
}

/// Contacts (r < d_ij) between two atoms through an image one box up or
/// down of the tilted cell (`(xy, L)`): the pairs that only the sheared
/// boundary joins. Brute force over the nine images, independent of jam.
fn contacts_through_the_sheared_boundary(l: f64, xy: f64, atoms: &[[f64; 3]]) -> usize {
    let mut count = 0;
    for i in 0..atoms.len() {
        for j in (i + 1)..atoms.len() {
            let d = 0.5 * (atoms[i][2] + atoms[j][2]);
            for ny in [-1.0, 1.0] {
                for nx in [-1.0, 0.0, 1.0] {
                    let dx = atoms[i][0] - atoms[j][0] + nx * l + ny * xy;
                    let dy = atoms[i][1] - atoms[j][1] + ny * l;
                    if dx * dx + dy * dy < d * d {
                        count += 1;
                    }
                }
            }
        }
    }
    count
}

#[test]
fn jam_analyze_gives_lammps_pressure_tensor_and_energy_on_its_dumps() {
    let start = Instant::now();
    let venv = lammps_venv();
    let work = Path::new(env!("CARGO_TARGET_TMPDIR")).join("lammps_analyze");
    let _ = std::fs::remove_dir_all(&work);
    std::fs::create_dir_all(&work).unwrap();
    let banner = run_lammps(&venv, &work);
    let refs = references(&work.join("reference.txt"));
    assert_eq!(refs.len(), 10, "frames every 500 steps from 0 to 4500");

    // LAMMPS's conventions, checked on its own numbers: the 2D scalar
    // pressure is (P_xx + P_yy)/2, and the per-atom stress summed is
    // minus the pressure tensor times the area L^2.
    for r in &refs {
        assert!(rel(0.5 * (r.pxx + r.pyy), r.p) < 1e-15, "{r:?}");
        for (s, p) in r.stress_sum.iter().zip([r.pxx, r.pyy, r.pxy]) {
            assert!(rel(-s / r.area, p) < 1e-13, "{r:?}");
        }
    }

    // The dumped frames, by this file's own reading: the tilt goes through
    // L/2 (LAMMPS flips it to -L/2) and frames with a tilt have contacts
    // that only the sheared boundary makes.
    let frames = dump_frames(&work.join("frames.dump"));
    assert_eq!(frames.len(), refs.len());
    let mut sheared = 0;
    for ((l, xy, atoms), r) in frames.iter().zip(&refs) {
        assert_eq!(*xy, r.xy);
        assert_eq!(atoms.len(), 400);
        let offset = xy.rem_euclid(*l);
        if offset > 0.05 * l && offset < 0.95 * l {
            let across = contacts_through_the_sheared_boundary(*l, *xy, atoms);
            assert!(
                across > 0,
                "no contact through the boundary at step {}",
                r.step
            );
            sheared += 1;
        }
    }
    assert!(sheared >= 7, "only {sheared} frames with a tilt");
    assert!(
        frames.iter().any(|f| f.1 < 0.0),
        "no flipped (negative) tilt"
    );

    // jam analyze on each dump, against LAMMPS's numbers, frame by frame.
    let mut report = String::new();
    for name in ["frames.dump", "frames_scaled.dump", "frames_unwrapped.dump"] {
        let path = work.join(name);
        let rows: Value =
            serde_json::from_str(&jam(&["analyze", "--json", path.to_str().unwrap()])).unwrap();
        let rows = rows.as_array().unwrap();
        assert_eq!(rows.len(), refs.len(), "{name}");
        let mut worst = [0.0f64; 4]; // P_ab, p, E, sigma
        for (row, r) in rows.iter().zip(&refs) {
            let get = |k: &str| row[k].as_f64().unwrap_or_else(|| panic!("no {k} in {row}"));
            let n = 400.0;
            let pairs = [
                ("P_xx", get("P_xx"), r.pxx, 0),
                ("P_yy", get("P_yy"), r.pyy, 0),
                ("P_xy", get("P_xy"), r.pxy, 0),
                ("p", get("p"), r.p, 1),
                ("E", get("E") * n, r.pe, 2),
                ("sigma", get("sigma"), -r.pxy, 3),
            ];
            for (what, jam, lammps, slot) in pairs {
                let d = rel(jam, lammps);
                worst[slot] = worst[slot].max(d);
                assert!(
                    d <= TOLERANCE,
                    "{name} step {}: jam {what} = {jam:e}, LAMMPS {lammps:e} (relative {d:.2e})",
                    r.step
                );
            }
        }
        report.push_str(&format!(
            "\n  {name}: P_ab {:.2e}, p {:.2e}, E {:.2e}, sigma {:.2e}",
            worst[0], worst[1], worst[2], worst[3]
        ));
    }
    eprintln!(
        "{banner}: {} frames ({sheared} with a tilt), largest relative differences jam/LAMMPS ({:.1} s):{report}",
        refs.len(),
        start.elapsed().as_secs_f64()
    );

    // The correlations run on the dump's velocities (LAMMPS's fix brownian
    // stores the nonaffine ones) as on a jam frame; the random start (step
    // 0, near-coincident centres share a grid box) left out.
    let text = std::fs::read_to_string(work.join("frames.dump")).unwrap();
    let second = text.match_indices("ITEM: TIMESTEP").nth(1).unwrap().0;
    let sheared_dump = work.join("sheared.dump");
    std::fs::write(&sheared_dump, &text[second..]).unwrap();
    let out = work.join("corr");
    jam(&[
        "analyze",
        "--corr",
        "--windows",
        "--centres",
        "4",
        "--out",
        out.to_str().unwrap(),
        sheared_dump.to_str().unwrap(),
    ]);
    for f in ["corr.csv", "windows.csv"] {
        let text = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(text.lines().count() > 2, "{f}: {text}");
    }
}
