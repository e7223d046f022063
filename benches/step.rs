//! One force evaluation, one Euler step and one Heun step at N = 16384,
//! 65536, 262144,
//! phi = 0.8433, gammadot = 1e-4, dt = 0.2, in a sheared state.
//!
//!     cargo bench --bench step
//!
//! Throughput is reported in elements/s = particle-steps per second (per
//! force evaluation for the `forces` group). The sheared state is prepared
//! by shearing a random packing to strain 0.5 at gammadot = 1e-2 and then
//! 500 steps at 1e-4, and cached under `target/jam-bench-states/`. The
//! step benches run the step loop on the spinning pool, as `jam` does
//! (`VerletList::spin_pool`); set `RAYON_NUM_THREADS` to choose the threads.
//!
//! `custom_law`: a Heun step at N = 65536 with the built-in `Harmonic` and
//! with `MyHarmonic`, the copy that `examples/custom_pair_law.rs` defines
//! outside jam: a law written by a user runs at the built-in speed
//! (medians within 5 %; `cargo bench --bench step -- custom_law`).

#![allow(clippy::unwrap_used, missing_docs)]

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec2;
use jam::core::{ForceField, Harmonic, Request, StepHint, VerletList};
use jam::integrate::{NoObserver, ShearDriver, stepper_by_name};

mod common;

#[allow(dead_code)]
#[path = "../examples/custom_pair_law.rs"]
mod custom_pair_law;

fn forces(c: &mut Criterion) {
    let mut group = c.benchmark_group("forces");
    group.sample_size(20);
    for &n in &[16_384usize, 65_536, 262_144] {
        let (mut particles, bx) = common::sheared_state(n);
        let mut field = VerletList::new(Harmonic::default(), common::SKIN).unwrap();
        field
            .prepare(&mut particles, &bx, StepHint::default())
            .unwrap();
        let mut f = vec![DVec2::ZERO; n];
        let pos = particles.pos.clone();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| {
                field
                    .compute(&particles, black_box(&pos), &bx, Request::FORCES, &mut f)
                    .unwrap();
            })
        });
    }
    group.finish();
}

/// A Heun step driver at `n` with the pair law `law`, as `jam` runs it.
fn heun_driver<P: jam::core::PairLaw + 'static>(law: P, n: usize) -> ShearDriver {
    let (particles, bx) = common::sheared_state(n);
    let mut list = VerletList::new(law, common::SKIN).unwrap();
    list.spin_pool = true;
    ShearDriver::new(
        particles,
        bx,
        jam::integrate::ShearParams::new(common::RATE),
        Box::new(list),
        stepper_by_name("heun").unwrap(),
    )
    .unwrap()
}

fn custom_law(c: &mut Criterion) {
    let mut group = c.benchmark_group("custom_law");
    group.sample_size(20);
    let n = 65_536;
    group.throughput(Throughput::Elements(n as u64));
    let mut builtin = heun_driver(Harmonic::default(), n);
    let mut mine = heun_driver(custom_pair_law::MyHarmonic { k_e: 1.0 }, n);
    group.bench_function("harmonic", |b| {
        b.iter(|| builtin.run_steps(1, 0, &mut NoObserver).unwrap())
    });
    group.bench_function("my_harmonic", |b| {
        b.iter(|| mine.run_steps(1, 0, &mut NoObserver).unwrap())
    });
    group.finish();
}

fn steps(c: &mut Criterion, name: &str) {
    let mut group = c.benchmark_group(format!("{name}_step"));
    group.sample_size(10);
    for &n in &[16_384usize, 65_536, 262_144] {
        let (particles, bx) = common::sheared_state(n);
        // As the `jam` binary runs it: the step loop on the spinning pool
        // (as many threads as rayon's global pool).
        let mut list = VerletList::new(Harmonic::default(), common::SKIN).unwrap();
        list.spin_pool = true;
        let mut driver = ShearDriver::new(
            particles,
            bx,
            jam::integrate::ShearParams::new(common::RATE),
            Box::new(list),
            stepper_by_name(name).unwrap(),
        )
        .unwrap();
        group.throughput(Throughput::Elements(n as u64));
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |b, _| {
            b.iter(|| driver.run_steps(1, 0, &mut NoObserver).unwrap())
        });
    }
    group.finish();
}

fn euler_step(c: &mut Criterion) {
    steps(c, "euler");
}

fn heun_step(c: &mut Criterion) {
    steps(c, "heun");
}

criterion_group!(benches, forces, euler_step, heun_step, custom_law);
criterion_main!(benches);
