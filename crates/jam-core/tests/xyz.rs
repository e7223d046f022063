//! Extended-XYZ frames: exact round trips, foreign files, errors with line numbers.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

mod common;

use glam::DVec2;
use jam_core::{XyzError, XyzFrame, read_frames, write_frame};
use proptest::prelude::*;

fn frame(seed: u64, strain: f64, velocity: bool) -> XyzFrame {
    let (p, bx) = common::packing(17, 0.84, seed, strain);
    let mut f = XyzFrame::new(p, bx.length, strain);
    f.shear_rate = 1e-4;
    f.time = 123.4;
    f.step = 617;
    if velocity {
        f.velocity = Some(
            (0..17)
                .map(|i| DVec2::new(i as f64 * 1e-7, -3.5e-300))
                .collect(),
        );
    }
    f
}

fn round_trip(frames: &[XyzFrame]) -> Vec<XyzFrame> {
    let mut buf = Vec::new();
    for f in frames {
        write_frame(&mut buf, f).unwrap();
    }
    read_frames(&buf[..]).unwrap()
}

#[test]
fn multi_frame_round_trip_is_exact() {
    let frames = vec![
        frame(1, 0.0, true),
        frame(2, 1e3 + 1e-9, false),
        frame(3, 0.75, true),
    ];
    assert_eq!(round_trip(&frames), frames);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Random states, including extreme but finite values, come back bit for bit.
    #[test]
    /// Radii stay below L/4 (diameters up to L/2): the reader refuses larger ones.
    fn round_trip_random_bits(xs in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 1e-300f64..3.125, -1e300f64..1e300), 1..20),
                              strain in -1e6f64..1e6, rate in -1e300f64..1e300) {
        let l = 12.5;
        let n = xs.len();
        let mut p = jam_core::Particles::default();
        let mut v = Vec::new();
        for (k, (x, y, r, vx)) in xs.iter().enumerate() {
            p.pos.push(DVec2::new(x * l * 0.999, y * l * 0.999));
            p.diameter.push(*r);
            p.species.push(if k % 2 == 0 { jam_core::Species::Small } else { jam_core::Species::Big });
            p.id.push((n - 1 - k) as u32);
            v.push(DVec2::new(*vx, -vx / 3.0));
        }
        let mut f = XyzFrame::new(p, l, strain);
        f.shear_rate = rate;
        f.velocity = Some(v);
        let back = round_trip(std::slice::from_ref(&f));
        prop_assert_eq!(back.len(), 1);
        prop_assert_eq!(&back[0], &f);
    }
}

#[test]
fn foreign_columns_and_order_are_accepted() {
    // OVITO/ASE-style: extra columns, other order, diameter instead of radius,
    // no id, no species, no offset (computed from strain).
    let text = "3\n\
Lattice=\"10.0 0.0 0.0 0.0 10.0 0.0 0.0 0.0 2.0\" Properties=mass:R:1:pos:R:2:type:I:1:diameter:R:1:vel:R:3:name:S:1 strain=1.25 pbc=\"T T T\" extra_flag\n\
1.0 0.5 0.5 1 1.0 0.1 0.2 0.0 a\n\
1.0 2.5 3.5 2 1.4 0.0 0.0 0.0 b\n\
1.0 9.5 9.9 1 1.0 -1 -2 0 c\n";
    let f = read_frames(text.as_bytes()).unwrap();
    assert_eq!(f.len(), 1);
    let f = &f[0];
    assert_eq!(f.particles.pos[1], DVec2::new(2.5, 3.5));
    assert_eq!(f.particles.diameter, vec![1.0, 1.4, 1.0]);
    assert_eq!(f.particles.id, vec![0, 1, 2]);
    assert_eq!(f.particles.species[1], jam_core::Species::Big);
    assert_eq!(f.velocity.as_ref().unwrap()[2], DVec2::new(-1.0, -2.0));
    assert!((f.lees_edwards_offset - 2.5).abs() < 1e-12);
}

#[test]
fn one_column_pos_or_velo_is_not_a_vector() {
    // A `velo:R:1` (or `pos:R:1`) column is some scalar of another tool,
    // not the 2D vector jam needs: it is ignored, and the vector columns
    // that follow are the ones read.
    let text = "2\n\
Lattice=\"10.0 0.0 0.0 0.0 10.0 0.0 0.0 0.0 2.0\" Properties=velo:R:1:pos:R:2:diameter:R:1:vel:R:2 strain=0.0\n\
7.0 0.5 0.5 1.0 0.1 0.2\n\
8.0 2.5 3.5 1.4 -1.0 -2.0\n";
    let f = read_frames(text.as_bytes()).unwrap().remove(0);
    assert_eq!(f.particles.pos[1], DVec2::new(2.5, 3.5));
    assert_eq!(
        f.velocity.unwrap(),
        vec![DVec2::new(0.1, 0.2), DVec2::new(-1.0, -2.0)]
    );
    let text = "2\n\
Lattice=\"10.0 0.0 0.0 0.0 10.0 0.0 0.0 0.0 2.0\" Properties=pos:R:1:pos:R:2:diameter:R:1 strain=0.0\n\
7.0 0.5 0.5 1.0\n\
8.0 2.5 3.5 1.4\n";
    let f = read_frames(text.as_bytes()).unwrap().remove(0);
    assert_eq!(
        f.particles.pos,
        vec![DVec2::new(0.5, 0.5), DVec2::new(2.5, 3.5)]
    );
}

fn err(text: &str) -> (usize, String) {
    match read_frames(text.as_bytes()).unwrap_err() {
        XyzError::Parse { line, expected, .. } => (line, expected),
        e => panic!("unexpected {e}"),
    }
}

#[test]
fn errors_name_line_and_expectation() {
    let head = "Lattice=\"5 0 0 0 5 0 0 0 1\" Properties=species:S:1:pos:R:3:radius:R:1";
    let (line, what) = err("two\n");
    assert_eq!(line, 1);
    assert!(what.contains("number of particles"));
    let (line, what) = err(&format!("2\n{head}\nS 1 1 0 0.5\nS 1 x 0 0.5\n"));
    assert_eq!(line, 4);
    assert!(what.contains("finite number"), "{what}");
    let (line, what) = err(&format!("3\n{head}\nS 1 1 0 0.5\n"));
    assert_eq!(line, 4);
    assert!(what.contains("particle line 2 of 3"), "{what}");
    let (line, what) =
        err("1\nLattice=\"5 0 0 0 6 0 0 0 1\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n");
    assert_eq!(line, 2);
    assert!(what.contains("square"));
    let (_, what) = err("1\nLattice=\"5 0 0 0 5 0 0 0 1\" Properties=pos:R:3\n1 1 0\n");
    assert!(what.contains("radius"));
    let (line, what) = err(&format!("1\n{head}\nS 1 1 0\n"));
    assert_eq!(line, 3);
    assert!(what.contains("columns"));
    let (line, _) = err(
        "1\nLattice=\"5 0 0 0 5 0 0 0 1\" Properties=pos:R:3:radius:R:1 strain=0.1 lees_edwards_offset=3.0\n1 1 0 0.5\n",
    );
    assert_eq!(line, 2);
    let (_, what) = err(&format!("2\n{head}\nS 1 1 0 0.5\nS 1 1 0 -0.5\n"));
    assert!(what.contains("positive"));
}

#[test]
fn huge_count_does_not_allocate_up_front() {
    let text =
        "1000000000000\nLattice=\"5 0 0 0 5 0 0 0 1\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n";
    let (line, what) = err(text);
    assert_eq!(line, 4);
    assert!(what.contains("particle line 2"));
}

// ---- Tilted cells, species columns, refusals (issue 20) -------------------

/// The nine Lattice numbers of the first frame in `text`.
fn lattice_of(text: &str) -> [f64; 9] {
    let inside = text.split("Lattice=\"").nth(1).unwrap();
    let v: Vec<f64> = inside
        .split('"')
        .next()
        .unwrap()
        .split_whitespace()
        .map(|x| x.parse().unwrap())
        .collect();
    v.try_into().unwrap()
}

fn written(f: &XyzFrame) -> String {
    let mut buf = Vec::new();
    write_frame(&mut buf, f).unwrap();
    String::from_utf8(buf).unwrap()
}

/// Four disks in a box of side 8 (exact in binary, so the offsets below are).
fn frame_in_box_of_8(strain: f64) -> XyzFrame {
    let mut p = jam_core::Particles::default();
    for (k, (x, y, d)) in [
        (1.0, 1.0, 1.0),
        (3.0, 7.5, 1.4),
        (6.0, 4.0, 1.0),
        (7.5, 0.25, 1.4),
    ]
    .into_iter()
    .enumerate()
    {
        p.pos.push(DVec2::new(x, y));
        p.diameter.push(d);
        p.species.push(if d > 1.0 {
            jam_core::Species::Big
        } else {
            jam_core::Species::Small
        });
        p.id.push(k as u32);
    }
    XyzFrame::new(p, 8.0, strain)
}

#[test]
fn tilted_cell_is_written_with_the_tilt_in_half_open_half_box() {
    // (strain, offset in [0, 8), tilt in [-4, 4)) worked out by hand for L = 8.
    let cases = [
        (0.0, 0.0, 0.0),
        (0.25, 2.0, 2.0),
        (0.5, 4.0, -4.0),
        (0.75, 6.0, -2.0),
        (1.125, 1.0, 1.0),
        (-0.375, 5.0, -3.0),
        (1000.625, 5.0, -3.0),
        (0.4375, 3.5, 3.5),
    ];
    for (strain, offset, tilt) in cases {
        let f = frame_in_box_of_8(strain);
        let text = written(&f);
        assert_eq!(
            lattice_of(&text),
            [8.0, 0.0, 0.0, tilt, 8.0, 0.0, 0.0, 0.0, 1.0],
            "strain {strain}"
        );
        let back = read_frames(text.as_bytes()).unwrap();
        assert_eq!(back[0].lees_edwards_offset, offset, "strain {strain}");
        assert_eq!(back[0].strain, strain);
        assert_eq!(back[0], f);
    }
}

#[test]
fn tilted_round_trip_recovers_the_offset_at_many_strains() {
    for (k, &strain) in common::EDGE_STRAINS
        .iter()
        .chain(&[0.123456789, 0.5 + 1e-16, 0.5 - 1e-16, 7.77, -12.6])
        .enumerate()
    {
        let f = frame(k as u64, strain, k % 2 == 0);
        let text = written(&f);
        let lat = lattice_of(&text);
        let l = f.length;
        // The written a2 is the box's image vector (delta, L) up to a whole a1.
        let (_, b) = jam_core::LeesEdwardsBox::new(l, strain).lattice_vectors();
        assert!(
            lat[3] >= -0.5 * l && lat[3] < 0.5 * l,
            "tilt {} of L {l}",
            lat[3]
        );
        assert!(
            lat[3] == b.x || lat[3] == b.x - l,
            "tilt {} vs {}",
            lat[3],
            b.x
        );
        assert_eq!(lat[4], l);
        let back = read_frames(text.as_bytes()).unwrap();
        assert_eq!(back[0].lees_edwards_offset, b.x, "strain {strain}");
        assert_eq!(back[0], f);
    }
}

/// The particle lines shared by the hand-written frames below.
const FOUR_DISKS: &str = "0 small 0 1.0 1.0 0 0.5\n1 big 1 3.0 7.5 0 0.7\n2 small 0 6.0 4.0 0 0.5\n3 big 1 7.5 0.25 0 0.7\n";

fn with_lattice(lattice: &str, keys: &str) -> String {
    format!(
        "4\nLattice=\"{lattice}\" Properties=id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1 {keys}\n{FOUR_DISKS}"
    )
}

#[test]
fn any_tilt_reads_as_the_same_offset() {
    // Offset 5 of L = 8 written as 5 (in [0, L)), -3 (in [-L/2, L/2), as
    // jam writes it), 21 and -11 (other whole a1's): the same frame.
    let reference = read_frames(with_lattice("8 0 0 5 8 0 0 0 1", "").as_bytes()).unwrap();
    assert_eq!(reference[0].lees_edwards_offset, 5.0);
    assert_eq!(reference[0].strain, 0.625);
    for tilt in ["-3", "21", "-11", "5.0"] {
        let other =
            read_frames(with_lattice(&format!("8 0 0 {tilt} 8 0 0 0 1"), "").as_bytes()).unwrap();
        assert_eq!(other, reference, "tilt {tilt}");
    }
    // With a strain key the strain is that key, the offset the same.
    let keyed =
        read_frames(with_lattice("8 0 0 -3 8 0 0 0 1", "strain=1000.625").as_bytes()).unwrap();
    assert_eq!(keyed[0].strain, 1000.625);
    assert_eq!(keyed[0].lees_edwards_offset, 5.0);
    // ASE writes integer-looking cells as floats with a z side of its own.
    let ase =
        read_frames(with_lattice("8.0 0.0 0.0 -3.0 8.0 0.0 0.0 0.0 10.0", "").as_bytes()).unwrap();
    assert_eq!(ase, reference);
}

fn refusal(text: &str) -> String {
    let e = read_frames(text.as_bytes()).unwrap_err();
    assert!(matches!(e, XyzError::Parse { .. }), "{e}");
    let msg = e.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    msg
}

#[test]
fn tilt_inconsistent_with_the_strain_is_refused() {
    let msg = refusal(&with_lattice("8 0 0 1 8 0 0 0 1", "strain=0.5"));
    assert!(
        msg.starts_with("line 2: expected a Lattice tilt a2.x equal modulo L to the offset of the strain (L * frac(strain) = 4)"),
        "{msg}"
    );
    assert!(msg.ends_with("found a2.x = 1"), "{msg}");
    // Consistent modulo L: accepted.
    let f = read_frames(with_lattice("8 0 0 12 8 0 0 0 1", "strain=0.5").as_bytes()).unwrap();
    assert_eq!(f[0].lees_edwards_offset, 4.0);
    // An offset key that disagrees with a tilted Lattice is refused too.
    let msg = refusal(&with_lattice("8 0 0 1 8 0 0 0 1", "lees_edwards_offset=2"));
    assert!(msg.contains("Lattice tilt"), "{msg}");
}

#[test]
fn non_square_cell_is_refused() {
    for lattice in [
        "8 0 0 0 9 0 0 0 1",
        "8 0 0 1 7.5 0 0 0 1",
        "8 0 0 0 -8 0 0 0 1",
    ] {
        let msg = refusal(&with_lattice(lattice, ""));
        assert_eq!(
            msg,
            format!(
                "line 2: expected a square cell, a2.y equal to |a1| = 8 (jam's box is square), found Lattice=\"{lattice}\""
            )
        );
    }
}

#[test]
fn three_dimensional_cell_is_refused() {
    // a1 or a2 out of the plane, a3 not along z.
    for lattice in [
        "8 0 1 0 8 0 0 0 1",
        "8 0 0 0 8 0.5 0 0 1",
        "8 0 0 0 8 0 1 0 1",
        "8 0 0 0 8 0 0 -2 1",
    ] {
        let msg = refusal(&with_lattice(lattice, ""));
        assert_eq!(
            msg,
            format!(
                "line 2: expected a 2D cell, a1 and a2 in the xy plane and a3 along z (jam's disks live in a plane), found Lattice=\"{lattice}\""
            )
        );
    }
}

#[test]
fn cell_with_a1_off_the_x_axis_is_refused() {
    // |a1| = 8 in each, but rotated, reversed or zero.
    for lattice in [
        "6.4 4.8 0 -4.8 6.4 0 0 0 1",
        "-8 0 0 0 8 0 0 0 1",
        "0 0 0 0 8 0 0 0 1",
    ] {
        let msg = refusal(&with_lattice(lattice, ""));
        assert_eq!(
            msg,
            format!(
                "line 2: expected a1 along +x (jam's box is sheared along x, its a1 is (L, 0, 0)), found Lattice=\"{lattice}\""
            )
        );
    }
}

#[test]
fn diameter_above_half_the_box_is_refused() {
    // L = 8: a diameter of 4 (L = 2 d_max) still holds, 4.2 does not.
    let ok = "2\nLattice=\"8 0 0 0 8 0 0 0 1\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n5 5 0 2\n";
    assert_eq!(
        read_frames(ok.as_bytes()).unwrap()[0].particles.diameter,
        vec![1.0, 4.0]
    );
    let bad = "3\nLattice=\"8 0 0 2 8 0 0 0 1\" Properties=pos:R:3:diameter:R:1\n1 1 0 1\n5 5 0 4.2\n6 1 0 5\n";
    assert_eq!(
        refusal(bad),
        "line 4: expected a diameter at most L/2 = 4 (beyond it a pair can touch through two images and jam's minimum image fails), found diameter 4.2"
    );
}

#[test]
fn written_columns_are_type_names_type_ids_velo_and_momenta() {
    let p = jam_core::Particles {
        pos: vec![DVec2::new(1.0, 2.0), DVec2::new(3.0, 9.0)],
        diameter: vec![1.4, 1.0],
        species: vec![jam_core::Species::Big, jam_core::Species::Small],
        id: vec![1, 0],
    };
    let mut f = XyzFrame::new(p, 8.0, 0.75);
    f.phi = 0.5;
    f.velocity = Some(vec![DVec2::new(0.1, -0.2), DVec2::new(0.0, 3e-300)]);
    // (3, 9) wraps through the top: y 1, x 3 - 6 + 8 = 5.
    assert_eq!(
        written(&f),
        "2\n\
Lattice=\"8.0 0 0 -2.0 8.0 0 0 0 1\" Properties=id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1:velo:R:3:momenta:R:3 pbc=\"T T F\" strain=0.75 lees_edwards_offset=6.0 shear_rate=0.0 time=0.0 step=0 phi=0.5\n\
1 big 1 1.0 2.0 0 0.7 0.1 -0.2 0 0.1 -0.2 0\n\
0 small 0 5.0 1.0 0 0.5 0.0 3e-300 0 0.0 3e-300 0\n"
    );
    f.velocity = None;
    let text = written(&f);
    assert!(
        text.contains(" Properties=id:I:1:type:S:1:type_id:I:1:pos:R:3:radius:R:1 "),
        "{text}"
    );
    assert!(
        text.ends_with("\n1 big 1 1.0 2.0 0 0.7\n0 small 0 5.0 1.0 0 0.5\n"),
        "{text}"
    );
}

#[test]
fn species_come_from_type_names_type_ids_or_old_symbols() {
    use jam_core::Species::{Big, Small};
    let read = |props: &str, lines: &str| {
        let text = format!(
            "2\nLattice=\"8 0 0 0 8 0 0 0 1\" Properties={props}:pos:R:2:diameter:R:1\n{lines}"
        );
        read_frames(text.as_bytes()).unwrap()[0]
            .particles
            .species
            .clone()
    };
    // Against the diameters (1 and 1.4 would give small, big): the columns win.
    assert_eq!(
        read("type:S:1", "big 1 1 1\nSMALL 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(
        read("type_id:I:1", "1 1 1 1\n0 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(
        read("species:S:1", "B 1 1 1\nS 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(
        read("type_name:S:1", "B 1 1 1\nS 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(read("type:S:1", "B 1 1 1\nS 2 2 1.4\n"), vec![Big, Small]);
    // A name jam does not know (an element from ASE) falls to the next
    // column, then to the diameters; an OVITO integer `type` is not a species.
    assert_eq!(
        read("species:S:1:type:S:1", "X big 1 1 1\nX small 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(
        read("type:S:1:type_id:I:1", "Si 1 1 1 1\nO 0 2 2 1.4\n"),
        vec![Big, Small]
    );
    assert_eq!(read("type:I:1", "2 1 1 1\n1 2 2 1.4\n"), vec![Small, Big]);
    assert_eq!(
        read("type_id:I:1", "7 1 1 1\n-1 2 2 1.4\n"),
        vec![Small, Big]
    );
    let (line, what) = err(
        "1\nLattice=\"8 0 0 0 8 0 0 0 1\" Properties=type_id:I:1:pos:R:2:diameter:R:1\nx 1 1 1\n",
    );
    assert_eq!(line, 3);
    assert!(what.contains("integer type_id"), "{what}");
}

/// A frame exactly as jam wrote it before the tilt (orthogonal Lattice, the
/// offset only in the keys, `species` S/B, `velo`): it still reads.
#[test]
fn old_jam_frame_still_reads() {
    let old = "3\n\
Lattice=\"5.0 0 0 0 5.0 0 0 0 1\" Properties=id:I:1:species:S:1:pos:R:3:radius:R:1:velo:R:3 pbc=\"T T F\" strain=1.3 lees_edwards_offset=1.5000000000000002 shear_rate=0.0001 time=13000.0 step=65000 phi=0.39898226700590344\n\
2 B 1.0 2.0 0 0.7 0.1 -0.2 0\n\
0 S 3.0 4.5 0 0.5 0.0 0.0 0\n\
1 S 4.0 0.5 0 0.5 1e-7 3.5e-300 0\n";
    let f = &read_frames(old.as_bytes()).unwrap()[0];
    use jam_core::Species::{Big, Small};
    assert_eq!(f.length, 5.0);
    assert_eq!(f.strain, 1.3);
    assert_eq!(f.lees_edwards_offset, 5.0 * (1.3 - 1.0));
    assert!((f.lees_edwards_offset - 1.5).abs() < 1e-15);
    assert_eq!(f.shear_rate, 1e-4);
    assert_eq!(f.time, 13000.0);
    assert_eq!(f.step, 65000);
    assert_eq!(f.phi, 0.39898226700590344);
    assert_eq!(f.particles.id, vec![2, 0, 1]);
    assert_eq!(f.particles.species, vec![Big, Small, Small]);
    assert_eq!(f.particles.diameter, vec![1.4, 1.0, 1.0]);
    assert_eq!(f.particles.pos[2], DVec2::new(4.0, 0.5));
    let v = f.velocity.as_ref().unwrap();
    assert_eq!(v[0], DVec2::new(0.1, -0.2));
    assert_eq!(v[2], DVec2::new(1e-7, 3.5e-300));
    // Written again it is a tilted cell that reads back the same.
    let text = written(f);
    assert_eq!(lattice_of(&text)[3], 5.0 * (1.3 - 1.0));
    assert_eq!(&read_frames(text.as_bytes()).unwrap()[0], f);
}
