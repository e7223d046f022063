//! ASE reads jam's extended XYZ as jam means it, and counts the same contacts.
//!
//! The test makes a Python virtual environment under the target directory,
//! installs a pinned ASE into it with pip (the first time only: the
//! environment is kept), writes a sheared bidisperse packing at phi = 0.85
//! whose Lees–Edwards offset is not 0, and runs docs/interop/ase_contacts.py
//! on it. The script reads the frame with `ase.io.read`, checks the tilted
//! cell, the element-less atoms and the velocities, and counts contacts with
//! ASE's own neighbour lists; this test compares each of its lines with
//! jam's numbers for the same frame, the contact count exactly.
//!
//! Needs `python3` with `venv` (or `JAM_TEST_PYTHON`) and, the first time,
//! access to PyPI: without them the test fails, saying so.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec2;
use jam_core::{
    Bidisperse, BruteForce, ForceField, Harmonic, LeesEdwardsBox, Request, XyzFrame, read_frames,
    write_frame,
};

/// The ASE release the test is pinned to.
const ASE: &str = "3.30.0";

#[path = "support/pyvenv.rs"]
mod pyvenv;
use pyvenv::tail;

/// A virtual environment with `ase==ASE`, made once under the target dir.
fn ase_python() -> PathBuf {
    pyvenv::venv_with(&format!("ase-{ASE}-venv"), &[&format!("ase=={ASE}")])
        .join("bin")
        .join("python")
}

/// A random bidisperse packing at phi = 0.85, sheared affinely to strain
/// 1.8 (offset 0.8 L, written as the tilt -0.2 L), with the affine flow plus
/// a small random part as velocities.
fn sheared_frame() -> XyzFrame {
    let (mut p, bx) = Bidisperse::new(400, 0.85).seed(20).build().unwrap();
    let (strain, rate) = (1.8, 1e-3);
    for q in &mut p.pos {
        q.x += strain * q.y;
    }
    let velocity = p
        .pos
        .iter()
        .enumerate()
        .map(|(k, q)| {
            DVec2::new(
                rate * (q.y - 0.5 * bx.length),
                1e-5 * ((k % 7) as f64 - 3.0),
            )
        })
        .collect();
    let mut f = XyzFrame::new(p, bx.length, strain);
    f.shear_rate = rate;
    f.velocity = Some(velocity);
    f
}

/// jam's contacts (pairs with r < d_ij through the Lees–Edwards minimum
/// image at `strain`) as sorted id pairs, and the smallest |r - d_ij| over
/// all pairs.
fn jam_contacts(f: &XyzFrame, strain: f64) -> (Vec<(u32, u32)>, f64) {
    let p = &f.particles;
    let bx = LeesEdwardsBox::new(f.length, strain);
    let mut forces = vec![DVec2::ZERO; p.len()];
    let request = Request {
        contacts: true,
        contact_list: true,
        ..Request::FORCES
    };
    let sums = BruteForce::new(Harmonic::default())
        .compute(p, &p.pos, &bx, request, &mut forces)
        .unwrap();
    let mut pairs: Vec<(u32, u32)> = sums
        .contact_list
        .iter()
        .map(|&[i, j]| {
            let (a, b) = (p.id[i as usize], p.id[j as usize]);
            (a.min(b), a.max(b))
        })
        .collect();
    pairs.sort_unstable();
    assert_eq!(pairs.len() as u64, sums.contacts);
    let mut margin = f64::INFINITY;
    for i in 0..p.len() {
        for j in (i + 1)..p.len() {
            let r = bx.minimum_image(p.pos[i] - p.pos[j]).length();
            let d = jam_core::pair::contact_distance(p.diameter[i], p.diameter[j]);
            margin = margin.min((r - d).abs());
        }
    }
    (pairs, margin)
}

#[test]
fn ase_reads_the_tilted_frame_and_counts_the_same_contacts() {
    let python = ase_python();
    let mut text = Vec::new();
    write_frame(&mut text, &sheared_frame()).unwrap();
    let frame = read_frames(&text[..]).unwrap().remove(0);
    let l = frame.length;
    assert!(frame.lees_edwards_offset > 0.5 * l, "an offset that wraps");
    let path = Path::new(env!("CARGO_TARGET_TMPDIR")).join("ase_interop_frame.xyz");
    std::fs::write(&path, &text).unwrap();

    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/interop/ase_contacts.py");
    // -I: no user site, no PYTHON* variables, not the script's directory.
    let out = Command::new(&python)
        .arg("-I")
        .arg(&script)
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "ase_contacts.py failed:\n{}",
        tail(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    let field = |key: &str| -> Vec<&str> {
        stdout
            .lines()
            .find_map(|line| line.strip_prefix(key).and_then(|r| r.strip_prefix(' ')))
            .unwrap_or_else(|| panic!("no `{key}` line in:\n{stdout}"))
            .split_whitespace()
            .collect()
    };
    let floats = |v: &[&str]| -> Vec<f64> { v.iter().map(|x| x.parse().unwrap()).collect() };
    assert_eq!(field("ase"), [ASE]);
    let n = frame.particles.len();
    assert_eq!(field("n"), [n.to_string()]);

    // The cell ASE built: a1 = (L, 0, 0), a2 = (delta - L, L, 0), a3 = (0, 0, 1).
    let cell = floats(&field("cell"));
    let tilt = frame.lees_edwards_offset - l;
    assert_eq!(cell, [l, 0.0, 0.0, tilt, l, 0.0, 0.0, 0.0, 1.0]);

    // The velocities ASE gives, bit for bit, in the file's order.
    let v_ase: Vec<Vec<f64>> = stdout
        .lines()
        .filter_map(|line| line.strip_prefix("velocity "))
        .map(|r| floats(&r.split_whitespace().collect::<Vec<_>>()))
        .collect();
    let v = frame.velocity.as_ref().unwrap();
    assert_eq!(v_ase.len(), n);
    for (a, b) in v_ase.iter().zip(v) {
        assert_eq!(a[..], [b.x, b.y, 0.0]);
    }

    // The same contacts: the same pairs, so the same count and z = 2 N_c / N.
    let (pairs, margin) = jam_contacts(&frame, frame.strain);
    assert!(
        margin > 1e-9,
        "a pair within {margin} of contact: the count would hang on rounding"
    );
    let ase_pairs: Vec<(u32, u32)> = stdout
        .lines()
        .filter_map(|line| line.strip_prefix("pair "))
        .map(|r| {
            let ab: Vec<u32> = r.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (ab[0], ab[1])
        })
        .collect();
    let ase_contacts: usize = field("contacts")[0].parse().unwrap();
    let z_ase: f64 = field("z")[0].parse().unwrap();
    let z_jam = 2.0 * pairs.len() as f64 / n as f64;
    eprintln!(
        "ASE {ASE}: {ase_contacts} contacts, z = {z_ase}; jam: {} contacts, z = {z_jam} (N = {n}, L = {l}, offset {}, closest pair {margin:.3e} from contact)",
        pairs.len(),
        frame.lees_edwards_offset
    );
    assert_eq!(ase_contacts, pairs.len());
    assert_eq!(z_ase, z_jam);
    assert_eq!(ase_pairs, pairs);
    // The tilt matters here: without the offset, jam finds other pairs.
    let (unsheared, _) = jam_contacts(&frame, 0.0);
    let changed = unsheared
        .iter()
        .filter(|q| pairs.binary_search(q).is_err())
        .count();
    assert!(
        changed >= 10,
        "only {changed} contacts cross the sheared boundary"
    );
}
