//! `jam analyze` tells a LAMMPS dump from extended XYZ by its content, not
//! its name, and refuses what it cannot read with one line. The numbers
//! here are worked by hand; LAMMPS's own are in `lammps_analyze.rs`.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::path::Path;
use std::process::{Command, Output};

fn jam(args: &[&Path]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jam"))
        .arg("analyze")
        .arg("--json")
        .args(args)
        .output()
        .unwrap()
}

fn rows(out: &Output) -> Vec<serde_json::Value> {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice::<serde_json::Value>(&out.stdout)
        .unwrap()
        .as_array()
        .unwrap()
        .clone()
}

/// Two small disks 0.8 apart through the sheared boundary of a box of side
/// 4 with tilt -1 (offset 3): atom 2 at (3.5, 3.6) has its image one box
/// down at (3.5 - 3, -0.4) = (0.5, -0.4), 0.8 below atom 1 at (0.5, 0.4).
/// V = (1/2)(1 - 0.8)^2 = 0.02, E = V/2; the force 0.2 along y, so
/// P_yy = 0.8 * 0.2 / 16 = 0.01, P_xx = P_xy = 0.
const DUMP: &str = "ITEM: TIMESTEP
1000
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS xy xz yz pp pp pp
-1 4 -1
0 4 0
-0.5 0.5 0
ITEM: ATOMS id type x y vx vy diameter
2 1 3.5 3.6 0 0 1
1 1 0.5 0.4 0 0 1
";

#[test]
fn a_dump_is_read_by_its_content_whatever_its_name() {
    let dir = tempfile::tempdir().unwrap();
    // A misleading name: the content decides.
    let path = dir.path().join("run.xyz");
    std::fs::write(&path, DUMP).unwrap();
    let r = rows(&jam(&[&path]));
    assert_eq!(r.len(), 1);
    let get = |k: &str| r[0][k].as_f64().unwrap();
    assert!((get("E") - 0.01).abs() < 1e-15, "{}", r[0]);
    assert!((get("P_yy") - 0.01).abs() < 1e-15, "{}", r[0]);
    assert!(get("P_xx").abs() < 1e-15 && get("P_xy").abs() < 1e-15);
    assert!((get("p") - 0.005).abs() < 1e-15);
    assert_eq!(get("z"), 1.0);
    // Without the tilt the two are 1.28 apart: no contact, as a check that
    // the one above is through the sheared boundary.
    let flat = DUMP.replace("-1 4 -1", "0 4 0");
    std::fs::write(&path, flat).unwrap();
    let r = rows(&jam(&[&path]));
    assert_eq!(r[0]["E"].as_f64().unwrap(), 0.0);
}

#[test]
fn xyz_files_and_dumps_are_analysed_side_by_side() {
    let dir = tempfile::tempdir().unwrap();
    let dump = dir.path().join("a.dump");
    std::fs::write(&dump, DUMP).unwrap();
    // The same two disks as jam's extended XYZ (offset 3: the tilt -1).
    let xyz = dir.path().join("b.xyz");
    std::fs::write(
        &xyz,
        "2\nLattice=\"4 0 0 -1 4 0 0 0 1\" Properties=id:I:1:pos:R:2:diameter:R:1\n0 0.5 0.4 1\n1 3.5 3.6 1\n",
    )
    .unwrap();
    let r = rows(&jam(&[&dump, &xyz]));
    assert_eq!(r.len(), 2);
    for k in ["E", "p", "P_xx", "P_yy", "P_xy", "z"] {
        assert_eq!(r[0][k], r[1][k], "{k}");
    }
}

#[test]
fn what_cannot_be_read_is_refused_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.dump");
    let check = |text: &[u8], want: &str| {
        std::fs::write(&path, text).unwrap();
        let out = jam(&[&path]);
        assert_eq!(out.status.code(), Some(1));
        let e = String::from_utf8(out.stderr).unwrap();
        assert_eq!(e.lines().count(), 1, "{e}");
        assert!(e.starts_with(&format!("jam: {}", path.display())), "{e}");
        assert!(e.contains(want), "{e}");
    };
    check(
        DUMP.replace("0 4 0\n", "0 5 0\n").as_bytes(),
        "(LAMMPS dump): line 6: expected a square box",
    );
    check(
        DUMP.replace("id type x y vx vy diameter", "id type x y vx vy mass")
            .as_bytes(),
        "(LAMMPS dump): line 9: expected a diameter or radius column",
    );
    check(
        &[0x1f, 0x8b, 8, 0],
        "a gzip-compressed file; decompress it first",
    );
}

/// `--strain0` and `--strain-per-step` give each frame's strain from its
/// timestep, checked against the tilt: the dump above (timestep 1000, offset
/// 3 of L = 4, so strain 0.75 modulo 1) agrees with 0.25 + 1000 * 5e-4 and
/// not with 0.25 + 1000 * 4e-4 (0.65), which is refused naming the box line.
#[test]
fn strain_flags_are_checked_against_the_tilt() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.dump");
    std::fs::write(&path, DUMP).unwrap();
    let run = |per_step: &str| {
        Command::new(env!("CARGO_BIN_EXE_jam"))
            .args([
                "analyze",
                "--json",
                "--strain0",
                "0.25",
                "--strain-per-step",
            ])
            .arg(per_step)
            .arg(&path)
            .output()
            .unwrap()
    };
    let r = rows(&run("5e-4"));
    assert!(
        (r[0]["E"].as_f64().unwrap() - 0.01).abs() < 1e-15,
        "{}",
        r[0]
    );
    let bad = run("4e-4");
    assert!(!bad.status.success());
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("line 5") && msg.contains("tilt") && msg.lines().count() == 1,
        "{msg}"
    );
    // One flag without the other is refused by the parser.
    let half = Command::new(env!("CARGO_BIN_EXE_jam"))
        .args(["analyze", "--strain0", "0.25"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!half.status.success());
}
