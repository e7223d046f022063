//! Tiny configurations with values worked out by hand, and every error path.
#![allow(clippy::unwrap_used)]

use glam::DVec2;
use jam_core::LeesEdwardsBox;
use jam_corr::{
    Centres, CorrError, GridSpec, LineAccumulator, LineCorrelator, MAX_GRID_N, OnCollision,
    WindowAccumulator, WindowCorrelator, WindowSpec, line_correlations, window_correlations,
};

fn eq(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-14, "{a} != {b}");
}

#[test]
fn two_particles_in_one_row() {
    // L = 2, h = 0.5, n = 4; A in box (0, 0) with dv = (1, 2), B in box (1, 0)
    // with dv = (3, -1).
    let bx = LeesEdwardsBox::new(2.0, 0.0);
    let pos = [DVec2::new(0.25, 0.25), DVec2::new(0.75, 0.25)];
    let dv = [DVec2::new(1.0, 2.0), DVec2::new(3.0, -1.0)];
    let lc = line_correlations(&pos, &dv, &bx, GridSpec::default()).unwrap();
    assert_eq!(lc.n, 4);
    eq(lc.h, 0.5);
    assert_eq!(lc.x, vec![0.0, 0.5, 1.0, 1.5]);
    // M(0) = 2; k = 1: A -> B; k = 2: none; k = 3: B -> A (wrapping).
    assert_eq!(lc.pairs, vec![2, 1, 0, 1]);
    // C_xx(0) = (1 + 9)/2 = 5, C_xx(1) = C_xx(3) = 1*3 = 3.
    eq(lc.c_xx[0], 5.0);
    eq(lc.c_xx[1], 3.0);
    eq(lc.c_xx[3], 3.0);
    // C_yy(0) = (4 + 1)/2 = 2.5, C_yy(1) = 2*(-1) = -2.
    eq(lc.c_yy[0], 2.5);
    eq(lc.c_yy[1], -2.0);
    eq(lc.g_x[0], 1.0);
    eq(lc.g_x[1], 0.6);
    eq(lc.g_y[1], -0.8);
    // <|dv|^2> = (1 + 4 + 9 + 1)/2 = 7.5, half = 3.75.
    eq(lc.mean_dv2, 7.5);
    eq(lc.g[0], 2.5 / 3.75);
    eq(lc.g[1], 5.0 / 3.75);
    eq(lc.g[3], 5.0 / 3.75);
    // ne_A = 3/sqrt2, se_A = -1/sqrt2, ne_B = 2/sqrt2, se_B = 4/sqrt2.
    // k = 1: ne_A se_B = 6, se_A ne_B = -1; k = 3: ne_B se_A = -1, se_B ne_A = 6.
    eq(lc.c_ne_se[1], 6.0 / 3.75);
    eq(lc.c_se_ne[1], -1.0 / 3.75);
    eq(lc.c_ne_se[3], -1.0 / 3.75);
    eq(lc.c_se_ne[3], 6.0 / 3.75);
    // k = 0: (ne^2 - ... ) -> ne_A se_A + ne_B se_B = (-3 + 8)/2 = 2.5 over 2 boxes.
    eq(lc.c_ne_se[0], 1.25 / 3.75);
    assert!(lc.g[2].is_nan() && lc.g_x[2].is_nan() && lc.c_se_ne[2].is_nan());
    assert_eq!(lc.frames, 1);
    let mut csv = Vec::new();
    lc.to_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "x,g_x,g_y,g,c_ne_se,c_se_ne,pairs");
    assert_eq!(lines.len(), 5);
    assert!(lines[2].starts_with("0.5,0.6,"), "{}", lines[2]);
    assert!(lines[2].ends_with(",1"));
    assert_eq!(lines[3], "1,NaN,NaN,NaN,NaN,NaN,0");
}

#[test]
fn three_particles_in_two_rows() {
    // L = 2, n = 4: A (box 0, row 0) dv (1, 0), B (box 2, row 0) dv (2, 0),
    // C (box 1, row 3) dv (0, 3).
    let bx = LeesEdwardsBox::new(2.0, 0.4);
    let pos = [
        DVec2::new(0.25, 0.25),
        DVec2::new(1.25, 0.25),
        DVec2::new(0.75, 1.75),
    ];
    let dv = [
        DVec2::new(1.0, 0.0),
        DVec2::new(2.0, 0.0),
        DVec2::new(0.0, 3.0),
    ];
    let lc = line_correlations(&pos, &dv, &bx, GridSpec::default()).unwrap();
    assert_eq!(lc.pairs, vec![3, 0, 2, 0]);
    // C_xx(0) = 5/3, C_yy(0) = 9/3 = 3, C_xx(2) = (1*2 + 2*1)/2 = 2, C_yy(2) = 0.
    eq(lc.c_xx[0], 5.0 / 3.0);
    eq(lc.c_yy[0], 3.0);
    eq(lc.c_xx[2], 2.0);
    eq(lc.c_yy[2], 0.0);
    // <|dv|^2> = 14/3, half = 7/3.
    eq(lc.mean_dv2, 14.0 / 3.0);
    eq(lc.g[0], -4.0 / 7.0);
    eq(lc.g[2], 6.0 / 7.0);
    eq(lc.g_x[2], 6.0 / 5.0);
    eq(lc.g_y[2], 0.0);
    // ne = se = dv_x/sqrt2 in row 0: C_ne,se(2) = (1*2/2 + 2*1/2)/2 = 1.
    eq(lc.c_ne_se[2], 3.0 / 7.0);
    eq(lc.c_se_ne[2], 3.0 / 7.0);
    assert!(lc.g[1].is_nan() && lc.g[3].is_nan());
}

#[test]
fn windows_by_hand() {
    let bx = LeesEdwardsBox::new(10.0, 0.0);
    let spec = WindowSpec {
        dr: 1.0,
        centres: Centres::List(vec![DVec2::new(5.0, 5.0)]),
    };
    // P at distance 1.5 along +x with dv = (1, 0): D = 1, Omega = 0.
    // Q at distance 1.5 along -y with dv = (1, 1): n = (0, -1), t = (1, 0): D = -1, Omega = 1.
    // R at distance 3.2 along -x with dv = (0, 2): n = (-1, 0), t = (0, -1): D = 0, Omega = -2.
    let pos = [
        DVec2::new(6.5, 5.0),
        DVec2::new(5.0, 3.5),
        DVec2::new(1.8, 5.0),
    ];
    let dv = [
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 2.0),
    ];
    let wc = window_correlations(&pos, &dv, &bx, spec).unwrap();
    assert_eq!(wc.r, vec![0.5, 1.5, 2.5, 3.5, 4.5]);
    assert_eq!(wc.windows, vec![0, 1, 0, 1, 0]);
    // <|dv|^2> = (1 + 2 + 4)/3, half = 7/6.
    eq(wc.mean_dv2, 7.0 / 3.0);
    // Annulus 1: Omega = 1, D = 0, N = 2.
    eq(wc.c_rot[1], 0.5 / (7.0 / 6.0));
    eq(wc.c_div[1], 0.0);
    // Annulus 3: Omega = -2, D = 0, N = 1.
    eq(wc.c_rot[3], 4.0 / (7.0 / 6.0));
    eq(wc.c_div[3], 0.0);
    assert!(wc.c_rot[0].is_nan() && wc.c_div[2].is_nan());
    let mut csv = Vec::new();
    wc.to_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    assert!(csv.starts_with("r,c_rot,c_div,c_rot_over_c_div,windows\n0.5,NaN,NaN,NaN,0\n"));
}

#[test]
fn windows_across_the_lees_edwards_boundary() {
    // delta = 2.5. P at (3, 0.5): its image one box up is (5.5, 10.5), at
    // s = (0.5, 1) from the centre (5, 9.5): rho = sqrt(1.25), annulus 1.
    // dv = (0, 1): D = 1/rho, Omega = 0.5/rho -> D^2 = 0.8, Omega^2 = 0.2.
    // Q sits exactly on the centre: left out of the annuli but in <|dv|^2>.
    // The second centre (0, 4.5) sees P at rho = 5 and Q at rho > 5: no window.
    for strain in [0.25, 1.25, -0.75, 7.25] {
        let bx = LeesEdwardsBox::new(10.0, strain);
        let spec = WindowSpec {
            dr: 1.0,
            centres: Centres::List(vec![DVec2::new(5.0, 9.5), DVec2::new(0.0, 4.5)]),
        };
        let pos = [DVec2::new(3.0, 0.5), DVec2::new(5.0, 9.5)];
        let dv = [DVec2::new(0.0, 1.0), DVec2::new(7.0, 7.0)];
        let wc = window_correlations(&pos, &dv, &bx, spec).unwrap();
        assert_eq!(wc.windows, vec![0, 1, 0, 0, 0]);
        let half = 99.0 / 2.0 / 2.0;
        assert!((wc.c_rot[1] - 0.2 / half).abs() < 1e-12, "{}", wc.c_rot[1]);
        assert!((wc.c_div[1] - 0.8 / half).abs() < 1e-12);
    }
}

#[test]
fn collisions_are_named_or_refined() {
    let bx = LeesEdwardsBox::new(4.0, 0.0);
    // Particles 1 and 3 share box (ix = 2, iy = 5) of the 8 x 8 grid.
    let pos = [
        DVec2::new(0.1, 0.1),
        DVec2::new(1.05, 2.6),
        DVec2::new(3.0, 3.0),
        DVec2::new(1.45, 2.9),
    ];
    let dv = [DVec2::X, DVec2::Y, DVec2::ONE, DVec2::NEG_X];
    let err = line_correlations(&pos, &dv, &bx, GridSpec::default()).unwrap_err();
    assert_eq!(
        err,
        CorrError::Collision {
            ix: 2,
            iy: 5,
            n: 8,
            h: 0.5,
            first: 1,
            second: 3
        }
    );
    let msg = err.to_string();
    assert!(msg.contains("particles 1 and 3 share grid box (ix = 2, iy = 5)"));
    assert!(msg.contains("smaller h_max"));
    // Refining: n = 9 (h = 0.444): x 1.05 -> 2, 1.45 -> 3: separated.
    let lc = line_correlations(&pos, &dv, &bx, GridSpec::default().refine(20)).unwrap();
    assert_eq!(lc.n, 9);
    assert_eq!(lc.pairs[0], 4);
    // A limit that is too low.
    let err = line_correlations(&pos, &dv, &bx, GridSpec::default().refine(8)).unwrap_err();
    assert!(matches!(
        err,
        CorrError::RefinementExhausted {
            n_start: 8,
            max_n: 8,
            first: 1,
            second: 3,
            ..
        }
    ));
    // Coincident centres can never be separated.
    let same = [DVec2::new(1.0, 1.0), DVec2::new(1.0, 1.0)];
    let err = line_correlations(&same, &dv[..2], &bx, GridSpec::default().refine(40)).unwrap_err();
    assert!(matches!(
        err,
        CorrError::RefinementExhausted { max_n: 40, .. }
    ));
    // Once an accumulator holds a grid, a colliding frame fails even under Refine.
    let mut corr = LineCorrelator::new(GridSpec::default().refine(20));
    let mut acc = LineAccumulator::new();
    corr.add_frame(&mut acc, &pos[..3], &dv[..3], &bx).unwrap();
    assert_eq!(acc.n(), Some(8));
    let before = acc.clone();
    let err = corr.add_frame(&mut acc, &pos, &dv, &bx).unwrap_err();
    assert!(matches!(err, CorrError::Collision { n: 8, .. }));
    assert_eq!(
        acc, before,
        "a failed frame leaves the accumulator unchanged"
    );
    // resolve_n finds a grid for both frames.
    let spec = GridSpec::default().refine(20);
    let n = spec.resolve_n(&[(&pos[..3], bx), (&pos[..], bx)]).unwrap();
    assert_eq!(n, 9);
    let mut corr = LineCorrelator::new(GridSpec::with_n(n));
    let mut acc = LineAccumulator::new();
    corr.add_frame(&mut acc, &pos[..3], &dv[..3], &bx).unwrap();
    corr.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
    assert_eq!(acc.frames(), 2);
    assert_eq!(acc.occupied(), 7);
    assert!(matches!(
        GridSpec::default().resolve_n(&[(&pos[..], bx)]),
        Err(CorrError::Collision { .. })
    ));
}

#[test]
fn invalid_inputs_are_errors() {
    let bx = LeesEdwardsBox::new(4.0, 0.0);
    let pos = [DVec2::new(0.1, 0.1), DVec2::new(2.0, 2.0)];
    let dv = [DVec2::X, DVec2::Y];
    let spec = GridSpec::default();
    assert_eq!(
        line_correlations(&pos, &dv[..1], &bx, spec).unwrap_err(),
        CorrError::LengthMismatch {
            positions: 2,
            dv: 1
        }
    );
    let bad_pos = [DVec2::new(0.1, 0.1), DVec2::new(f64::NAN, 2.0)];
    assert!(matches!(
        line_correlations(&bad_pos, &dv, &bx, spec).unwrap_err(),
        CorrError::NonFinite {
            what: "position",
            index: 1,
            ..
        }
    ));
    let bad_dv = [DVec2::new(f64::INFINITY, 0.0), DVec2::Y];
    assert!(matches!(
        window_correlations(&pos, &bad_dv, &bx, WindowSpec::default()).unwrap_err(),
        CorrError::NonFinite {
            what: "dv",
            index: 0,
            ..
        }
    ));
    for h in [0.0, -1.0, f64::NAN] {
        assert!(matches!(
            line_correlations(&pos, &dv, &bx, GridSpec::with_h_max(h)).unwrap_err(),
            CorrError::InvalidParameter { name: "h_max", .. }
        ));
    }
    for l in [0.0, -4.0, f64::INFINITY] {
        let b = LeesEdwardsBox::new(l, 0.0);
        assert!(matches!(
            line_correlations(&pos, &dv, &b, spec).unwrap_err(),
            CorrError::InvalidParameter { name: "L", .. }
        ));
        assert!(matches!(
            window_correlations(&pos, &dv, &b, WindowSpec::default()).unwrap_err(),
            CorrError::InvalidParameter { name: "L", .. }
        ));
    }
    assert!(matches!(
        line_correlations(&pos, &dv, &LeesEdwardsBox::new(4.0, f64::NAN), spec).unwrap_err(),
        CorrError::InvalidParameter { name: "strain", .. }
    ));
    // Too fine a grid: 4 / 1e-4 = 40000 > 2^14 boxes per side.
    let err = line_correlations(&pos, &dv, &bx, GridSpec::with_h_max(1e-4)).unwrap_err();
    assert_eq!(
        err,
        CorrError::GridTooFine {
            n: 40000,
            max: MAX_GRID_N
        }
    );
    assert!(
        line_correlations(&pos, &dv, &bx, GridSpec::with_n(MAX_GRID_N + 1)).is_err()
            && line_correlations(&pos, &dv, &bx, GridSpec::with_n(0)).is_err()
    );
    let refine_too_far = GridSpec {
        on_collision: OnCollision::Refine {
            max_n: MAX_GRID_N + 1,
        },
        ..spec
    };
    assert!(matches!(
        line_correlations(&pos, &dv, &bx, refine_too_far).unwrap_err(),
        CorrError::GridTooFine { .. }
    ));
    // Window parameters.
    for dr in [0.0, -1.0, f64::NAN] {
        assert!(
            WindowCorrelator::new(WindowSpec {
                dr,
                ..WindowSpec::default()
            })
            .is_err()
        );
    }
    assert!(
        window_correlations(
            &pos,
            &dv,
            &bx,
            WindowSpec {
                dr: 2.5,
                ..WindowSpec::default()
            }
        )
        .is_err(),
        "dr > L/2 leaves no annulus"
    );
    assert!(
        WindowCorrelator::new(WindowSpec {
            dr: 1.0,
            centres: Centres::Grid(0)
        })
        .is_err()
    );
    assert!(
        WindowCorrelator::new(WindowSpec {
            dr: 1.0,
            centres: Centres::List(vec![])
        })
        .is_err()
    );
    assert!(matches!(
        WindowCorrelator::new(WindowSpec {
            dr: 1.0,
            centres: Centres::List(vec![DVec2::ZERO, DVec2::new(f64::NAN, 0.0)])
        })
        .unwrap_err(),
        CorrError::NonFinite {
            what: "window centre",
            index: 1,
            ..
        }
    ));
}

#[test]
fn no_data_is_an_error_not_nan() {
    assert!(matches!(
        LineAccumulator::new().result(),
        Err(CorrError::NoData(_))
    ));
    assert!(matches!(
        WindowAccumulator::new().result(),
        Err(CorrError::NoData(_))
    ));
    let bx = LeesEdwardsBox::new(4.0, 0.0);
    // A frame without particles.
    assert!(matches!(
        line_correlations(&[], &[], &bx, GridSpec::default()),
        Err(CorrError::NoData(_))
    ));
    assert!(matches!(
        window_correlations(&[], &[], &bx, WindowSpec::default()),
        Err(CorrError::NoData(_))
    ));
    // All dv zero.
    let pos = [DVec2::new(0.1, 0.1), DVec2::new(2.0, 2.0)];
    let zero = [DVec2::ZERO; 2];
    assert!(matches!(
        line_correlations(&pos, &zero, &bx, GridSpec::default()),
        Err(CorrError::NoData(_))
    ));
    assert!(matches!(
        window_correlations(&pos, &zero, &bx, WindowSpec::default()),
        Err(CorrError::NoData(_))
    ));
}

#[test]
fn incompatible_accumulators_do_not_merge() {
    let pos = [DVec2::new(0.1, 0.1), DVec2::new(2.0, 2.0)];
    let dv = [DVec2::X, DVec2::Y];
    let b4 = LeesEdwardsBox::new(4.0, 0.0);
    let b5 = LeesEdwardsBox::new(5.0, 0.0);
    let mut corr = LineCorrelator::new(GridSpec::default());
    let mut a = corr.frame(&pos, &dv, &b4).unwrap();
    let b = corr.frame(&pos, &dv, &b5).unwrap();
    let c = LineCorrelator::new(GridSpec::with_n(9))
        .frame(&pos, &dv, &b4)
        .unwrap();
    let keep = a.clone();
    assert!(matches!(a.merge(&b), Err(CorrError::Incompatible(_))));
    assert!(matches!(a.merge(&c), Err(CorrError::Incompatible(_))));
    assert_eq!(a, keep);
    // A frame of another box into a filled accumulator.
    assert!(matches!(
        corr.add_frame(&mut a, &pos, &dv, &b5),
        Err(CorrError::Incompatible(_))
    ));
    // Empty accumulators merge with anything.
    a.merge(&LineAccumulator::new()).unwrap();
    assert_eq!(a, keep);
    let mut e = LineAccumulator::new();
    e.merge(&a).unwrap();
    assert_eq!(e, a);
    // minus: only a part can be taken out.
    let two = {
        let mut t = a.clone();
        t.merge(&a).unwrap();
        t
    };
    assert!(a.minus(&two).is_err());
    assert!(a.minus(&c).is_err());
    let back = two.minus(&a).unwrap();
    assert_eq!(back.frames(), 1);
    assert_eq!(back.pairs(), a.pairs());

    let mut w = WindowCorrelator::new(WindowSpec::default()).unwrap();
    let mut wa = w.frame(&pos, &dv, &b4).unwrap();
    let wb = w.frame(&pos, &dv, &b5).unwrap();
    let wc = WindowCorrelator::new(WindowSpec {
        dr: 0.5,
        ..WindowSpec::default()
    })
    .unwrap()
    .frame(&pos, &dv, &b4)
    .unwrap();
    let wd = WindowCorrelator::new(WindowSpec {
        dr: 1.0,
        centres: Centres::Grid(3),
    })
    .unwrap()
    .frame(&pos, &dv, &b4)
    .unwrap();
    for other in [&wb, &wc, &wd] {
        assert!(matches!(wa.merge(other), Err(CorrError::Incompatible(_))));
    }
    assert!(matches!(
        w.add_frame(&mut wa, &pos, &dv, &b5),
        Err(CorrError::Incompatible(_))
    ));
    assert_eq!(wa.frames(), 1);
}
