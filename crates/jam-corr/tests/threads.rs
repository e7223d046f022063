//! The same bits for any number of threads.
#![allow(clippy::unwrap_used)]

mod common;

use jam_core::LeesEdwardsBox;
use jam_corr::{Centres, GridSpec, WindowSpec, line_correlations, window_correlations};

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let (pos, dv, length) = common::jammed_like(3000, 13);
    let bx = LeesEdwardsBox::new(length, 0.42);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let w = window_correlations(
                &pos,
                &dv,
                &bx,
                WindowSpec {
                    dr: 1.0,
                    centres: Centres::Grid(20),
                },
            )
            .unwrap();
            let l = line_correlations(&pos, &dv, &bx, GridSpec::default()).unwrap();
            (w, l)
        })
    };
    let (w1, l1) = run(1);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for threads in [2, 3, 7] {
        let (w, l) = run(threads);
        assert_eq!(bits(&w1.c_rot), bits(&w.c_rot));
        assert_eq!(bits(&w1.c_div), bits(&w.c_div));
        assert_eq!(w1.windows, w.windows);
        assert_eq!(bits(&l1.g), bits(&l.g));
    }
    // Sanity: the accumulators are not trivially empty.
    assert!(w1.windows[0] > 100 && w1.windows[1..].iter().all(|&w| w == 400));
    assert!(l1.pairs[1] > 0);
}

#[test]
fn correlators_and_accumulators_can_move_between_threads() {
    fn send_sync<T: Send + Sync>() {}
    fn send<T: Send>() {}
    send::<jam_corr::LineCorrelator>();
    send::<jam_corr::WindowCorrelator>();
    send_sync::<jam_corr::LineAccumulator>();
    send_sync::<jam_corr::WindowAccumulator>();
    send_sync::<jam_corr::CorrError>();
}
