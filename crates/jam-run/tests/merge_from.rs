//! Two small gaps closed: `jam merge` merges the registered observables
//! like the statics (and refuses replicas with different ones), and a run
//! `from` a file records the file's particle count as `n`, whatever the
//! configuration said.

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use jam_integrate::{Frame, ObserverError};
use jam_run::{Observable, Run, RunConfig, Summary};

struct MeanForce;

impl Observable for MeanForce {
    fn name(&self) -> &str {
        "mean_force"
    }
    fn measure(&mut self, f: &Frame<'_>) -> Result<f64, ObserverError> {
        Ok(f.forces.iter().map(|x| x.length()).sum::<f64>() / f.forces.len() as f64)
    }
}

fn config(seed: u64) -> RunConfig {
    RunConfig {
        n: 128,
        rate: 1e-2,
        seed,
        transient: 0.1,
        strain: 0.5,
        sample_every: 0.01,
        corr_every: 0.02,
        window_every: Some(0.1),
        checkpoint_every: 0.1,
        centres: 4,
        ..RunConfig::default()
    }
}

#[test]
fn a_merge_merges_the_registered_observables_and_refuses_different_ones() {
    let tmp = tempfile::tempdir().unwrap();
    let dirs: Vec<_> = (1..=3)
        .map(|s| tmp.path().join(format!("seed-{s}")))
        .collect();
    let summaries: Vec<Summary> = dirs
        .iter()
        .zip(1..)
        .map(|(d, s)| Run::new(config(s), d).observe(MeanForce).start().unwrap())
        .collect();
    let merged = jam_run::merge::merge(&dirs, &tmp.path().join("merged")).unwrap();
    let m = &merged.observables["mean_force"];
    let means: Vec<f64> = summaries
        .iter()
        .map(|s| s.observables["mean_force"].mean.unwrap())
        .collect();
    assert_eq!(m.replica_means, means);
    let counts: Vec<f64> = summaries.iter().map(|s| s.samples as f64).collect();
    let want =
        means.iter().zip(&counts).map(|(m, n)| m * n).sum::<f64>() / counts.iter().sum::<f64>();
    assert!(
        (m.mean.unwrap() - want).abs() <= 1e-15 * want.abs(),
        "{m:?}"
    );
    assert!(m.error.unwrap() > 0.0);
    assert_eq!(
        m.samples,
        summaries.iter().map(|s| s.samples).sum::<usize>()
    );
    let text = std::fs::read_to_string(tmp.path().join("merged/summary.json")).unwrap();
    assert!(text.contains("\"mean_force\""));

    // A replica without the observable is refused in one line.
    let plain = tmp.path().join("plain");
    Run::new(config(4), &plain).start().unwrap();
    let e = jam_run::merge::merge(&[dirs[0].clone(), plain], &tmp.path().join("m2")).unwrap_err();
    let e = e.to_string();
    assert!(
        e.contains("different observables ([mean_force] vs [])"),
        "{e}"
    );
    assert_eq!(e.lines().count(), 1);
}

#[test]
fn a_run_from_a_file_records_the_files_particle_count() {
    let tmp = tempfile::tempdir().unwrap();
    let parent = tmp.path().join("parent");
    Run::new(config(1), &parent).start().unwrap();
    let child = tmp.path().join("child");
    let from = RunConfig {
        n: 4096, // wrong on purpose: the file holds 128
        from: Some(parent.join("checkpoint.xyz").display().to_string()),
        ..config(1)
    };
    let s = Run::new(from.clone(), &child).start().unwrap();
    assert_eq!(s.n, 128);
    let run: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(child.join("run.json")).unwrap()).unwrap();
    assert_eq!(run["config"]["n"], 128);
    // Asking again with the same (wrong) n finds the finished run, not "other parameters".
    assert_eq!(Run::new(from, &child).start_or_resume().unwrap().n, 128);
}
