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
    fn round_trip_random_bits(xs in proptest::collection::vec((0.0f64..1.0, 0.0f64..1.0, 1e-300f64..1e150, -1e300f64..1e300), 1..20),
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
        err("1\nLattice=\"5 0 0 1 5 0 0 0 1\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n");
    assert_eq!(line, 2);
    assert!(what.contains("square orthogonal"));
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
