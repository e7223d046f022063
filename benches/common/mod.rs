//! Sheared steady states for the benchmarks, cached on disk.
#![allow(clippy::unwrap_used, dead_code)]

use std::path::PathBuf;

use jam::core::{Bidisperse, Harmonic, LeesEdwardsBox, Particles, VerletList, XyzFrame};
use jam::integrate::{Heun, NoObserver, ShearDriver, ShearParams};

/// Packing fraction of every benchmark.
pub const PHI: f64 = 0.8433;
/// Shear rate of every benchmark.
pub const RATE: f64 = 1e-4;
/// Neighbour-list skin used by the benchmarks.
pub const SKIN: f64 = 0.3;

/// A sheared state at `n`: random start, 200 Heun steps at dt = 0.02 (the
/// random start's deep overlaps are unstable at dt = 0.2), strain 0.5 at
/// 1e-2, then 500 steps at 1e-4 (cached in `target/jam-bench-states/`). The
/// same recipe as `jam bench`.
pub fn sheared_state(n: usize) -> (Particles, LeesEdwardsBox) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/jam-bench-states");
    let path = dir.join(format!("sheared-{n}.xyz"));
    if let Ok(file) = std::fs::File::open(&path)
        && let Ok(mut frames) = jam::core::read_frames(std::io::BufReader::new(file))
        && let Some(f) = frames.pop()
    {
        return (f.particles, LeesEdwardsBox::new(f.length, f.strain));
    }
    let (p, bx) = Bidisperse::new(n, PHI).seed(1).build().unwrap();
    let mut d = ShearDriver::new(
        p,
        bx,
        ShearParams::new(1e-2).dt(0.02),
        Box::new(VerletList::new(Harmonic::default(), SKIN).unwrap()),
        Box::new(Heun::new()),
    )
    .unwrap();
    d.run_steps(200, 0, &mut NoObserver).unwrap();
    let bx = d.current_box();
    let mut d = ShearDriver::new(
        d.particles,
        bx,
        ShearParams::new(1e-2),
        Box::new(VerletList::new(Harmonic::default(), SKIN).unwrap()),
        Box::new(Heun::new()),
    )
    .unwrap();
    d.run_to_strain(0.5, 0, &mut NoObserver).unwrap();
    d.set_shear_rate(RATE).unwrap();
    d.run_steps(500, 0, &mut NoObserver).unwrap();
    let snap = d.snapshot();
    let frame = XyzFrame::new(snap.clone(), d.length, d.strain());
    std::fs::create_dir_all(&dir).unwrap();
    let mut out = std::io::BufWriter::new(std::fs::File::create(&path).unwrap());
    jam::core::write_frame(&mut out, &frame).unwrap();
    (snap, d.current_box())
}
