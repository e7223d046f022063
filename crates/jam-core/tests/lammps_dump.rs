//! LAMMPS dumps read as jam's frames (docs/interop/lammps_analyze.md):
//! the box, tilt and strain, columns in any order, ids, species, scaled
//! coordinates, and every refusal as one line that names its line and why.
//! The numbers LAMMPS itself computes on its dumps are compared with
//! `jam analyze` in jam-cli's `lammps_analyze.rs`.
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use jam_core::lammps::{DumpError, DumpOptions, DumpStrain, is_dump, read_dump};
use jam_core::{Species, XyzFrame, read_frames, write_frame};

fn read(text: &str) -> Result<Vec<XyzFrame>, DumpError> {
    read_dump(text.as_bytes(), &DumpOptions::default())
}

fn one(text: &str) -> XyzFrame {
    let mut frames = read(text).unwrap();
    assert_eq!(frames.len(), 1);
    frames.remove(0)
}

/// The error's line number and message (which must be one line).
fn refusal(text: &str) -> (usize, String) {
    let e = read(text).unwrap_err();
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "{msg}");
    match e {
        DumpError::Parse { line, .. } => (line, msg),
        other => panic!("not a parse error: {other}"),
    }
}

/// A dump frame of a box of side 10 with the given bounds line for x, the
/// box header, column names and atom lines.
fn dump(header: &str, bounds: [&str; 3], columns: &str, atoms: &[&str]) -> String {
    format!(
        "ITEM: TIMESTEP\n700\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS {header}\n{}\n{}\n{}\nITEM: ATOMS {columns}\n{}\n",
        atoms.len(),
        bounds[0],
        bounds[1],
        bounds[2],
        atoms.join("\n")
    )
}

const TILTED: &str = "xy xz yz pp pp pp";
/// Box [2, 12) x [-1, 9) with tilt xy = -3: xlo_bound = 2 - 3, xhi_bound = 12.
const BOUNDS: [&str; 3] = ["-1 12 -3", "-1 9 0", "-0.5 0.5 0"];

#[test]
fn a_tilted_dump_reads_as_the_frame_jam_means() {
    // Columns in an unusual order, ids from 1, not sorted, a big and two small.
    let text = dump(
        TILTED,
        BOUNDS,
        "type diameter vy id x vx y",
        &[
            "2 1.4 0.5 3 4.5 0.25 2",
            "1 1 -0.5 1 2.5 -0.25 0",
            "1 1 0 2 13.5 1 8.5",
        ],
    );
    let f = one(&text);
    assert_eq!(f.length, 10.0);
    // The offset is the tilt wrapped into [0, L), the strain offset / L.
    assert_eq!(f.lees_edwards_offset, 7.0);
    assert_eq!(f.strain, 0.7);
    assert_eq!(f.step, 700);
    assert_eq!(f.shear_rate, 0.0);
    // Ids renumbered 0..N in id order, particles sorted by id.
    assert_eq!(f.particles.id, [0, 1, 2]);
    assert_eq!(f.particles.diameter, [1.0, 1.0, 1.4]);
    assert_eq!(
        f.particles.species,
        [Species::Small, Species::Small, Species::Big]
    );
    // Shifted to the origin (2, -1) and wrapped: (13.5, 8.5) is (11.5, 9.5)
    // from the origin, one box right of (1.5, 9.5).
    assert_eq!(
        f.particles.pos,
        [
            DVec2::new(0.5, 1.0),
            DVec2::new(1.5, 9.5),
            DVec2::new(2.5, 3.0)
        ]
    );
    assert_eq!(
        f.velocity.unwrap(),
        [
            DVec2::new(-0.25, -0.5),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.25, 0.5)
        ]
    );
    let area = (2.0 * 1.0 + 1.96) * std::f64::consts::PI / 4.0;
    assert!((f.phi - area / 100.0).abs() < 1e-15);
}

/// A particle above the top of the tilted box comes back through the
/// bottom shifted by -delta, as in jam's Lees–Edwards box.
#[test]
fn positions_outside_the_box_wrap_through_the_sheared_boundary() {
    let f = one(&dump(
        TILTED,
        ["0 10 0", "0 10 0", "-0.5 0.5 0"],
        "id x y diameter",
        &["1 5 5 1", "2 5 11 1"],
    ));
    assert_eq!(f.particles.pos[1], DVec2::new(5.0, 1.0));
    // Tilt 2.5: xlo_bound = 0, xhi_bound = 12.5.
    let f = one(&dump(
        TILTED,
        ["0 12.5 2.5", "0 10 0", "-0.5 0.5 0"],
        "id x y diameter",
        &["1 5 5 1", "2 5 11 1"],
    ));
    assert_eq!(f.lees_edwards_offset, 2.5);
    assert_eq!(f.particles.pos[1], DVec2::new(2.5, 1.0));
}

/// A negative tilt and the positive one a whole box length above it are the
/// same lattice: the same offset, strain and particles.
#[test]
fn a_tilt_and_the_same_tilt_plus_l_read_alike() {
    let atoms = ["1 1 1 1", "2 4 4 1.4"];
    let a = one(&dump(
        TILTED,
        ["-4 10 -4", "0 10 0", "0 1 0"],
        "id x y diameter",
        &atoms,
    ));
    let b = one(&dump(
        TILTED,
        ["0 16 6", "0 10 0", "0 1 0"],
        "id x y diameter",
        &atoms,
    ));
    assert_eq!(a, b);
    assert_eq!(a.lees_edwards_offset, 6.0);
}

#[test]
fn an_orthogonal_box_has_offset_zero() {
    let f = one(&dump(
        "pp pp pp",
        ["0 10", "0 10", "-0.5 0.5"],
        "id type x y radius",
        &["1 1 1 1 0.5", "2 2 5 5 0.7"],
    ));
    assert_eq!((f.strain, f.lees_edwards_offset), (0.0, 0.0));
    // radius is half the diameter.
    assert_eq!(f.particles.diameter, [1.0, 1.4]);
    assert!(f.velocity.is_none());
}

/// jam's own frame written as the dump LAMMPS would write of it (tilt in
/// [-L/2, L/2), ids from 1, reversed order, 17 digits) reads back as the
/// frame the extended-XYZ reader gives: the same particles bit for bit.
#[test]
fn a_dump_of_jams_frame_reads_as_its_xyz_frame() {
    for (seed, strain) in [(1, 0.0), (2, 0.3), (3, 0.8), (4, 0.999_999_999)] {
        let (p, bx) = common::packing(60, 0.85, seed, strain);
        let mut f = XyzFrame::new(p, bx.length, strain);
        f.velocity = Some(
            (0..60)
                .map(|k| DVec2::new(1e-3 * k as f64, -1e-4))
                .collect(),
        );
        let mut text = Vec::new();
        write_frame(&mut text, &f).unwrap();
        let xyz = read_frames(&text[..]).unwrap().remove(0);
        let l = xyz.length;
        let delta = xyz.lees_edwards_offset;
        let tilt = if delta >= 0.5 * l { delta - l } else { delta };
        let mut d = format!(
            "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n60\nITEM: BOX BOUNDS xy xz yz pp pp pp\n{:?} {:?} {tilt:?}\n0 {l:?} 0\n-0.5 0.5 0\nITEM: ATOMS id type x y vx vy diameter\n",
            tilt.min(0.0),
            l + tilt.max(0.0)
        );
        let q = &xyz.particles;
        let v = xyz.velocity.as_ref().unwrap();
        for i in (0..60).rev() {
            d.push_str(&format!(
                "{} {} {:?} {:?} {:?} {:?} {:?}\n",
                q.id[i] + 1,
                q.species[i] as u8 + 1,
                q.pos[i].x,
                q.pos[i].y,
                v[i].x,
                v[i].y,
                q.diameter[i]
            ));
        }
        let lmp = one(&d);
        let order = xyz.particles.index_of_ids();
        let mut by_id = xyz.particles.clone();
        by_id.sort_by_id();
        assert_eq!(lmp.particles, by_id, "strain {strain}");
        let v_by_id: Vec<DVec2> = order.iter().map(|&k| v[k]).collect();
        assert_eq!(lmp.velocity.unwrap(), v_by_id);
        // The x extent may be an ulp off after the tilt is taken off the
        // bounds; L comes from y and is exact.
        assert_eq!(lmp.length, l);
        assert!((lmp.lees_edwards_offset - delta).abs() <= 1e-15 * l);
        assert!((lmp.strain - strain).abs() <= 1e-15);
    }
}

/// Scaled coordinates (xs ys) give the positions to round-off.
#[test]
fn scaled_coordinates_are_mapped_through_the_tilted_box() {
    // Box [1, 11)^2 with xy = 4: r = lo + xs a + ys b, a = (10, 0), b = (4, 10).
    let f = one(&dump(
        TILTED,
        ["1 15 4", "1 11 0", "-0.5 0.5 0"],
        "id xs ys zs diameter",
        &["1 0.25 0.5 0.5 1", "2 0.125 0.25 0.5 1"],
    ));
    let want = [DVec2::new(4.5, 5.0), DVec2::new(2.25, 2.5)];
    for (got, want) in f.particles.pos.iter().zip(want) {
        assert!((*got - want).length() < 1e-14, "{got} vs {want}");
    }
    // Unwrapped coordinates are taken as positions (and wrapped).
    let f = one(&dump(
        TILTED,
        ["0 14 4", "0 10 0", "-0.5 0.5 0"],
        "id xu yu diameter",
        &["1 25 5 1", "2 1 1 1"],
    ));
    assert_eq!(f.particles.pos[0], DVec2::new(5.0, 5.0));
}

#[test]
fn units_time_several_frames_and_blank_lines_are_read() {
    let frame = |step: u32, tilt: f64| {
        format!(
            "ITEM: UNITS\nlj\nITEM: TIME\n{t}\nITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp ff\n{} {} {tilt}\n0 10 0\n-0.5 0.5 0\nITEM: ATOMS id x y diameter\n1 1 1 1\n2 5 5 1.4\n\n",
            tilt.min(0.0),
            10.0 + tilt.max(0.0),
            t = 0.2 * f64::from(step)
        )
    };
    let text = frame(0, 0.0) + &frame(500, 1.0) + &frame(4000, -2.0);
    let frames = read(&text).unwrap();
    assert_eq!(frames.len(), 3);
    assert_eq!(
        frames.iter().map(|f| f.step).collect::<Vec<_>>(),
        [0, 500, 4000]
    );
    assert_eq!(frames[1].time, 100.0);
    assert_eq!(frames[1].lees_edwards_offset, 1.0);
    assert_eq!(frames[2].lees_edwards_offset, 8.0);
    assert!(is_dump(text.as_bytes()));
    assert!(!is_dump(b"2\nLattice=\"10 0 0 0 10 0 0 0 1\"\n"));
    assert!(read("").unwrap().is_empty());
}

/// The strain the caller gives (linear in the timestep) is used when the
/// tilt agrees with it modulo L, and refused otherwise; the shear rate is
/// passed on, and a velocity wrapped through the top loses gammadot L.
#[test]
fn a_given_strain_and_rate_are_used_and_checked() {
    let text = dump(
        TILTED,
        ["-3 10 -3", "0 10 0", "0 1 0"],
        "id x y vx vy diameter",
        &["1 1 1 0.5 0 1", "2 5 10.5 0.5 0 1"],
    );
    // Step 700 at 1e-3 per step from 1: strain 1.7, offset 7 = tilt + L.
    let opts = DumpOptions {
        strain: Some(DumpStrain {
            at_step_zero: 1.0,
            per_step: 1e-3,
        }),
        shear_rate: 0.01,
    };
    let f = read_dump(text.as_bytes(), &opts).unwrap().remove(0);
    assert!((f.strain - 1.7).abs() < 1e-15);
    assert_eq!(f.shear_rate, 0.01);
    let v = f.velocity.unwrap();
    assert_eq!(v[0], DVec2::new(0.5, 0.0));
    assert!((v[1] - DVec2::new(0.5 - 0.01 * 10.0, 0.0)).length() < 1e-15);
    let wrong = DumpOptions {
        strain: Some(DumpStrain {
            at_step_zero: 0.25,
            per_step: 1e-3,
        }),
        ..opts
    };
    let e = read_dump(text.as_bytes(), &wrong).unwrap_err().to_string();
    assert!(
        e.starts_with(
            "line 5: expected a tilt xy equal modulo L to the offset of the given strain 0.95"
        ),
        "{e}"
    );
    assert!(e.ends_with("found xy = -3"), "{e}");
}

#[test]
fn boxes_jams_model_cannot_hold_are_refused() {
    let atoms = ["1 1 1 1", "2 5 5 1"];
    let cols = "id x y diameter";
    let cases: [(&str, [&str; 3], usize, &str); 6] = [
        (
            TILTED,
            ["0 12 0", "0 10 0", "0 1 0"],
            6,
            "a square box, x extent equal to the y extent 10",
        ),
        (
            TILTED,
            ["0 10 0", "0 10 1", "0 1 0"],
            7,
            "tilts xz = yz = 0",
        ),
        (
            TILTED,
            ["0 10 0", "0 10 0", "0 1 1"],
            8,
            "tilts xz = yz = 0",
        ),
        (
            "xy xz yz fp pp pp",
            ["0 10 0", "0 10 0", "0 1 0"],
            5,
            "boundary flags pp pp",
        ),
        (
            "abc origin pp pp pp",
            ["10 0 0 0", "0 10 0 0", "0 0 1 0"],
            5,
            "a restricted triclinic box",
        ),
        (TILTED, ["0 10 0", "3 3 0", "0 1 0"], 7, "ylo below yhi"),
    ];
    for (header, bounds, line, why) in cases {
        let (got, msg) = refusal(&dump(header, bounds, cols, &atoms));
        assert_eq!(got, line, "{msg}");
        assert!(msg.contains(why), "{msg}");
    }
}

#[test]
fn packings_jams_model_cannot_hold_are_refused() {
    let b = ["0 10 0", "0 10 0", "-0.5 0.5 0"];
    // A 3D packing: atoms at different z.
    let (line, msg) = refusal(&dump(
        TILTED,
        b,
        "id x y z diameter",
        &["1 1 1 0 1", "2 5 5 2 1"],
    ));
    assert_eq!(line, 11);
    assert!(msg.contains("jam's disks live in a plane"), "{msg}");
    assert!(msg.ends_with("found z = 2"), "{msg}");
    // A diameter above L/2, at its line.
    let (line, msg) = refusal(&dump(
        TILTED,
        b,
        "id x y diameter",
        &["1 1 1 1", "2 5 5 5.5"],
    ));
    assert_eq!(line, 11);
    assert!(msg.contains("a diameter at most L/2 = 5"), "{msg}");
    // Duplicate ids, named with both lines.
    let (line, msg) = refusal(&dump(TILTED, b, "id x y diameter", &["3 1 1 1", "3 5 5 1"]));
    assert_eq!(line, 11);
    assert!(msg.contains("id 3 again (first at line 10)"), "{msg}");
    // Non-positive sizes.
    let (_, msg) = refusal(&dump(TILTED, b, "id x y radius", &["1 1 1 0", "2 5 5 1"]));
    assert!(msg.contains("a positive diameter or radius"), "{msg}");
}

#[test]
fn missing_columns_and_malformed_lines_are_refused() {
    let b = ["0 10 0", "0 10 0", "-0.5 0.5 0"];
    let (line, msg) = refusal(&dump(TILTED, b, "id type x diameter", &["1 1 1 1"]));
    assert_eq!(line, 9);
    assert!(msg.contains("position columns x y"), "{msg}");
    // x with a scaled y is no pair.
    let (_, msg) = refusal(&dump(TILTED, b, "id x ys diameter", &["1 1 0.1 1"]));
    assert!(msg.contains("position columns x y"), "{msg}");
    let (line, msg) = refusal(&dump(TILTED, b, "id type x y", &["1 1 1 1"]));
    assert_eq!(line, 9);
    assert!(msg.contains("a diameter or radius column"), "{msg}");
    let (line, msg) = refusal(&dump(TILTED, b, "id x y diameter", &["1 1 1"]));
    assert_eq!(line, 10);
    assert!(msg.contains("4 columns as ITEM: ATOMS names"), "{msg}");
    let (_, msg) = refusal(&dump(TILTED, b, "id x y diameter", &["1 1 nan 1"]));
    assert!(msg.contains("a finite number for y"), "{msg}");
    let (_, msg) = refusal(&dump(TILTED, b, "id x y diameter", &["1.5 1 1 1"]));
    assert!(msg.contains("an integer atom id"), "{msg}");
    // A count that promises more atoms than there are fails at the end of
    // the file, without allocating for the count.
    let text = dump(TILTED, b, "id x y diameter", &["1 1 1 1"])
        .replace("ATOMS\n1\n", "ATOMS\n1000000000000\n");
    let (line, msg) = refusal(&text);
    assert_eq!(line, 11);
    assert!(msg.contains("atom line 2 of 1000000000000"), "{msg}");
    assert!(msg.ends_with("found end of file"), "{msg}");
    // Fewer atoms than the count, the next frame already started.
    let text = dump(TILTED, b, "id x y diameter", &["1 1 1 1"]).replace("ATOMS\n1\n", "ATOMS\n2\n")
        + &dump(TILTED, b, "id x y diameter", &["1 1 1 1"]);
    let (line, msg) = refusal(&text);
    assert_eq!(line, 11);
    assert!(msg.contains("atom line 2 of 2"), "{msg}");
    // Other dump styles (a local dump's ENTRIES) and other files.
    let text = "ITEM: TIMESTEP\n0\nITEM: NUMBER OF ENTRIES\n0\n";
    let (line, msg) = refusal(text);
    assert_eq!(line, 3);
    assert!(msg.contains("a dump of style custom"), "{msg}");
    let (line, msg) = refusal("ITEM: TIMESTEP\nzero\n");
    assert_eq!(line, 2);
    assert!(msg.contains("the timestep (an integer)"), "{msg}");
    let (line, msg) = refusal("ITEM: TIMESTEP\n0\nITEM: ATOMS id x y diameter\n");
    assert_eq!(line, 3);
    assert!(
        msg.contains("ITEM: NUMBER OF ATOMS before ITEM: ATOMS"),
        "{msg}"
    );
    let (line, msg) = refusal("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\n");
    assert_eq!(line, 5);
    assert!(msg.contains("ITEM: ATOMS"), "{msg}");
}
