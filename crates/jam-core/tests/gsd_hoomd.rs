//! jam reads the GSD files of HOOMD-blue's own `gsd` package as that package
//! reads them back, and refuses what its model cannot hold, naming the byte.
//!
//! `gsd` (pinned, from PyPI, in a virtual environment under the target
//! directory) writes a three-frame trajectory of a bidisperse packing in a
//! tilted box: frame 0 with every chunk, frame 1 with a new tilt, positions
//! and velocities but no diameters (HOOMD's schema then takes frame 0's),
//! frame 2 with a negative tilt beyond `L/2` and no velocities chunk of
//! its own. The script prints what `gsd.hoomd.open` reads back; every
//! position, velocity, diameter, step and tilt jam reads must equal it (after
//! jam's documented shift by `L/2` and wrap). Hand-made files check the
//! error paths byte by byte.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Cursor;
use std::process::Command;

use glam::DVec2;
use jam_core::gsd::{GsdError, read_gsd};
use jam_core::lammps::DumpOptions;
use jam_core::{LeesEdwardsBox, Species};
use serde_json::Value;

#[path = "support/pyvenv.rs"]
mod pyvenv;

/// The gsd release the test is pinned to.
const GSD: &str = "5.0.1";

const WRITER: &str = r#"
import json, sys
import numpy as np
import gsd.hoomd

rng = np.random.default_rng(7)
n, L = 64, 12.0
pos = np.zeros((n, 3), dtype=np.float32)
pos[:, :2] = rng.uniform(-L / 2, L / 2, size=(n, 2))
diam = np.where(np.arange(n) % 2 == 0, 1.0, 1.4).astype(np.float32)
vel = np.zeros((n, 3), dtype=np.float32)
vel[:, :2] = rng.normal(size=(n, 2)) * 1e-3

with gsd.hoomd.open(sys.argv[1], "w") as f:
    fr = gsd.hoomd.Frame()
    fr.configuration.step = 0
    fr.configuration.dimensions = 2
    fr.configuration.box = [L, L, 0.0, 0.3, 0.0, 0.0]
    fr.particles.N = n
    fr.particles.types = ["small", "big"]
    fr.particles.typeid = (np.arange(n) % 2).astype(np.uint32)
    fr.particles.position = pos
    fr.particles.diameter = diam
    fr.particles.velocity = vel
    f.append(fr)
    # Frame 1: new positions, velocities and tilt; diameters, types from frame 0.
    fr = gsd.hoomd.Frame()
    fr.configuration.step = 1000
    fr.configuration.dimensions = 2
    fr.configuration.box = [L, L, 0.0, 0.45, 0.0, 0.0]
    fr.particles.N = n
    p1 = pos.copy()
    p1[:, 0] = ((p1[:, 0] + 0.25 + L / 2) % L - L / 2).astype(np.float32)
    fr.particles.position = p1
    fr.particles.velocity = (vel * 2).astype(np.float32)
    f.append(fr)
    # Frame 2: a tilt of -0.6 (beyond L/2), velocities from frame 0.
    fr = gsd.hoomd.Frame()
    fr.configuration.step = 2000
    fr.configuration.dimensions = 2
    fr.configuration.box = [L, L, 0.0, -0.6, 0.0, 0.0]
    fr.particles.N = n
    fr.particles.position = pos
    f.append(fr)

out = []
with gsd.hoomd.open(sys.argv[1], "r") as f:
    for fr in f:
        out.append({
            "step": int(fr.configuration.step),
            "box": [float(b) for b in fr.configuration.box],
            "position": fr.particles.position[:, :2].astype(float).tolist(),
            "velocity": fr.particles.velocity[:, :2].astype(float).tolist(),
            "diameter": fr.particles.diameter.astype(float).tolist(),
        })
print(json.dumps(out))
"#;

#[test]
fn hoomds_gsd_reads_as_gsd_reads_it_back() {
    let venv = pyvenv::venv_with(&format!("gsd-{GSD}-venv"), &[&format!("gsd=={GSD}")]);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("traj.gsd");
    let out = Command::new(venv.join("bin").join("python"))
        .args(["-c", WRITER])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the gsd script failed:\n{}",
        pyvenv::tail(&out.stderr)
    );
    let expected: Vec<Value> = serde_json::from_slice(&out.stdout).unwrap();
    let frames = read_gsd(std::fs::File::open(&file).unwrap(), &DumpOptions::default()).unwrap();
    assert_eq!(frames.len(), 3);
    for (k, (f, e)) in frames.iter().zip(&expected).enumerate() {
        let bx: Vec<f64> = e["box"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect();
        let l = bx[1];
        assert_eq!(f.length, l, "frame {k}: L");
        assert_eq!(f.step, e["step"].as_u64().unwrap(), "frame {k}: step");
        // The cell (L, 0), (xy L, L) is jam's lattice at offset xy L mod L.
        let offset = (bx[3] * l).rem_euclid(l);
        assert!(
            (f.lees_edwards_offset - offset).abs() < 1e-12 * l,
            "frame {k}: offset {} against {offset}",
            f.lees_edwards_offset
        );
        assert!((f.strain - offset / l).abs() < 1e-12, "frame {k}: strain");
        let le = LeesEdwardsBox::new(l, f.strain);
        let pos = e["position"].as_array().unwrap();
        let vel = e["velocity"].as_array().unwrap();
        let diam = e["diameter"].as_array().unwrap();
        assert_eq!(f.particles.len(), pos.len());
        let v = f.velocity.as_ref().expect("velocities");
        for i in 0..pos.len() {
            let p = DVec2::new(pos[i][0].as_f64().unwrap(), pos[i][1].as_f64().unwrap());
            let want = le.wrap(p + DVec2::splat(0.5 * l));
            assert_eq!(f.particles.pos[i], want, "frame {k} particle {i}");
            assert_eq!(f.particles.diameter[i], diam[i].as_f64().unwrap());
            assert_eq!(
                f.particles.species[i],
                if diam[i].as_f64().unwrap() < 1.2 {
                    Species::Small
                } else {
                    Species::Big
                }
            );
            assert_eq!(f.particles.id[i], i as u32);
            let w = DVec2::new(vel[i][0].as_f64().unwrap(), vel[i][1].as_f64().unwrap());
            assert_eq!(v[i], w, "frame {k} velocity {i}");
        }
    }
}

/// A minimal GSD 2.0 file of the hoomd schema, written by hand: chunks
/// `(name, type, n, m, bytes)` all in frame 0.
fn hand_made(chunks: &[(&str, u8, u64, u32, Vec<u8>)]) -> Vec<u8> {
    let mut names = Vec::new();
    for (name, ..) in chunks {
        names.extend_from_slice(name.as_bytes());
        names.push(0);
    }
    names.resize(names.len().div_ceil(64).max(1) * 64 + 64, 0);
    let mut data = Vec::new();
    let data_at = 256u64;
    let mut index = Vec::new();
    for (id, (_, ty, n, m, bytes)) in chunks.iter().enumerate() {
        let at = data_at + data.len() as u64;
        data.extend_from_slice(bytes);
        index.extend_from_slice(&0u64.to_le_bytes());
        index.extend_from_slice(&n.to_le_bytes());
        index.extend_from_slice(&at.to_le_bytes());
        index.extend_from_slice(&m.to_le_bytes());
        index.extend_from_slice(&(id as u16).to_le_bytes());
        index.push(*ty);
        index.push(0);
    }
    index.resize(index.len() + 32, 0); // the ending entry (location 0)
    let index_at = data_at + data.len() as u64;
    let names_at = index_at + index.len() as u64;
    let mut h = Vec::new();
    h.extend_from_slice(&0x65DF_65DF_65DF_65DFu64.to_le_bytes());
    h.extend_from_slice(&index_at.to_le_bytes());
    h.extend_from_slice(&(index.len() as u64 / 32).to_le_bytes());
    h.extend_from_slice(&names_at.to_le_bytes());
    h.extend_from_slice(&(names.len() as u64 / 64).to_le_bytes());
    h.extend_from_slice(&(1u32 << 16).to_le_bytes()); // schema 1.0
    h.extend_from_slice(&(2u32 << 16).to_le_bytes()); // file layer 2.0
    let mut app = b"jam test".to_vec();
    app.resize(64, 0);
    let mut schema = b"hoomd".to_vec();
    schema.resize(64, 0);
    h.extend_from_slice(&app);
    h.extend_from_slice(&schema);
    h.resize(256, 0);
    [h, data, index, names].concat()
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn two_disks(box6: [f32; 6], z: f32, dims: u8) -> Vec<u8> {
    hand_made(&[
        ("configuration/dimensions", 1, 1, 1, vec![dims]),
        ("configuration/box", 9, 6, 1, f32s(&box6)),
        ("particles/N", 3, 1, 1, 2u32.to_le_bytes().to_vec()),
        (
            "particles/position",
            9,
            2,
            3,
            f32s(&[0.0, 0.0, 0.0, 0.9, 0.0, z]),
        ),
        ("particles/diameter", 9, 2, 1, f32s(&[1.0, 1.4])),
    ])
}

fn error_of(bytes: Vec<u8>) -> (u64, String) {
    match read_gsd(Cursor::new(bytes), &DumpOptions::default()) {
        Err(GsdError::Format {
            offset,
            expected,
            found,
        }) => (offset, format!("{expected} / {found}")),
        other => panic!("expected a format error, got {other:?}"),
    }
}

#[test]
fn a_hand_made_file_reads_and_its_faults_are_named() {
    let good = two_disks([6.0, 6.0, 0.0, 0.1, 0.0, 0.0], 0.0, 2);
    let f = &read_gsd(Cursor::new(good.clone()), &DumpOptions::default()).unwrap()[0];
    assert_eq!(f.length, 6.0);
    assert!((f.lees_edwards_offset - f64::from(0.1f32) * 6.0).abs() < 1e-12);
    assert_eq!(f.particles.pos[1], DVec2::new(f64::from(0.9f32) + 3.0, 3.0));
    assert!(f.velocity.is_none(), "no velocity chunk, no velocities");

    // Not GSD, truncated, another schema.
    let (at, msg) = error_of(b"ITEM: TIMESTEP\n0\n".repeat(20));
    assert_eq!(at, 0, "{msg}");
    let (at, msg) = error_of(good[..200].to_vec());
    assert!(at == 0 && msg.contains("256-byte GSD header"), "{msg}");
    let mut other = good.clone();
    other[112..117].copy_from_slice(b"xyzab");
    let (at, msg) = error_of(other);
    assert!(at == 112 && msg.contains("hoomd"), "{msg}");
    // A chunk that points past the end of the file.
    let cut = good.len() - 64 - 10;
    let mut short = good[..cut].to_vec();
    short.extend_from_slice(&good[good.len() - 64..]);
    assert!(read_gsd(Cursor::new(short), &DumpOptions::default()).is_err());
    // An index entry whose frame number is beyond the index's size (GSD's
    // own reader refuses it too): a small file cannot claim many frames.
    let mut far = good.clone();
    let index_at = u64::from_le_bytes(far[8..16].try_into().unwrap()) as usize;
    far[index_at..index_at + 8].copy_from_slice(&1_000_000u64.to_le_bytes());
    let (at, msg) = error_of(far);
    assert!(
        at == index_at as u64 && msg.contains("frame number below"),
        "{at} {msg}"
    );
    // What jam's model cannot hold: 3D, a non-square box, a tilt in z, a
    // particle off the plane, a diameter above L/2.
    let (_, msg) = error_of(two_disks([6.0, 6.0, 0.0, 0.1, 0.0, 0.0], 0.0, 3));
    assert!(msg.contains("dimensions = 2"), "{msg}");
    let (_, msg) = error_of(two_disks([6.0, 7.0, 0.0, 0.1, 0.0, 0.0], 0.0, 2));
    assert!(msg.contains("square box"), "{msg}");
    let (_, msg) = error_of(two_disks([6.0, 6.0, 1.0, 0.1, 0.2, 0.0], 0.0, 2));
    assert!(msg.contains("xz or yz"), "{msg}");
    let (at, msg) = error_of(two_disks([6.0, 6.0, 1.0, 0.1, 0.0, 0.0], 0.5, 2));
    assert!(msg.contains("z = 0"), "{msg}");
    assert!(
        at > 256,
        "the byte of the position chunk, not the header: {at}"
    );
    let (_, msg) = error_of(two_disks([2.6, 2.6, 0.0, 0.0, 0.0, 0.0], 0.0, 2));
    assert!(msg.contains("at most L/2"), "{msg}");
}
