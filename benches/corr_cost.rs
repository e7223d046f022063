//! Cost of the correlation measurements per frame against one Heun step, in
//! the same run: line correlations (g_x, g_y, g, diagonals) and C_rot/C_div
//! with m = 32 window centres per side, at N = 65536 and 262144 in a sheared
//! state (phi = 0.8433, gammadot = 1e-4).
//!
//!     cargo bench --bench corr_cost
//!
//! Criterion prints the three times per N; their ratios are the figures of
//! merit (targets: line <= 20 Heun steps, windows <= 100 Heun steps).
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec2;
use jam::core::{ForceField, Harmonic, Request, StepHint, VerletList};
use jam::corr::{
    Centres, GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator,
    WindowSpec,
};
use jam::integrate::{Heun, NoObserver, ShearDriver};

mod common;

fn cost(c: &mut Criterion) {
    let mut group = c.benchmark_group("corr_cost");
    group.sample_size(10);
    for &n in &[65_536usize, 262_144] {
        let (mut particles, bx) = common::sheared_state(n);
        // dv of the sheared configuration.
        let mut field = VerletList::new(Harmonic::default(), common::SKIN).unwrap();
        field
            .prepare(&mut particles, &bx, StepHint::default())
            .unwrap();
        let mut dv = vec![DVec2::ZERO; n];
        let pos = particles.pos.clone();
        field
            .compute(&particles, &pos, &bx, Request::FORCES, &mut dv)
            .unwrap();
        let mut driver = ShearDriver::new(
            particles,
            bx,
            jam::integrate::ShearParams::new(common::RATE),
            Box::new(field),
            Box::new(Heun::new()),
        )
        .unwrap();
        group.bench_with_input(BenchmarkId::new("heun_step", n), &n, |b, _| {
            b.iter(|| driver.run_steps(1, 0, &mut NoObserver).unwrap())
        });
        let mut line = LineCorrelator::new(GridSpec::default().refine(jam::corr::MAX_GRID_N));
        group.bench_with_input(BenchmarkId::new("line_correlations", n), &n, |b, _| {
            b.iter(|| {
                let mut acc = LineAccumulator::new();
                line.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
                acc
            })
        });
        let mut windows = WindowCorrelator::new(WindowSpec {
            dr: 1.0,
            centres: Centres::Grid(32),
        })
        .unwrap();
        group.bench_with_input(BenchmarkId::new("windows_m32", n), &n, |b, _| {
            b.iter(|| {
                let mut acc = WindowAccumulator::new();
                windows.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
                acc
            })
        });
    }
    group.finish();
}

criterion_group!(benches, cost);
criterion_main!(benches);
