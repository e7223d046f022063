//! The run as a library: a custom pair law and a registered observable in
//! a checkpointed run. A stop and resume gives the uninterrupted run's
//! bits (observable series included); the observable's values agree with
//! the same quantity recomputed from the frames' velocities; a resume with
//! another law or other observables is refused.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use jam_core::{PairLaw, read_frames};
use jam_integrate::{Frame, ObserverError};
use jam_run::{Observable, Run, RunConfig, RunError, Summary};

#[derive(Clone)]
struct Hertz;

impl PairLaw for Hertz {
    fn cutoff(&self, d: f64) -> f64 {
        d
    }
    fn force(&self, r: f64, d: f64) -> f64 {
        (1.0 - r / d).powf(1.5) / d
    }
    fn energy(&self, r: f64, d: f64) -> f64 {
        0.4 * (1.0 - r / d).powf(2.5)
    }
}

struct MeanNonaffineSpeed;

impl Observable for MeanNonaffineSpeed {
    fn name(&self) -> &str {
        "speed"
    }
    fn measure(&mut self, f: &Frame<'_>) -> Result<f64, ObserverError> {
        let n = f.forces.len() as f64;
        Ok(f.forces.iter().map(|x| x.length()).sum::<f64>() / (f.k_d * n))
    }
}

fn config() -> RunConfig {
    RunConfig {
        n: 128,
        rate: 1e-2,
        transient: 0.1,
        strain: 0.3,
        sample_every: 0.02,
        frames_every: 0.02,
        corr_every: 0.02,
        window_every: Some(0.1),
        checkpoint_every: 0.05,
        ..RunConfig::default()
    }
}

fn run(dir: &std::path::Path) -> Run<Hertz> {
    Run::new(config(), dir)
        .with_law(Hertz)
        .observe(MeanNonaffineSpeed)
}

fn read(dir: &std::path::Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

#[test]
fn a_custom_law_and_observable_resume_bit_for_bit() {
    let whole = tempfile::tempdir().unwrap();
    let s_whole: Summary = run(whole.path()).start().unwrap();
    let parts = tempfile::tempdir().unwrap();
    let mut first = run(parts.path());
    first.options.stop_after = Some(80); // between checkpoints, after the transient
    assert!(matches!(
        first.start(),
        Err(RunError::Stopped { step: 80, .. })
    ));
    let s_parts = run(parts.path()).start_or_resume().unwrap();
    for file in [
        "timeseries.csv",
        "observables.csv",
        "corr.csv",
        "checkpoint.xyz",
    ] {
        assert_eq!(read(whole.path(), file), read(parts.path(), file), "{file}");
    }
    assert_eq!(s_whole, s_parts);
    // summary.json reads back as the typed summary the run returned.
    let back: Summary = serde_json::from_str(&read(whole.path(), "summary.json")).unwrap();
    assert_eq!(
        serde_json::to_value(&back).unwrap(),
        serde_json::to_value(&s_whole).unwrap()
    );
    let speed = &s_whole.observables["speed"];
    assert_eq!(speed.samples, Some(s_whole.samples));
    assert!(read(whole.path(), "run.json").contains("library::Hertz"));
}

/// `<|dv_i|>` from the frames written at the sample steps: `dv = v - u(y)`
/// with the affine flow `u = rate (y - L/2) e_x` (docs/model.md, "Lees–Edwards").
#[test]
fn the_observable_agrees_with_the_frames_velocities() {
    let dir = tempfile::tempdir().unwrap();
    run(dir.path()).start().unwrap();
    let c = config();
    let frames = read_frames(std::io::BufReader::new(
        std::fs::File::open(dir.path().join("frames.xyz")).unwrap(),
    ))
    .unwrap();
    let csv = read(dir.path(), "observables.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("step,strain,speed"));
    let rows: Vec<(u64, f64)> = lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            (v[0].parse().unwrap(), v[2].parse().unwrap())
        })
        .collect();
    assert_eq!(rows.len(), 10, "samples after the transient");
    let mut checked = 0;
    for (step, speed) in &rows {
        let f = frames
            .iter()
            .find(|f| f.step == *step)
            .expect("a frame at each sample");
        let v = f.velocity.as_ref().unwrap();
        let l = f.length;
        let mean = f
            .particles
            .pos
            .iter()
            .zip(v)
            .map(|(p, v)| {
                let y = p.y.rem_euclid(l);
                (glam::DVec2::new(v.x - c.rate * (y - 0.5 * l), v.y)).length()
            })
            .sum::<f64>()
            / f.particles.len() as f64;
        // The frames are written with 17 significant digits.
        assert!(
            (mean - speed).abs() <= 1e-9 * speed.abs(),
            "step {step}: {mean} vs {speed}"
        );
        checked += 1;
    }
    assert_eq!(checked, 10);
}

#[test]
fn a_resume_with_another_law_or_other_observables_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut first = run(dir.path());
    first.options.stop_after = Some(60);
    assert!(matches!(first.start(), Err(RunError::Stopped { .. })));
    let err = Run::new(config(), dir.path())
        .observe(MeanNonaffineSpeed)
        .resume()
        .unwrap_err()
        .to_string();
    assert!(err.contains("pair law") && err.contains("Hertz"), "{err}");
    let err = Run::new(config(), dir.path())
        .with_law(Hertz)
        .resume()
        .unwrap_err()
        .to_string();
    assert!(err.contains("observables [speed]"), "{err}");
    let other = RunConfig {
        seed: 9,
        ..config()
    };
    let err = Run::new(other, dir.path())
        .with_law(Hertz)
        .observe(MeanNonaffineSpeed)
        .start_or_resume()
        .unwrap_err()
        .to_string();
    assert!(err.contains("other parameters"), "{err}");
}
