//! Per-frame cost of the line correlations and of `C_rot`/`C_div` (m = 32)
//! at N = 65536 and 262144 (`cargo bench -p jam-corr --bench corr`).
#![allow(missing_docs, clippy::unwrap_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use jam_core::LeesEdwardsBox;
use jam_corr::{
    GridSpec, LineAccumulator, LineCorrelator, WindowAccumulator, WindowCorrelator, WindowSpec,
};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("corr");
    group.sample_size(10);
    for &n in &[65536usize, 262144] {
        let (pos, dv, length) = common::jammed_like(n, 7);
        let bx = LeesEdwardsBox::new(length, 0.37);
        let mut line = LineCorrelator::new(GridSpec::default());
        let mut acc = LineAccumulator::new();
        line.add_frame(&mut acc, &pos, &dv, &bx).unwrap();
        group.bench_with_input(BenchmarkId::new("line", n), &n, |b, _| {
            b.iter(|| line.add_frame(&mut acc, &pos, &dv, &bx).unwrap())
        });
        let mut win = WindowCorrelator::new(WindowSpec::default()).unwrap();
        let mut wacc = WindowAccumulator::new();
        group.bench_with_input(BenchmarkId::new("window_m32", n), &n, |b, _| {
            b.iter(|| win.add_frame(&mut wacc, &pos, &dv, &bx).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
