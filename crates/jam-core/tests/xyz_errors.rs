//! The XYZ reader's error paths, each with the exact line number and the
//! exact expectation it reports (the reference is the format of
//! docs/model.md, "Extended XYZ": a count line, a comment line with
//! `Lattice` and `Properties`, then one line per particle; lines are
//! numbered from 1 over the whole file, across frames).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use glam::DVec2;
use jam_core::{Species, XyzError, read_frames};

const LATTICE: &str = "Lattice=\"5 0 0 0 5 0 0 0 1\"";
const PROPS: &str = "Properties=id:I:1:type:S:1:pos:R:3:radius:R:1";

fn err(text: &str) -> (usize, String, String) {
    match read_frames(text.as_bytes()).unwrap_err() {
        XyzError::Parse {
            line,
            expected,
            found,
        } => (line, expected, found),
        e => panic!("unexpected {e}"),
    }
}

/// A two-particle frame with the given comment line and particle lines.
fn frame(comment: &str, lines: &[&str]) -> String {
    let mut s = format!("{}\n{comment}\n", lines.len());
    for l in lines {
        s.push_str(l);
        s.push('\n');
    }
    s
}

fn header() -> String {
    format!("{LATTICE} {PROPS}")
}

const P0: &str = "0 small 1 1 0 0.5";
const P1: &str = "1 big 3 3 0 0.7";

#[test]
fn a_good_frame_reads() {
    let f = read_frames(frame(&header(), &[P0, P1]).as_bytes()).unwrap();
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].particles.id, vec![0, 1]);
    assert_eq!(f[0].particles.diameter, vec![1.0, 1.4]);
    assert_eq!(f[0].particles.species, vec![Species::Small, Species::Big]);
    assert_eq!(f[0].step, 0);
    assert_eq!(f[0].length, 5.0);
}

#[test]
fn duplicate_id_names_the_second_line() {
    let (line, expected, found) = err(&frame(&header(), &[P0, "0 big 3 3 0 0.7"]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (4, "a unique id below 2", "0")
    );
    // The duplicate is reported where it occurs, not at the first of the pair.
    let (line, _, found) = err(&frame(
        &header(),
        &["1 small 1 1 0 0.5", "0 small 2 2 0 0.5", "1 big 3 3 0 0.7"],
    ));
    assert_eq!((line, found.as_str()), (5, "1"));
}

#[test]
fn out_of_range_id_names_its_line() {
    let (line, expected, found) = err(&frame(&header(), &[P0, "2 big 3 3 0 0.7"]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (4, "a unique id below 2", "2")
    );
    let (line, _, found) = err(&frame(&header(), &["7 small 1 1 0 0.5", P1]));
    assert_eq!((line, found.as_str()), (3, "7"));
}

#[test]
fn bad_id_names_its_line() {
    for bad in ["x", "-1", "1.5", "4294967296"] {
        let l = format!("{bad} big 3 3 0 0.7");
        let (line, expected, found) = err(&frame(&header(), &[P0, &l]));
        assert_eq!(line, 4, "{bad}");
        assert_eq!(expected, "a non-negative integer id");
        assert_eq!(found, bad);
    }
}

#[test]
fn bad_type_id_names_its_line() {
    let h = format!("{LATTICE} Properties=type_id:I:1:pos:R:3:radius:R:1");
    let (line, expected, found) = err(&frame(&h, &["0 1 1 0 0.5", "one 3 3 0 0.7"]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (4, "an integer type_id", "one")
    );
}

#[test]
fn unclosed_quote_is_refused_on_the_comment_line() {
    let h = format!("Lattice=\"5 0 0 0 5 0 0 0 1 {PROPS}");
    let (line, expected, _) = err(&frame(&h, &[P0, P1]));
    assert_eq!(
        (line, expected.as_str()),
        (2, "a closing quote for Lattice")
    );
}

#[test]
fn missing_lattice_or_properties_is_refused() {
    let (line, expected, found) = err(&frame(PROPS, &[P0, P1]));
    assert_eq!((line, expected.as_str()), (2, "Lattice=\"...\""));
    assert_eq!(found, PROPS);
    let (line, expected, _) = err(&frame(LATTICE, &[P0, P1]));
    assert_eq!((line, expected.as_str()), (2, "Properties=..."));
    // Keys are matched whole: "Lattices" is not "Lattice".
    let (_, expected, _) = err(&frame(
        &format!("Lattices=\"5 0 0 0 5 0 0 0 1\" {PROPS}"),
        &[P0, P1],
    ));
    assert_eq!(expected, "Lattice=\"...\"");
    // Keys are case-insensitive.
    let lower = "lattice=\"5 0 0 0 5 0 0 0 1\" properties=id:I:1:type:S:1:pos:R:3:radius:R:1";
    assert_eq!(
        read_frames(frame(lower, &[P0, P1]).as_bytes())
            .unwrap()
            .len(),
        1
    );
}

#[test]
fn a_missing_comment_line_is_reported_after_the_count() {
    let (line, expected, _) = err("2\n");
    assert_eq!(
        (line, expected.as_str()),
        (2, "the comment line with Lattice and Properties")
    );
}

#[test]
fn lattice_must_be_nine_finite_numbers() {
    for bad in ["5 0 0 0 5 0 0 0", "5 0 0 0 5 0 0 0 1 0", "", "5"] {
        let h = format!("Lattice=\"{bad}\" {PROPS}");
        let (line, expected, found) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str()),
            (2, "nine numbers in Lattice"),
            "{bad:?}"
        );
        // An empty text is shown as "nothing".
        assert_eq!(found, if bad.is_empty() { "nothing" } else { bad });
    }
    for (bad, entry) in [("5 0 0 0 5 0 0 0 x", "x"), ("5 0 0 nan 5 0 0 0 1", "nan")] {
        let h = format!("Lattice=\"{bad}\" {PROPS}");
        let (line, expected, found) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str()),
            (2, "a finite number for a Lattice entry")
        );
        assert_eq!(found, entry);
    }
}

#[test]
fn a_square_cell_within_rounding_is_accepted_and_outside_refused() {
    // |a2.y - L| <= 1e-12 L is square.
    let ok = format!("Lattice=\"5 0 0 0 5.000000000004 0 0 0 1\" {PROPS}");
    assert_eq!(
        read_frames(frame(&ok, &[P0, P1]).as_bytes()).unwrap()[0].length,
        5.0
    );
    let bad = format!("Lattice=\"5 0 0 0 5.00000000001 0 0 0 1\" {PROPS}");
    let (line, expected, _) = err(&frame(&bad, &[P0, P1]));
    assert_eq!(line, 2);
    assert!(expected.starts_with("a square cell"), "{expected}");
    // a1 must point along +x.
    for a1 in ["-5 0 0", "0 0 0", "5 1 0"] {
        let h = format!("Lattice=\"{a1} 0 5 0 0 0 1\" {PROPS}");
        let (line, expected, _) = err(&frame(&h, &[P0, P1]));
        assert_eq!(line, 2);
        assert!(expected.starts_with("a1 along +x"), "{a1}: {expected}");
    }
}

#[test]
fn properties_must_be_triples() {
    for bad in ["pos:R", "pos:R:3:radius", "", "pos:R:3:radius:R:1:"] {
        let h = format!("{LATTICE} Properties={bad}");
        let (line, expected, _) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str()),
            (2, "Properties as name:type:count triples"),
            "{bad:?}"
        );
    }
    for (bad, count) in [
        ("pos:R:0:radius:R:1", "0"),
        ("pos:R:3:radius:R:65", "65"),
        ("pos:R:three:radius:R:1", "three"),
    ] {
        let h = format!("{LATTICE} Properties={bad}");
        let (line, expected, found) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str(), found.as_str()),
            (2, "a column count from 1 to 64 in Properties", count)
        );
    }
    // 64 columns is the most allowed.
    let h = format!("{LATTICE} Properties=pos:R:3:radius:R:1:extra:R:64");
    let extra = " 0".repeat(64);
    let a = format!("1 1 0 0.5{extra}");
    let b = format!("3 3 0 0.7{extra}");
    assert_eq!(
        read_frames(frame(&h, &[&a, &b]).as_bytes()).unwrap().len(),
        1
    );
    let h = format!("{LATTICE} Properties=pos:X:3:radius:R:1");
    let (line, expected, found) = err(&frame(&h, &[P0, P1]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (2, "a Properties type I, R, S or L", "X")
    );
}

#[test]
fn properties_need_positions_and_a_size() {
    for bad in ["radius:R:1", "pos:R:1:radius:R:1", "pos:I:3:radius:R:1"] {
        let h = format!("{LATTICE} Properties={bad}");
        let (line, expected, _) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str()),
            (2, "a pos:R:2 or pos:R:3 column in Properties"),
            "{bad}"
        );
    }
    let h = format!("{LATTICE} Properties=pos:R:3:size:R:1");
    let (line, expected, _) = err(&frame(&h, &[P0, P1]));
    assert_eq!(
        (line, expected.as_str()),
        (2, "a radius:R:1 or diameter:R:1 column in Properties")
    );
    // pos:R:2 is enough, a diameter column replaces the radius, and a
    // radius wins over a diameter.
    let h = format!("{LATTICE} Properties=pos:R:2:diameter:R:1");
    let f = read_frames(frame(&h, &["1 1 1.0", "3 3 1.4"]).as_bytes()).unwrap();
    assert_eq!(f[0].particles.diameter, vec![1.0, 1.4]);
    assert_eq!(f[0].particles.pos[1], DVec2::new(3.0, 3.0));
    let h = format!("{LATTICE} Properties=pos:R:2:diameter:R:1:radius:R:1");
    let f = read_frames(frame(&h, &["1 1 9 0.5", "3 3 9 0.7"]).as_bytes()).unwrap();
    assert_eq!(f[0].particles.diameter, vec![1.0, 1.4]);
    // A repeated column: the first one counts.
    let h = format!("{LATTICE} Properties=pos:R:2:radius:R:1:pos:R:2");
    let f = read_frames(frame(&h, &["1 1 0.5 4 4", "3 3 0.7 4 4"]).as_bytes()).unwrap();
    assert_eq!(f[0].particles.pos[0], DVec2::new(1.0, 1.0));
}

#[test]
fn bad_step_is_refused() {
    for bad in ["-1", "1.5", "x", "18446744073709551616"] {
        let h = format!("{} step={bad}", header());
        let (line, expected, found) = err(&frame(&h, &[P0, P1]));
        assert_eq!(
            (line, expected.as_str(), found.as_str()),
            (2, "a non-negative integer step", bad)
        );
    }
    let h = format!("{} step=18446744073709551615", header());
    assert_eq!(
        read_frames(frame(&h, &[P0, P1]).as_bytes()).unwrap()[0].step,
        u64::MAX
    );
}

#[test]
fn bad_numbers_in_keys_are_refused() {
    for key in ["strain", "lees_edwards_offset", "shear_rate", "time", "phi"] {
        for bad in ["x", "inf", "NaN"] {
            let h = format!("{} {key}={bad}", header());
            let (line, expected, found) = err(&frame(&h, &[P0, P1]));
            assert_eq!(line, 2);
            assert_eq!(expected, format!("a finite number for {key}"));
            assert_eq!(found, bad);
        }
    }
    let h = format!("{} shear_rate=1e-4 time=2.5 phi=0.3", header());
    let f = &read_frames(frame(&h, &[P0, P1]).as_bytes()).unwrap()[0];
    assert_eq!((f.shear_rate, f.time, f.phi), (1e-4, 2.5, 0.3));
}

#[test]
fn particle_line_errors_name_their_line() {
    let (line, expected, _) = err(&frame(&header(), &[P0, "1 big 3 3 0"]));
    assert_eq!(
        (line, expected.as_str()),
        (4, "6 columns as Properties says")
    );
    let (line, expected, found) = err(&frame(&header(), &[P0, "1 big 3 y 0 0.7"]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (4, "a finite number for y", "y")
    );
    let (line, expected, found) = err(&frame(&header(), &["0 small 1 1 0 0", P1]));
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (3, "a positive radius or diameter", "0")
    );
    let (line, expected, _) = err(&frame(&header(), &["0 small 1 1 0 nan", P1]));
    assert_eq!((line, expected.as_str()), (3, "a finite number for radius"));
}

#[test]
fn line_numbers_run_on_across_frames_and_blank_lines() {
    let good = frame(&header(), &[P0, P1]);
    // Frame 1 is lines 1-4, two blank lines, frame 2 starts at line 7.
    let text = format!("{good}\n\n{}", frame(&header(), &[P0, "0 big 3 3 0 0.7"]));
    let (line, expected, _) = err(&text);
    assert_eq!((line, expected.as_str()), (10, "a unique id below 2"));
    let text = format!("{good}\n2\n{}\n{P0}\n", header());
    let (line, expected, found) = err(&text);
    assert_eq!(
        (line, expected.as_str(), found.as_str()),
        (9, "particle line 2 of 2", "end of file")
    );
    let text = format!("{good}two\n");
    let (line, expected, _) = err(&text);
    assert_eq!(
        (line, expected.as_str()),
        (5, "the number of particles (an integer)")
    );
    // CRLF line ends and a trailing blank line read as the same frame.
    let crlf = format!("{good}\n").replace('\n', "\r\n");
    let a = read_frames(crlf.as_bytes()).unwrap();
    let b = read_frames(good.as_bytes()).unwrap();
    assert_eq!(a, b);
    assert_eq!(
        read_frames(format!("{good}{good}").as_bytes())
            .unwrap()
            .len(),
        2
    );
}

#[test]
fn species_default_from_diameters_when_unnamed() {
    let h = format!("{LATTICE} Properties=type:S:1:pos:R:3:radius:R:1");
    let f = read_frames(
        frame(
            &h,
            &[
                "Xx 1 1 0 0.7",
                "Xx 2 2 0 0.5",
                "B 3 3 0 0.5",
                "small 4 4 0 0.7",
            ],
        )
        .as_bytes(),
    )
    .unwrap();
    assert_eq!(
        f[0].particles.species,
        vec![Species::Big, Species::Small, Species::Big, Species::Small]
    );
    // ids follow the order when there is no id column.
    assert_eq!(f[0].particles.id, vec![0, 1, 2, 3]);
}

#[test]
fn a_diameter_of_half_the_box_is_accepted_above_it_refused() {
    // L = 5: d = 2.5 is L/2 exactly.
    let f = read_frames(frame(&header(), &[P0, "1 big 3 3 0 1.25"]).as_bytes()).unwrap();
    assert_eq!(f[0].particles.diameter[1], 2.5);
    let (line, expected, found) = err(&frame(&header(), &[P0, "1 big 3 3 0 1.2500001"]));
    assert_eq!(line, 4);
    assert!(
        expected.starts_with("a diameter at most L/2 = 2.5"),
        "{expected}"
    );
    assert_eq!(found, "diameter 2.5000002");
}
