//! The steppers and the shear driver against analytic solutions, the
//! brute-force reference, and their own invariants.
#![allow(clippy::unwrap_used, clippy::needless_range_loop)]

use glam::DVec2;
use jam_core::{
    Bidisperse, BruteForce, ForceField, Harmonic, LeesEdwardsBox, Particles, Request, Species,
    VerletList,
};
use jam_integrate::{
    Euler, Frame, Heun, NoObserver, ObserverError, RunError, ShearDriver, ShearParams, Stepper,
};

fn driver(
    p: Particles,
    bx: LeesEdwardsBox,
    params: ShearParams,
    stepper: Box<dyn Stepper>,
) -> ShearDriver {
    ShearDriver::new(
        p,
        bx,
        params,
        Box::new(VerletList::new(Harmonic::default(), 0.3).unwrap()),
        stepper,
    )
    .unwrap()
}

fn single(pos: DVec2) -> Particles {
    Particles {
        pos: vec![pos],
        diameter: vec![1.0],
        species: vec![Species::Small],
        id: vec![0],
    }
}

#[test]
fn lone_particle_moves_with_the_affine_flow() {
    let l = 5.0;
    for stepper in [
        Box::new(Euler::new()) as Box<dyn Stepper>,
        Box::new(Heun::new()),
    ] {
        for rate in [1e-2, -3e-3, 0.0] {
            let y0 = 4.2;
            let mut d = driver(
                single(DVec2::new(1.0, y0)),
                LeesEdwardsBox::new(l, 0.0),
                ShearParams::new(rate),
                stepper.clone_box(),
            );
            d.run_steps(1000, 0, &mut NoObserver).unwrap();
            let t = d.time();
            let expect = jam_core::wrap_coordinate(1.0 + rate * (y0 - 0.5 * l) * t, l);
            let got = d.snapshot().pos[0];
            assert!(
                (got.x - expect).abs() < 1e-12,
                "rate {rate}: {} vs {expect}",
                got.x
            );
            assert_eq!(got.y, y0);
        }
    }
}

/// Lets the test build a fresh stepper of the same kind.
trait CloneBox {
    fn clone_box(&self) -> Box<dyn Stepper>;
}
impl CloneBox for Box<dyn Stepper> {
    fn clone_box(&self) -> Box<dyn Stepper> {
        jam_integrate::stepper_by_name(self.name()).unwrap()
    }
}

#[test]
fn particle_leaving_through_the_top_reenters_shifted() {
    let l = 6.0;
    let strain = 0.25; // delta = 1.5
    let mut d = driver(
        single(DVec2::new(2.0, l + 0.5)),
        LeesEdwardsBox::new(l, strain),
        ShearParams::new(0.0),
        Box::new(Euler::new()),
    );
    let p = d.snapshot().pos[0];
    assert!((p - DVec2::new(0.5, 0.5)).length() < 1e-12, "{p}");
    d.particles.pos[0] = DVec2::new(0.5, -0.25);
    let p = d.snapshot().pos[0];
    assert!((p - DVec2::new(2.0, l - 0.25)).length() < 1e-12, "{p}");
}

/// Two overlapping small disks relax as d - s(t) = (d - s0) exp(-2 t / d^2).
fn two_disk_error(stepper: Box<dyn Stepper>, dt: f64) -> f64 {
    let l = 5.0;
    let s0 = 0.6;
    let p = Particles {
        pos: vec![DVec2::new(2.0, 0.5 * l), DVec2::new(2.0 + s0, 0.5 * l)],
        diameter: vec![1.0, 1.0],
        species: vec![Species::Small; 2],
        id: vec![0, 1],
    };
    let mut d = ShearDriver::new(
        p,
        LeesEdwardsBox::new(l, 0.0),
        ShearParams::new(0.0).dt(dt),
        Box::new(BruteForce::new(Harmonic::default())),
        stepper,
    )
    .unwrap();
    let t_end = 1.0;
    d.run_steps((t_end / dt).round() as u64, 0, &mut NoObserver)
        .unwrap();
    let q = d.snapshot();
    let s = (q.pos[1] - q.pos[0]).length();
    let exact = 1.0 - (1.0 - s0) * (-2.0 * t_end).exp();
    (s - exact).abs()
}

#[test]
fn two_disks_relax_with_the_expected_orders() {
    for (name, order) in [("euler", 1.0), ("heun", 2.0)] {
        let dts = [0.1, 0.05, 0.025, 0.0125];
        let errs: Vec<f64> = dts
            .iter()
            .map(|&dt| two_disk_error(jam_integrate::stepper_by_name(name).unwrap(), dt))
            .collect();
        // Least-squares slope of log(err) against log(dt).
        let xs: Vec<f64> = dts.iter().map(|d| d.ln()).collect();
        let ys: Vec<f64> = errs.iter().map(|e| e.ln()).collect();
        let (mx, my) = (xs.iter().sum::<f64>() / 4.0, ys.iter().sum::<f64>() / 4.0);
        let slope = xs
            .iter()
            .zip(&ys)
            .map(|(x, y)| (x - mx) * (y - my))
            .sum::<f64>()
            / xs.iter().map(|x| (x - mx).powi(2)).sum::<f64>();
        assert!(
            (slope - order).abs() < 0.15,
            "{name}: slope {slope}, errors {errs:?}"
        );
    }
}

#[test]
fn strain_is_bookkept_from_the_step_count() {
    let (p, bx) = Bidisperse::new(16, 0.3).seed(1).build().unwrap();
    let rate = 1e-4;
    let mut d = driver(p, bx, ShearParams::new(rate), Box::new(Euler::new()));
    // Jump to just before step 10^7 and take the last steps for real.
    d.step = 10_000_000 - 100;
    d.run_steps(100, 0, &mut NoObserver).unwrap();
    assert_eq!(d.step, 10_000_000);
    let exact = 200.0; // 1e-4 * 0.2 * 1e7
    assert!(
        (d.strain() - exact).abs() <= 4.0 * f64::EPSILON * exact,
        "{}",
        d.strain()
    );
    // Accumulating instead would drift: the bookkeeping must not.
    let mut acc = 0.0f64;
    for _ in 0..10_000_000u64 {
        acc += rate * 0.2;
    }
    assert!((acc - exact).abs() > (d.strain() - exact).abs());
    // The offset follows the strain exactly.
    assert_eq!(
        d.current_box().lees_edwards_offset(),
        jam_core::offset_for_strain(d.length, d.strain())
    );
    assert_eq!(d.steps_to_strain(200.3).unwrap(), 15_000);
}

#[test]
fn steady_shear_has_finite_bounded_energy() {
    let (p, bx) = Bidisperse::new(1024, 0.8433).seed(5).build().unwrap();
    let mut d = driver(p, bx, ShearParams::new(1e-3), Box::new(Heun::new()));
    let mut energies = Vec::new();
    let mut obs = |f: &Frame<'_>| -> Result<(), ObserverError> {
        energies.push(f.sums.energy / f.particles.len() as f64);
        Ok(())
    };
    struct E<'a, F>(&'a mut F);
    impl<F: FnMut(&Frame<'_>) -> Result<(), ObserverError>> jam_integrate::Observer for E<'_, F> {
        fn request(&self) -> Request {
            Request {
                energy: true,
                ..Request::FORCES
            }
        }
        fn observe(&mut self, f: &Frame<'_>) -> Result<(), ObserverError> {
            (self.0)(f)
        }
    }
    d.run_to_strain(3.0, 500, &mut E(&mut obs)).unwrap();
    assert_eq!(energies.len(), 30);
    // Independent reference: the steady-state energy per particle of the
    // committed N = 4096 runs at the same phi and rate,
    // docs/rheology-4096.csv: E = 1.932e-4 +- 0.018e-4. Past the transient
    // (strain 0.5) every sample of this N = 1024 run must lie within a
    // factor 2 of it (instantaneous samples of a 4x smaller system scatter by
    // tens of percent, not by a factor 2; measured 1.58e-4 to 2.37e-4), and
    // their mean within 15 % (measured 1 %; 25 samples of a 1024-disk run).
    let reference = 1.932e-4;
    let steady = &energies[5..];
    for (k, e) in steady.iter().enumerate() {
        assert!(
            e.is_finite() && *e > 0.5 * reference && *e < 2.0 * reference,
            "sample {}: E = {e}, reference {reference}",
            k + 5
        );
    }
    let mean = steady.iter().sum::<f64>() / steady.len() as f64;
    assert!(
        (mean / reference - 1.0).abs() < 0.15,
        "mean E = {mean}, reference {reference}"
    );
    assert!(d.rebuilds() > 10);
}

#[test]
fn instability_is_detected_before_any_nan() {
    for name in ["euler", "heun"] {
        let (p, bx) = Bidisperse::new(256, 0.9).seed(2).build().unwrap();
        let mut d = driver(
            p,
            bx,
            ShearParams::new(1e-3).dt(2.5),
            jam_integrate::stepper_by_name(name).unwrap(),
        );
        let err = d.run_steps(10_000, 0, &mut NoObserver).unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, RunError::Unstable { .. }), "{name}: {msg}");
        assert!(msg.contains("smaller dt") && msg.contains("step "), "{msg}");
        assert!(d.particles.pos.iter().all(|p| p.is_finite()));
    }
}

#[test]
fn bad_parameters_are_rejected() {
    let (p, bx) = Bidisperse::new(64, 0.8).build().unwrap();
    for params in [
        ShearParams::new(f64::NAN),
        ShearParams::new(1e-3).dt(0.0),
        ShearParams::new(1e-3).dt(-0.1),
        ShearParams::new(1e-3).dt(f64::INFINITY),
    ] {
        let r = ShearDriver::new(
            p.clone(),
            bx,
            params,
            Box::new(BruteForce::new(Harmonic::default())),
            Box::new(Euler::new()),
        );
        assert!(matches!(r, Err(RunError::InvalidParameter { .. })));
    }
    let d = driver(p, bx, ShearParams::new(0.0), Box::new(Euler::new()));
    assert!(d.steps_to_strain(1.0).is_err());
}

/// The fast path stays equal to the brute force over a long sheared run
/// (many rebuilds, strain wraps).
#[test]
fn verlet_list_stays_exact_over_a_long_run() {
    let (p, bx) = Bidisperse::new(256, 0.8433).seed(9).build().unwrap();
    let mut d = driver(p, bx, ShearParams::new(2e-2), Box::new(Heun::new()));
    let mut reference = BruteForce::new(Harmonic::default());
    let mut checks = 0;
    let mut check = |f: &Frame<'_>| -> Result<(), ObserverError> {
        let mut g = vec![DVec2::ZERO; f.particles.len()];
        reference.compute(f.particles, f.positions, &f.bx, Request::FORCES, &mut g)?;
        let diff = f
            .forces
            .iter()
            .zip(&g)
            .map(|(a, b)| (*a - *b).length())
            .fold(0.0, f64::max);
        assert!(diff < 1e-12, "strain {}: |F - F_ref| = {diff}", f.strain);
        checks += 1;
        Ok(())
    };
    d.run_to_strain(2.5, 20, &mut check).unwrap();
    assert!(
        checks >= 30 && d.rebuilds() > 20,
        "{checks} checks, {} rebuilds",
        d.rebuilds()
    );
}

/// 1, 2 and 3 threads give the same bits.
#[test]
fn trajectories_do_not_depend_on_thread_count() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (p, bx) = Bidisperse::new(3000, 0.8433).seed(4).build().unwrap();
            let mut d = driver(p, bx, ShearParams::new(1e-3), Box::new(Heun::new()));
            d.run_steps(2000, 0, &mut NoObserver).unwrap();
            d.snapshot()
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

/// A driver rebuilt from scratch at step k with `restore` (and the step
/// count and look-ahead) follows the uninterrupted run bit for bit, for
/// every k tried, with many neighbour rebuilds in between; without
/// `restore` (a fresh build) it does not.
#[test]
fn restore_continues_bit_for_bit_from_any_step() {
    let (p0, bx0) = Bidisperse::new(400, 0.8433).seed(11).build().unwrap();
    let params = ShearParams::new(1e-2);
    let mut whole = driver(p0.clone(), bx0, params, Box::new(Heun::new()));
    whole.run_steps(1500, 0, &mut NoObserver).unwrap();
    let mut fresh_differs = false;
    for k in [1u64, 333, 777, 1001] {
        let mut first = driver(p0.clone(), bx0, params, Box::new(Heun::new()));
        first.run_steps(k, 0, &mut NoObserver).unwrap();
        let state = first.restart_state().unwrap();
        let resume = |with_state: bool| {
            // What a checkpoint keeps: the snapshot (id order), the step
            // count, the look-ahead, and the restart state.
            let mut d = driver(first.snapshot(), bx0, params, Box::new(Heun::new()));
            d.step = k;
            d.set_last_displacement(first.last_displacement());
            if with_state {
                d.restore(&state).unwrap();
            }
            d.run_steps(1500 - k, 0, &mut NoObserver).unwrap();
            d.snapshot()
        };
        assert_eq!(resume(true), whole.snapshot(), "restart at step {k}");
        fresh_differs |= resume(false) != whole.snapshot();
    }
    assert!(whole.rebuilds() > 10, "{} rebuilds", whole.rebuilds());
    assert!(
        fresh_differs,
        "a fresh build gave the same bits: the test shows nothing"
    );
}

#[test]
fn restore_rejects_a_state_of_the_wrong_size() {
    let (p, bx) = Bidisperse::new(64, 0.8433).seed(2).build().unwrap();
    let mut d = driver(p, bx, ShearParams::new(1e-2), Box::new(Euler::new()));
    d.run_steps(10, 0, &mut NoObserver).unwrap();
    let mut state = d.restart_state().unwrap();
    state.positions.pop();
    assert!(matches!(
        d.restore(&state),
        Err(RunError::InvalidParameter { .. })
    ));
    let mut state = d.restart_state().unwrap();
    state.build.positions[3].x = f64::NAN;
    assert!(d.restore(&state).is_err());
}

/// A field that forwards to a Verlet list, optionally without its fused
/// `compute_then_update` (the steppers then get the trait's default:
/// evaluate, then update in blocks) or without the hint's displacement
/// bound (so `prepare` scans every step); it publishes the list's scan count.
struct Wrapped {
    list: VerletList<Harmonic>,
    fused: bool,
    bound: bool,
    scans: std::sync::Arc<std::sync::atomic::AtomicU64>,
}

impl Wrapped {
    fn new(fused: bool, bound: bool) -> Self {
        Self {
            list: VerletList::new(Harmonic::default(), 0.3).unwrap(),
            fused,
            bound,
            scans: Default::default(),
        }
    }
}

impl ForceField for Wrapped {
    fn prepare(
        &mut self,
        particles: &mut Particles,
        bx: &LeesEdwardsBox,
        mut hint: jam_core::StepHint,
    ) -> Result<(), jam_core::CoreError> {
        if !self.bound {
            hint.moved_since_prepare = None;
        }
        let r = self.list.prepare(particles, bx, hint);
        self.scans.store(
            self.list.displacement_scans(),
            std::sync::atomic::Ordering::Relaxed,
        );
        r
    }
    fn invalidate(&mut self) {
        self.list.invalidate();
    }
    fn compute(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        request: Request,
        forces: &mut [DVec2],
    ) -> Result<jam_core::PairSums, jam_core::ForceError> {
        self.list.compute(particles, pos, bx, request, forces)
    }
    fn compute_then_update(
        &mut self,
        particles: &Particles,
        pos: &[DVec2],
        bx: &LeesEdwardsBox,
        forces: &mut [DVec2],
        out: &mut [DVec2],
        update: &dyn jam_core::BlockUpdate,
    ) -> Result<f64, jam_core::ForceError> {
        if self.fused {
            self.list
                .compute_then_update(particles, pos, bx, forces, out, update)
        } else {
            self.compute(particles, pos, bx, Request::FORCES, forces)?;
            Ok(jam_core::update_blocks(
                jam_core::UPDATE_BLOCK,
                forces,
                out,
                update,
            ))
        }
    }
    fn rebuilds(&self) -> u64 {
        self.list.rebuilds()
    }
}

/// The Verlet list runs the Euler update inside its force loop (chunks of
/// 512); the trait's default runs it afterwards (blocks of 2048). Both
/// must give the same bits, for Euler and for Heun (whose predictor is
/// the fused Euler update), over a sheared run with rebuilds.
#[test]
fn fused_update_equals_the_default_bit_for_bit() {
    for stepper in ["euler", "heun"] {
        let run = |fused: bool| {
            let (p, bx) = Bidisperse::new(3000, 0.8433).seed(7).build().unwrap();
            let field: Box<dyn ForceField> = if fused {
                Box::new(VerletList::new(Harmonic::default(), 0.3).unwrap())
            } else {
                Box::new(Wrapped::new(false, true))
            };
            let mut d = ShearDriver::new(
                p,
                bx,
                ShearParams::new(1e-3),
                field,
                jam_integrate::stepper_by_name(stepper).unwrap(),
            )
            .unwrap();
            d.run_steps(1500, 0, &mut NoObserver).unwrap();
            assert!(d.rebuilds() > 3, "the run must cross rebuilds");
            d.snapshot()
        };
        let fused = run(true);
        assert_eq!(fused, run(false), "{stepper}");
    }
}

/// `prepare` skips its displacement scan when the last exact measurement
/// plus the step's reported flow displacement stays inside the skin. The
/// bound must never change a rebuild decision: the same bits as a list that
/// scans at every step, for Euler and Heun, over a run with many rebuilds
/// and observations in between (which prepare too). It must also skip most
/// scans, or it is not doing its job.
#[test]
fn displacement_bound_skips_scans_and_keeps_the_bits() {
    for stepper in ["euler", "heun"] {
        let run = |bound: bool| {
            let (p, bx) = Bidisperse::new(3000, 0.8433).seed(11).build().unwrap();
            let field = Wrapped::new(true, bound);
            let scans = field.scans.clone();
            let mut d = ShearDriver::new(
                p,
                bx,
                ShearParams::new(1e-3),
                Box::new(field),
                jam_integrate::stepper_by_name(stepper).unwrap(),
            )
            .unwrap();
            let mut seen = 0;
            let mut observer = |_: &jam_integrate::Frame<'_>| {
                seen += 1;
                Ok(())
            };
            d.run_steps(3000, 250, &mut observer).unwrap();
            assert_eq!(seen, 12);
            assert!(d.rebuilds() > 5, "the run must cross rebuilds");
            let scans = scans.load(std::sync::atomic::Ordering::Relaxed);
            (d.snapshot(), d.rebuilds(), scans)
        };
        let (bits, rebuilds, scans) = run(true);
        let (bits_full, rebuilds_full, scans_full) = run(false);
        assert!(
            bits == bits_full,
            "{stepper}: the bound changed the trajectory"
        );
        assert_eq!(rebuilds, rebuilds_full, "{stepper}");
        assert!(scans_full >= 3000, "{stepper}: {scans_full} scans");
        assert!(
            scans * 4 < scans_full,
            "{stepper}: {scans} scans with the bound, {scans_full} without"
        );
    }
}
