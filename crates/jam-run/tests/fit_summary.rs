//! The `fit` entry of summary.json (`fitting::fit_with_jackknife`) against
//! a second computation written here: blocks of frames whose g(x) is a
//! known exp2 or exp1 plus noise of their own, the leave-one-block-out
//! tables averaged here from those g (not by jam-corr's `leave_one_out`),
//! each refitted on the result's range by jam-fit, and the jackknife formula
//! of jam-fit (`jackknife_error`, tested in jam-fit against the standard
//! error of the mean). Also: blocks without frames (a run still going) give
//! no jackknife error, and a table too short to fit gives the message.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use jam_corr::LineAccumulator;
use jam_fit::{
    Exp1Params, Exp2Params, FitReport, exp1_model, exp2_model, fit_exp1, fit_exp2, jackknife_error,
    shifted_fit_counts,
};
use jam_run::fitting::fit_with_jackknife;
use serde_json::{Value, json};

const L: f64 = 150.0;
/// Grid boxes per side: h = L / N_GRID = 0.5.
const N_GRID: usize = 300;
const BLOCKS: usize = 10;
const SIGMA: f64 = 1e-3;
/// The exp2 whose g the blocks hold (a determinable one: ell = 6 xi).
const EXP2: Exp2Params = Exp2Params {
    a: 1.0,
    xi: 2.0,
    b: 0.1,
    ell: 12.0,
};

/// Uniform in [-0.5, 0.5) from a hash of `k` (splitmix64).
fn uniform(k: u64) -> f64 {
    let mut z = k.wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z ^= z >> 31;
    (z >> 11) as f64 / (1_u64 << 53) as f64 - 0.5
}

/// Block `b`'s g at every grid distance `x_k = k h`: `g(x)` plus its own
/// noise (uniform, standard deviation `SIGMA`), and `g(0) = 1`.
fn block_g(b: usize, g: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let h = L / N_GRID as f64;
    (0..N_GRID)
        .map(|k| {
            if k == 0 {
                1.0
            } else {
                g(k as f64 * h) + SIGMA * 12f64.sqrt() * uniform((b * N_GRID + k) as u64)
            }
        })
        .collect()
}

/// `n` blocks of [`block_g`].
fn blocks_of(n: usize, g: &dyn Fn(f64) -> f64) -> Vec<Vec<f64>> {
    (0..n).map(|b| block_g(b, g)).collect()
}

/// An accumulator of one frame whose table is `g`: one pair per distance,
/// `<|dv|^2> = 2` (so `g = C_xx - C_yy` with `C_yy = 0`).
fn accumulator(g: &[f64]) -> LineAccumulator {
    serde_json::from_value(json!({
        "grid": [N_GRID, L],
        "frames": 1,
        "occupied": 1,
        "sum_dv2": 2.0,
        "s_xx": g,
        "s_yy": vec![0.0; N_GRID],
        "s_xy": vec![0.0; N_GRID],
        "pairs": vec![1; N_GRID],
    }))
    .unwrap()
}

/// The fit points of a table `g` on the grid: x > 0 (what the run fits).
fn points(g: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let h = L / N_GRID as f64;
    (1..N_GRID).map(|k| (k as f64 * h, g[k])).unzip()
}

/// The mean of the blocks' g without block `b` (all of them for `None`).
fn mean_without(gs: &[Vec<f64>], b: Option<usize>) -> Vec<f64> {
    let kept: Vec<&Vec<f64>> = (0..gs.len())
        .filter(|&i| Some(i) != b)
        .map(|i| &gs[i])
        .collect();
    (0..N_GRID)
        .map(|k| kept.iter().map(|g| g[k]).sum::<f64>() / kept.len() as f64)
        .collect()
}

fn summary_of(gs: &[Vec<f64>]) -> Value {
    let blocks: Vec<LineAccumulator> = gs.iter().map(|g| accumulator(g)).collect();
    let mut pooled = LineAccumulator::new();
    for b in &blocks {
        pooled.merge(b).unwrap();
    }
    let fit = fit_with_jackknife(&pooled.result().unwrap(), &blocks, L);
    serde_json::to_value(&fit.summary).unwrap()
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is {:?}", v[key]))
}

fn range(v: &Value, key: &str) -> (f64, f64) {
    (v[key][0].as_f64().unwrap(), v[key][1].as_f64().unwrap())
}

/// The jackknife error of `q` over the leave-one-block-out refits.
fn jackknife<P: Copy>(
    gs: &[Vec<f64>],
    refit: impl Fn(&[f64], &[f64]) -> FitReport<P>,
    q: impl Fn(&P) -> f64,
) -> f64 {
    let est: Vec<f64> = (0..gs.len())
        .map(|b| {
            let (x, g) = points(&mean_without(gs, Some(b)));
            q(&refit(&x, &g).params)
        })
        .collect();
    jackknife_error(&est).unwrap()
}

/// Equal to 1e-6: the leave-one-out tables here and jam-corr's differ by
/// rounding (averages against sums minus a block), and each refit converges
/// to its optimum within the fit's tolerance.
fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 1e-6 * want.abs().max(1e-12),
        "{what}: {got} against {want}"
    );
}

/// A summary key and the fitted quantity whose jackknife error it holds.
type ErrorOf<P> = (&'static str, fn(&P) -> f64);

/// Each `(key, quantity)`: the summary's `key` is the jackknife of
/// `quantity` over the leave-one-block-out refits.
fn close_jackknife_errors<P: Copy>(
    s: &Value,
    gs: &[Vec<f64>],
    refit: impl Fn(&[f64], &[f64]) -> FitReport<P> + Copy,
    errors: &[ErrorOf<P>],
) {
    for &(key, q) in errors {
        close(f(s, key), jackknife(gs, refit, q), key);
    }
}

#[test]
fn exp2_errors_are_the_jackknife_of_the_leave_one_block_out_refits() {
    let gs = blocks_of(BLOCKS, &|x| exp2_model(x, &EXP2, L));
    let s = summary_of(&gs);
    assert_eq!(s["model"], "exp2", "{s}");
    assert_eq!(s["jackknife_blocks"], BLOCKS);
    assert_eq!(s["error_source"], "jackknife over blocks of frames");
    let r = range(&s, "range");
    let refit = |x: &[f64], g: &[f64]| fit_exp2(x, g, None, L, Some(r)).unwrap();
    // The central values are the fit of the pooled table on that range.
    let (x, g) = points(&mean_without(&gs, None));
    let central = refit(&x, &g).params;
    close(f(&s, "xi"), central.xi, "xi");
    close(f(&s, "ell"), central.ell, "ell");
    close(f(&s, "B_over_A"), central.b / central.a, "B/A");
    close_jackknife_errors(
        &s,
        &gs,
        refit,
        &[
            ("A_error", |p| p.a),
            ("xi_error", |p| p.xi),
            ("B_error", |p| p.b),
            ("ell_error", |p| p.ell),
            ("B_over_A_error", |p| p.b / p.a),
        ],
    );
    close(f(&s, "A"), central.a, "A");
    close(f(&s, "B"), central.b, "B");
    let pooled_fit = refit(&x, &g);
    assert_eq!(
        s["status"],
        serde_json::to_value(&pooled_fit.status).unwrap()
    );
    assert_eq!(s["non_quadratic"], !pooled_fit.status.is_ok());
    assert_eq!(s["start_converged"], true);
    assert!(s["systematic_source"].as_str().unwrap().contains("50 %"));
    // The start moved by -50 % and +50 % (end kept): the shifted values,
    // and the largest change among the shifted fits that count.
    let shifted: Vec<FitReport<Exp2Params>> = [0.5 * r.0, 1.5 * r.0]
        .iter()
        .map(|&s0| fit_exp2(&x, &g, None, L, Some((s0, r.1))).unwrap())
        .collect();
    type Quantity = fn(&Exp2Params) -> f64;
    let quantities: [(&str, &str, Quantity); 3] = [
        ("xi_shifted", "xi_systematic", |p| p.xi),
        ("ell_shifted", "ell_systematic", |p| p.ell),
        ("B_over_A_shifted", "B_over_A_systematic", |p| p.b / p.a),
    ];
    for (key, sys_key, q) in quantities {
        let values = s[key].as_array().unwrap();
        assert_eq!(values.len(), 2, "{key}");
        for (v, fit) in values.iter().zip(&shifted) {
            close(v.as_f64().unwrap(), q(&fit.params), key);
        }
        let sys = shifted
            .iter()
            .filter(|r| shifted_fit_counts(r))
            .map(|r| (q(&r.params) - q(&central)).abs())
            .fold(0.0_f64, f64::max);
        assert!(sys > 0.0, "{sys_key}");
        close(f(&s, sys_key), sys, sys_key);
    }
    // The paper's comparison, exp1 on its own range, with its own jackknife.
    let r1 = range(&s, "exp1_range");
    let refit1 = |x: &[f64], g: &[f64]| fit_exp1(x, g, None, L, Some(r1)).unwrap();
    close(f(&s, "xi_exp1"), refit1(&x, &g).params.xi, "exp1 xi");
    close(
        f(&s, "xi_exp1_error"),
        jackknife(&gs, refit1, |p| p.xi),
        "exp1 xi error",
    );
    // The errors are a few times SIGMA-sized, not zero or one.
    assert!(f(&s, "xi_error") > 1e-5 && f(&s, "xi_error") < 0.1);
}

#[test]
fn exp1_summary_holds_the_exp1_fit_its_errors_and_shifts() {
    // No negative term: exp2 is rejected and exp1 is the result.
    let truth = Exp1Params {
        a: 1.0,
        xi: 3.0,
        b_bar: 0.0,
    };
    let gs = blocks_of(BLOCKS, &|x| exp1_model(x, &truth, L));
    let s = summary_of(&gs);
    assert_eq!(s["model"], "exp1", "{s}");
    let r = range(&s, "range");
    assert_eq!(r.0, 2.0);
    let refit = |x: &[f64], g: &[f64]| fit_exp1(x, g, None, L, Some(r)).unwrap();
    let (x, g) = points(&mean_without(&gs, None));
    let central = refit(&x, &g);
    close(f(&s, "A"), central.params.a, "A");
    close(f(&s, "xi"), central.params.xi, "xi");
    close(f(&s, "Bbar"), central.params.b_bar, "Bbar");
    assert_eq!(s["status"], serde_json::to_value(&central.status).unwrap());
    // Why exp2 was not the result: its verdict, not empty.
    assert!(!s["exp2_status"].as_array().unwrap().is_empty(), "{s}");
    close_jackknife_errors(
        &s,
        &gs,
        refit,
        &[
            ("A_error", |p| p.a),
            ("xi_error", |p| p.xi),
            ("Bbar_error", |p| p.b_bar),
        ],
    );
    // The start 2 moved to 1 and 3 (end kept): the shifted values and the
    // largest change among those that count.
    let shifted: Vec<FitReport<Exp1Params>> = [1.0, 3.0]
        .iter()
        .map(|&s0| fit_exp1(&x, &g, None, L, Some((s0, r.1))).unwrap())
        .collect();
    let values = s["xi_shifted"].as_array().unwrap();
    assert_eq!(values.len(), 2);
    for (v, fit) in values.iter().zip(&shifted) {
        close(v.as_f64().unwrap(), fit.params.xi, "shifted xi");
    }
    let sys = shifted
        .iter()
        .filter(|r| shifted_fit_counts(r))
        .map(|r| (r.params.xi - central.params.xi).abs())
        .fold(0.0_f64, f64::max);
    assert!(sys > 0.0);
    close(f(&s, "xi_systematic"), sys, "xi systematic");
}

#[test]
fn blocks_without_frames_give_no_jackknife_error() {
    // One block holds every frame, two have none (a run still going): a
    // leave-one-out without the full block has no table, so no error can be
    // formed, while the fit itself is the full block's.
    let g = block_g(0, &|x| exp2_model(x, &EXP2, L));
    let blocks = vec![
        accumulator(&g),
        LineAccumulator::new(),
        LineAccumulator::new(),
    ];
    let fit = fit_with_jackknife(&accumulator(&g).result().unwrap(), &blocks, L);
    let s = serde_json::to_value(&fit.summary).unwrap();
    assert_eq!(s["model"], "exp2", "{s}");
    for key in [
        "A_error",
        "xi_error",
        "ell_error",
        "B_over_A_error",
        "xi_exp1_error",
    ] {
        assert!(s[key].is_null(), "{key}: {}", s[key]);
    }
    // Two full blocks are enough for a jackknife.
    let gs = blocks_of(2, &|x| exp2_model(x, &EXP2, L));
    let s = summary_of(&gs);
    assert_eq!(s["jackknife_blocks"], 2);
    let r = range(&s, "range");
    let refit = |x: &[f64], g: &[f64]| fit_exp2(x, g, None, L, Some(r)).unwrap();
    close(
        f(&s, "xi_error"),
        jackknife(&gs, refit, |p| p.xi),
        "xi error",
    );
    let r1 = range(&s, "exp1_range");
    let refit1 = |x: &[f64], g: &[f64]| fit_exp1(x, g, None, L, Some(r1)).unwrap();
    close(
        f(&s, "xi_exp1_error"),
        jackknife(&gs, refit1, |p| p.xi),
        "exp1 xi error",
    );
}

#[test]
fn a_table_too_short_to_fit_gives_the_message() {
    // Four grid boxes: three points, fewer than any model needs.
    let acc: LineAccumulator = serde_json::from_value(json!({
        "grid": [4, 8.0],
        "frames": 1,
        "occupied": 1,
        "sum_dv2": 2.0,
        "s_xx": [1.0, 0.5, 0.2, 0.5],
        "s_yy": [0.0, 0.0, 0.0, 0.0],
        "s_xy": [0.0, 0.0, 0.0, 0.0],
        "pairs": [1, 1, 1, 1],
    }))
    .unwrap();
    let fit = fit_with_jackknife(&acc.result().unwrap(), &[acc.clone(), acc], 8.0);
    let s = serde_json::to_value(&fit.summary).unwrap();
    let msg = s["error_message"].as_str().unwrap_or_else(|| panic!("{s}"));
    assert!(!msg.is_empty());
    assert!(s["model"].is_null());
}
