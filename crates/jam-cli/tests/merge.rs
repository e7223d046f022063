//! `jam merge OUT DIR...` end to end: two tiny replicas merge into a
//! `summary.json` with exit 0; a replica of another state point is refused
//! with exit 1 and one line naming the setting.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

fn jam(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jam"))
        .args(args)
        .output()
        .unwrap()
}

fn tiny_run(dir: &Path, extra: &[&str]) {
    let mut args = vec![
        "run",
        "--out",
        dir.to_str().unwrap(),
        "--n",
        "128",
        "--rate",
        "1e-2",
        "--strain",
        "0.4",
        "--transient",
        "0.1",
        "--corr-every",
        "0.02",
        "--checkpoint-every",
        "0.2",
        "--centres",
        "4",
        "--threads",
        "1",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let out = jam(&args);
    assert!(
        out.status.success(),
        "jam {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn merge_writes_a_summary_and_refuses_another_state_point_in_one_line() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name);
    let s = |p: &Path| p.to_str().unwrap().to_string();
    tiny_run(&dir("a"), &["--seed", "1"]);
    tiny_run(&dir("b"), &["--seed", "2"]);
    tiny_run(&dir("c"), &["--seed", "3", "--grid-h", "0.4"]);

    let out = jam(&["merge", &s(&dir("merged")), &s(&dir("b")), &s(&dir("a"))]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("results in"), "{stdout}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir("merged").join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["R"], 2);
    assert_eq!(summary["state"]["n"], 128);
    assert!(summary["state"]["L"].as_f64().unwrap() > 0.0);
    assert!(summary["p"]["mean"].as_f64().is_some());
    assert!(summary["p"]["error"].as_f64().is_some());
    // Replica order by seed, not by the command line.
    assert_eq!(summary["replica_dirs"][0], s(&dir("a")));
    for f in ["corr.csv", "windows.csv", "fit.json"] {
        assert!(dir("merged").join(f).exists(), "{f}");
    }
    // The printed summary is the file's.
    let printed: serde_json::Value =
        serde_json::from_str(stdout.rsplit_once("\nresults in").unwrap().0).unwrap();
    assert_eq!(printed, summary);

    let out = jam(&["merge", &s(&dir("bad")), &s(&dir("a")), &s(&dir("c"))]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    assert!(
        stderr.starts_with("jam: ") && stderr.contains("grid_h 0.5 vs 0.4"),
        "{stderr}"
    );
    assert!(!dir("bad").exists());
}
