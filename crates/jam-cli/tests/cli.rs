//! End-to-end tests of the `jam` binary.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

fn jam() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jam"))
}

fn run_ok(args: &[&str]) -> Output {
    let out = jam().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "jam {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

const SMALL: [&str; 11] = [
    "--n",
    "256",
    "--strain",
    "2",
    "--transient",
    "0.5",
    "--quiet",
    "--checkpoint-every",
    "0.5",
    "--centres",
    "4",
];

/// `jam run --out DIR` with the small run's options ([`SMALL`]) and `extra`.
fn small_args<'a>(dir: &'a Path, extra: &[&'a str]) -> Vec<&'a str> {
    let mut args = vec!["run", "--out", dir.to_str().unwrap()];
    args.extend_from_slice(&SMALL);
    args.extend_from_slice(extra);
    args
}

fn small_run(dir: &Path, extra: &[&str]) -> Output {
    run_ok(&small_args(dir, extra))
}

/// The small run in `dir`, stopped by `--stop-after STEP`: it exits 1.
fn small_run_stopped(dir: &Path, step: &str) -> Output {
    let out = jam()
        .args(small_args(dir, &["--stop-after", step]))
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// A scratch directory with the small run done uninterrupted in its `a`:
/// the bits that the interrupted runs beside it must end with.
fn uninterrupted_small_run() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    small_run(&a, &[]);
    (tmp, a)
}

/// `jam run --resume DIR --quiet`, to be run.
fn resume_command(dir: &Path) -> Command {
    let mut cmd = jam();
    cmd.args(["run", "--resume", dir.to_str().unwrap(), "--quiet"]);
    cmd
}

/// Resume the run in `dir` to its end.
fn resume_ok(dir: &Path) -> Output {
    run_ok(&["run", "--resume", dir.to_str().unwrap(), "--quiet"])
}

/// Resume the run in `dir` to its end: it ends with the bits of the
/// uninterrupted run in `uninterrupted` ([`same_results`]).
fn resume_equals(uninterrupted: &Path, dir: &Path) {
    resume_ok(dir);
    same_results(uninterrupted, dir);
}

/// A failure as `jam` reports one: exit 1 and one line on stderr that
/// holds each of `needles`.
fn assert_one_line_failure(code: Option<i32>, err: &str, needles: &[&str]) {
    assert_eq!(code, Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for needle in needles {
        assert!(err.contains(needle), "no {needle:?} in {err}");
    }
}

/// [`assert_one_line_failure`] of a finished `jam`.
fn one_line_failure(out: &Output, needles: &[&str]) {
    assert_one_line_failure(
        out.status.code(),
        &String::from_utf8_lossy(&out.stderr),
        needles,
    );
}

fn csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// How long a test waits for an event of a `jam` process (a hook point
/// reached, the process's exit) before it fails. Every event here comes
/// within seconds to a minute; only a hung or lost process reaches this.
const EVENT_TIMEOUT: Duration = Duration::from_secs(900);

/// A `jam` process driven by the fault hooks of the test build
/// (`crates/jam-run/src/hooks.rs`, feature `fault-hooks`): at each armed
/// point it creates `HOOKS/POINT.reached` and waits until the test creates
/// `HOOKS/POINT.go`. Killed on drop, so a failing test leaves no process
/// behind.
struct Hooked {
    child: Child,
    hooks: PathBuf,
    stderr: PathBuf,
}

impl Hooked {
    /// `jam ARGS` with the points `points` armed and `env` set; its hook
    /// files and its stderr go to a fresh directory under `scratch`.
    fn spawn<S: AsRef<OsStr>>(
        scratch: &Path,
        args: &[S],
        points: &[&str],
        env: &[(&str, &str)],
    ) -> Self {
        static SESSION: AtomicUsize = AtomicUsize::new(0);
        let k = SESSION.fetch_add(1, Ordering::Relaxed);
        let hooks = scratch.join(format!("hooks-{k}"));
        std::fs::create_dir_all(&hooks).unwrap();
        let stderr = hooks.join("stderr");
        let mut cmd = jam();
        cmd.args(args)
            .env("JAM_TEST_HOOK_DIR", &hooks)
            .env("JAM_TEST_HOOKS", points.join(","))
            .stderr(Stdio::from(std::fs::File::create(&stderr).unwrap()));
        for (k, v) in env {
            cmd.env(k, v);
        }
        Self {
            child: cmd.spawn().unwrap(),
            hooks,
            stderr,
        }
    }

    fn stderr(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }

    /// Wait until the process is waiting at `point`; fail if it exits
    /// first or hangs.
    fn wait_reached(&mut self, point: &str) {
        let file = self.hooks.join(format!("{point}.reached"));
        let t0 = Instant::now();
        while !file.exists() {
            if let Some(status) = self.child.try_wait().unwrap() {
                panic!(
                    "jam exited ({status}) before reaching the hook point {point}: {}",
                    self.stderr()
                );
            }
            assert!(
                t0.elapsed() < EVENT_TIMEOUT,
                "jam did not reach the hook point {point} in {EVENT_TIMEOUT:?}: hung?"
            );
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Let the process go on from `point`; with `stop`, only once its stop
    /// flag is raised (so a SIGTERM sent before lands at this point).
    fn release(&self, point: &str, stop: bool) {
        // Written, then renamed: the process never reads a partial word.
        let tmp = self.hooks.join(format!("{point}.go.tmp"));
        std::fs::write(&tmp, if stop { "stop" } else { "" }).unwrap();
        std::fs::rename(&tmp, self.hooks.join(format!("{point}.go"))).unwrap();
    }

    /// SIGTERM while the process waits at `point`: the stop lands there.
    fn sigterm_at(&mut self, point: &str) {
        self.wait_reached(point);
        let status = Command::new("kill")
            .args(["-TERM", &self.child.id().to_string()])
            .status()
            .unwrap();
        assert!(status.success());
        self.release(point, true);
    }

    /// SIGKILL while the process waits at `point`.
    fn kill_at(&mut self, point: &str) {
        self.wait_reached(point);
        self.child.kill().unwrap();
        self.child.wait().unwrap();
    }

    /// Wait for the exit (bounded); the status and stderr.
    fn finish(&mut self) -> (ExitStatus, String) {
        let t0 = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return (status, self.stderr());
            }
            assert!(
                t0.elapsed() < EVENT_TIMEOUT,
                "jam did not exit in {EVENT_TIMEOUT:?}: hung?"
            );
            std::thread::sleep(Duration::from_millis(2));
        }
    }
}

impl Drop for Hooked {
    fn drop(&mut self) {
        if self.child.try_wait().ok().flatten().is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

#[test]
fn tiny_run_writes_every_file_with_finite_values() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    small_run(&dir, &["--frames-every", "0.5"]);
    for f in [
        "run.json",
        "summary.json",
        "timeseries.csv",
        "corr.csv",
        "windows.csv",
        "fit.json",
        "frames.xyz",
        "checkpoint.xyz",
        "checkpoint.json",
        "g.svg",
        "gxgy.svg",
        "windows.svg",
        "pressure.svg",
        "energy.svg",
    ] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    let (h, rows) = csv(&dir.join("timeseries.csv"));
    assert_eq!(
        h.join(","),
        "step,strain,time,E,p,P_xx,P_yy,P_xy,sigma,z,z_nr,rattlers"
    );
    assert_eq!(rows.len(), 150);
    for r in &rows {
        for v in r {
            assert!(v.parse::<f64>().unwrap().is_finite());
        }
    }
    let (h, rows) = csv(&dir.join("corr.csv"));
    assert_eq!(h.join(","), "x,g_x,g_y,g,c_ne_se,c_se_ne,pairs");
    assert!(rows.len() > 20);
    for r in &rows {
        for v in r {
            assert!(v.parse::<f64>().unwrap().is_finite(), "corr value {v}");
        }
        // The two diagonal correlations add up to g.
        let (g, a, b): (f64, f64, f64) = (
            r[3].parse().unwrap(),
            r[4].parse().unwrap(),
            r[5].parse().unwrap(),
        );
        assert!((a + b - g).abs() < 1e-9);
    }
    let (h, rows) = csv(&dir.join("windows.csv"));
    assert_eq!(h[..4].join(","), "r,c_rot,c_div,c_rot_over_c_div");
    assert!(!rows.is_empty());
    let s = json(&dir.join("summary.json"));
    for k in [
        "E",
        "p",
        "sigma",
        "z",
        "z_nr",
        "p_over_rate",
        "sigma_over_rate",
    ] {
        assert!(s[k]["mean"].as_f64().unwrap().is_finite(), "{k}");
        assert!(s[k]["error"].as_f64().unwrap() >= 0.0, "{k}");
    }
    assert!(s["sigma"]["mean"].as_f64().unwrap() > 0.0);
    assert!(s["fit"]["model"].is_string());
    assert!(s["fit"]["xi"].as_f64().unwrap() > 0.0);
    let r = json(&dir.join("run.json"));
    assert_eq!(r["config"]["n"], 256);
    assert!(r["timing"]["particle_steps_per_s"].as_f64().unwrap() > 0.0);
}

fn same_results(a: &Path, b: &Path) {
    for f in [
        "checkpoint.xyz",
        "summary.json",
        "corr.csv",
        "windows.csv",
        "timeseries.csv",
        "fit.json",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

#[test]
fn resume_after_stop_equals_uninterrupted_bit_for_bit() {
    let (tmp, a) = uninterrupted_small_run();
    let b = tmp.path().join("b");
    // Stop at the second checkpoint (step 5000), then resume.
    let out = small_run_stopped(&b, "5000");
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    resume_equals(&a, &b);
}

/// A stop at any step (the path SIGINT and SIGTERM take), away from the
/// periodic checkpoints, twice, and a real SIGTERM: each resume still ends
/// with the uninterrupted run's bits, because the checkpoint carries the
/// neighbour build and the unwrapped positions.
#[test]
fn resume_after_a_stop_at_any_step_equals_uninterrupted_bit_for_bit() {
    let (tmp, a) = uninterrupted_small_run();
    let (b, c) = (tmp.path().join("b"), tmp.path().join("c"));
    small_run_stopped(&b, "3777");
    let step = json(&b.join("checkpoint.json"))["step"].as_u64().unwrap();
    assert_eq!(step, 3777, "the stop did not land where asked");
    let out = resume_command(&b)
        .args(["--stop-after", "1234"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    resume_equals(&a, &b);
    // A real SIGTERM, sent while the run waits at step 3210 (after the
    // first periodic checkpoint, at 2500, and away from the others): the
    // stop lands at that step.
    let mut run = Hooked::spawn(tmp.path(), &small_args(&c, &[]), &["step-3210"], &[]);
    run.sigterm_at("step-3210");
    let (status, err) = run.finish();
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(err.contains("stopped at step 3210 of 10000"), "{err}");
    assert_eq!(json(&c.join("checkpoint.json"))["step"], 3210);
    resume_equals(&a, &c);
}

#[test]
fn resume_after_sigkill_equals_uninterrupted_bit_for_bit() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = |dir: &PathBuf| {
        vec![
            "run".to_string(),
            "--out".into(),
            dir.display().to_string(),
            "--n".into(),
            "512".into(),
            "--strain".into(),
            "3".into(),
            "--transient".into(),
            "0.5".into(),
            "--quiet".into(),
            "--checkpoint-every".into(),
            "0.25".into(),
            "--centres".into(),
            "4".into(),
        ]
    };
    run_ok(&args(&a).iter().map(String::as_str).collect::<Vec<_>>());
    // SIGKILL while the run waits at step 4321, in the middle of the run
    // (checkpoints every 1250 steps): the resume starts from step 3750.
    let mut run = Hooked::spawn(tmp.path(), &args(&b), &["step-4321"], &[]);
    run.kill_at("step-4321");
    assert!(!b.join("summary.json").exists());
    assert_eq!(json(&b.join("checkpoint.json"))["step"], 3750);
    resume_equals(&a, &b);
}

#[test]
fn analyze_reproduces_the_statics_of_a_written_frame() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    small_run(&dir, &["--frames-every", "0.25"]);
    let out = run_ok(&[
        "analyze",
        dir.join("frames.xyz").to_str().unwrap(),
        "--json",
        "--corr",
        "--out",
        tmp.path().join("an").to_str().unwrap(),
    ]);
    let frames: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (_, rows) = csv(&dir.join("timeseries.csv"));
    // Frames every 0.25 strain = 1250 steps; samples every 50 steps after step 2500.
    let mut matched = 0;
    for (k, f) in frames.as_array().unwrap().iter().enumerate() {
        let step = (k as u64 + 1) * 1250;
        if let Some(r) = rows.iter().find(|r| r[0] == step.to_string()) {
            for (col, name) in [
                (3, "E"),
                (4, "p"),
                (7, "P_xy"),
                (8, "sigma"),
                (9, "z"),
                (10, "z_nr"),
            ] {
                let want: f64 = r[col].parse().unwrap();
                let got = f[name].as_f64().unwrap();
                assert!(
                    (got - want).abs() <= 1e-10 * want.abs().max(1e-8),
                    "{name} at step {step}: {got} vs {want}"
                );
            }
            matched += 1;
        }
    }
    assert!(matched >= 5, "{matched}");
    assert!(tmp.path().join("an/corr.csv").exists());
    let csv_out = run_ok(&["analyze", dir.join("checkpoint.xyz").to_str().unwrap()]);
    let text = String::from_utf8(csv_out.stdout).unwrap();
    assert!(text.starts_with("file,frame,E,p,P_xx,P_yy,P_xy,sigma,z,z_nr,rattlers"));
}

#[test]
fn fit_reads_the_runs_corr_csv() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    small_run(&dir, &[]);
    let l = json(&dir.join("checkpoint.json"))["length"]
        .as_f64()
        .unwrap();
    let out = run_ok(&[
        "fit",
        dir.join("corr.csv").to_str().unwrap(),
        "--L",
        &l.to_string(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["params"]["xi"].as_f64().unwrap() > 0.0);
    assert!(v["stderr"]["A"].is_number() || v["stderr"]["A"].is_null());
    // The verdict is typed: a list of reasons, each tagged by name.
    let status = v["status"].as_array().unwrap();
    assert!(status.iter().all(|r| r["reason"].is_string()), "{status:?}");
}

fn fails(args: &[&str], code: i32, needle: &str) {
    let out = jam().args(args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(code), "jam {args:?}: {err}");
    assert!(err.contains(needle), "jam {args:?}: {err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn errors_give_one_line_and_non_zero_exit() {
    let tmp = tempfile::tempdir().unwrap();
    let t = tmp.path();
    fails(&["run", "--no-such-flag"], 2, "unexpected argument");
    fails(&["run", "--n", "many"], 2, "invalid value");
    fails(
        &["run", "--phi=-1", "--out", t.join("x").to_str().unwrap()],
        1,
        "--phi",
    );
    fails(
        &["run", "--dt", "0", "--out", t.join("x").to_str().unwrap()],
        1,
        "--dt",
    );
    fails(
        &[
            "run",
            "--integrator",
            "rk4",
            "--out",
            t.join("x").to_str().unwrap(),
        ],
        2,
        "possible values: euler, heun",
    );
    fails(
        &[
            "run",
            "--transient",
            "20",
            "--out",
            t.join("x").to_str().unwrap(),
        ],
        1,
        "--transient",
    );
    fails(
        &[
            "run",
            "--from",
            "/no/such/file.xyz",
            "--out",
            t.join("y").to_str().unwrap(),
        ],
        1,
        "cannot open",
    );
    std::fs::write(
        t.join("bad.xyz"),
        "3\nLattice=\"5 0 0 0 5 0 0 0 1\" Properties=pos:R:3:radius:R:1\n1 1 0 0.5\n",
    )
    .unwrap();
    fails(
        &["analyze", t.join("bad.xyz").to_str().unwrap()],
        1,
        "line 4",
    );
    fails(
        &["run", "--resume", t.join("nothing").to_str().unwrap()],
        1,
        "no checkpoint",
    );
    fails(
        &["fit", t.join("bad.xyz").to_str().unwrap(), "--L", "10"],
        1,
        "no column `x`",
    );
    fails(
        &[
            "fit",
            t.join("bad.xyz").to_str().unwrap(),
            "--model",
            "exp2",
        ],
        1,
        "needs the box side --L",
    );
    std::fs::write(t.join("g.csv"), "x,g\n1,0.5\n2,nan?\n").unwrap();
    fails(
        &["fit", t.join("g.csv").to_str().unwrap(), "--L", "10"],
        1,
        "not a number",
    );
    // An output directory that holds another run is refused, and left intact.
    let dir = t.join("run");
    small_run(&dir, &[]);
    let before = std::fs::read(dir.join("summary.json")).unwrap();
    fails(
        &["run", "--out", dir.to_str().unwrap(), "--quiet"],
        1,
        "holds another run",
    );
    assert_eq!(before, std::fs::read(dir.join("summary.json")).unwrap());
}

fn long_run_args(dir: &Path) -> Vec<String> {
    [
        "run",
        "--out",
        dir.to_str().unwrap(),
        "--n",
        "1024",
        "--strain",
        "3",
        "--transient",
        "0.5",
        "--quiet",
        "--checkpoint-every",
        "0.1",
        "--centres",
        "4",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect()
}

#[test]
fn a_second_process_on_the_same_directory_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    // The first run waits at step 1234 (after its checkpoint at 1000),
    // holding the lock, while the second tries.
    let mut first = Hooked::spawn(tmp.path(), &long_run_args(&dir), &["step-1234"], &[]);
    first.wait_reached("step-1234");
    let out = resume_command(&dir).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("in use by another jam process"), "{err}");
    // The first is unharmed: stop it with SIGTERM and check it checkpointed.
    first.sigterm_at("step-1234");
    let (status, err) = first.finish();
    assert_eq!(status.code(), Some(1), "{err}");
    assert!(!dir.join(".lock").exists(), "lock left behind");
    assert_eq!(json(&dir.join("checkpoint.json"))["step"], 1234);
    // SIGTERM's checkpoint resumes to the end.
    resume_ok(&dir);
    assert!(dir.join("summary.json").exists());
}

#[test]
fn analyze_reproduces_the_pooled_correlations_of_a_run() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    // Frames exactly at the correlation frames (no transient), so analyze
    // pools the same configurations the run did.
    run_ok(&[
        "run",
        "--out",
        dir.to_str().unwrap(),
        "--n",
        "256",
        "--strain",
        "1",
        "--transient",
        "0",
        "--corr-every",
        "0.1",
        "--frames-every",
        "0.1",
        "--quiet",
        "--centres",
        "4",
    ]);
    let an = tmp.path().join("an");
    run_ok(&[
        "analyze",
        dir.join("frames.xyz").to_str().unwrap(),
        "--corr",
        "--windows",
        "--centres",
        "4",
        "--out",
        an.to_str().unwrap(),
    ]);
    for file in ["corr.csv", "windows.csv"] {
        let (h1, r1) = csv(&dir.join(file));
        let (h2, r2) = csv(&an.join(file));
        assert_eq!(h1, h2);
        assert_eq!(r1.len(), r2.len(), "{file}");
        for (a, b) in r1.iter().zip(&r2) {
            for (x, y) in a.iter().zip(b) {
                let (x, y): (f64, f64) = (x.parse().unwrap(), y.parse().unwrap());
                assert!(
                    (x - y).abs() <= 1e-9 * x.abs().max(1e-3),
                    "{file}: {x} vs {y}"
                );
            }
        }
    }
}

#[test]
fn analyze_reads_frames_from_other_programs() {
    let tmp = tempfile::tempdir().unwrap();
    // OVITO/LAMMPS-style columns: extra ones, another order, diameter, no ids.
    let text = "3\nLattice=\"5.0 0.0 0.0 0.0 5.0 0.0 0.0 0.0 1.0\" Properties=type:I:1:pos:R:3:diameter:R:1:mass:R:1 Time=3.0\n\
1 1.0 1.0 0.0 1.0 1.0\n2 1.9 1.0 0.0 1.4 1.0\n1 4.0 4.0 0.0 1.0 1.0\n";
    std::fs::write(tmp.path().join("ovito.xyz"), text).unwrap();
    let out = run_ok(&[
        "analyze",
        tmp.path().join("ovito.xyz").to_str().unwrap(),
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // One contact: r = 0.9 < d = 1.2; E = (1/2)(1 - 0.9/1.2)^2 / 3.
    let e = 0.5 * (1.0f64 - 0.9 / 1.2).powi(2) / 3.0;
    assert!((v[0]["E"].as_f64().unwrap() - e).abs() < 1e-15);
    assert!((v[0]["z"].as_f64().unwrap() - 2.0 / 3.0).abs() < 1e-15);
    assert_eq!(v[0]["rattlers"], 3);
}

/// Mount a tmpfs with `opts` on `mnt`. Where that is not permitted (not
/// root, no mount namespace) the test fails, saying so, unless
/// `JAM_TEST_ALLOW_NO_MOUNT=1`: then it is skipped with a line on stderr
/// (`false`), and the injected-fault test `covered_by` covers the same
/// failure path without a mount. A skip is never silent.
fn mount_tmpfs_or_skip(mnt: &Path, opts: &str, test: &str, covered_by: &str) -> bool {
    std::fs::create_dir_all(mnt).unwrap();
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", opts, "tmpfs", mnt.to_str().unwrap()])
        .status()
        .is_ok_and(|s| s.success());
    if mounted {
        return true;
    }
    let allowed = std::env::var("JAM_TEST_ALLOW_NO_MOUNT").is_ok_and(|v| v == "1");
    assert!(
        allowed,
        "{test} needs to mount a tmpfs (root) and `mount` failed here: run it as root, \
         or set JAM_TEST_ALLOW_NO_MOUNT=1 to skip it ({covered_by} covers the same \
         failure path without a mount)"
    );
    eprintln!(
        "SKIPPED {test}: cannot mount a tmpfs and JAM_TEST_ALLOW_NO_MOUNT=1 \
         ({covered_by} covers the same failure path)"
    );
    false
}

/// Whether any temporary file (`*.tmp`) is in `dir`.
fn temporary_files(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|name| name.ends_with(".tmp"))
        .collect()
}

/// A failed write left no temporary file and no lock in `dir`.
fn assert_nothing_left_behind(dir: &Path) {
    assert_eq!(temporary_files(dir), Vec::<String>::new());
    assert!(!dir.join(".lock").exists(), "lock left behind");
}

/// The checkpoint files of a run, whose bytes a failed write must leave.
const CHECKPOINT_FILES: [&str; 2] = ["checkpoint.json", "checkpoint.xyz"];

/// The bytes of the checkpoint files in `dir`.
fn checkpoint_bytes(dir: &Path) -> Vec<Vec<u8>> {
    CHECKPOINT_FILES
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect()
}

/// The checkpoint files in `dir` still hold the bytes `good`.
fn assert_checkpoint_unchanged(dir: &Path, good: &[Vec<u8>]) {
    for (f, bytes) in CHECKPOINT_FILES.iter().zip(good) {
        assert!(&std::fs::read(dir.join(f)).unwrap() == bytes, "{f} changed");
    }
}

/// A full disk gives a clear error and leaves the last good checkpoint
/// intact (a real one: a 200 kB tmpfs; needs root, see
/// [`mount_tmpfs_or_skip`]).
#[test]
fn full_disk_keeps_the_last_good_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let mnt = tmp.path().join("small");
    if !mount_tmpfs_or_skip(
        &mnt,
        "size=200k",
        "full_disk_keeps_the_last_good_checkpoint",
        "an_injected_full_disk_keeps_the_last_good_checkpoint_and_resumes_bit_for_bit",
    ) {
        return;
    }
    let dir = mnt.join("run");
    let out = jam()
        .args([
            "run",
            "--out",
            dir.to_str().unwrap(),
            "--n",
            "1024",
            "--strain",
            "1",
            "--transient",
            "0.2",
            "--checkpoint-every",
            "0.2",
            "--quiet",
        ])
        .output()
        .unwrap();
    let ck: Result<serde_json::Value, _> = std::fs::read_to_string(dir.join("checkpoint.json"))
        .map(|t| serde_json::from_str(&t).unwrap());
    let lock_left = dir.join(".lock").exists();
    let leftovers = temporary_files(&dir);
    Command::new("umount").arg(&mnt).status().unwrap();
    one_line_failure(&out, &["No space left"]);
    let ck = ck.expect("the last good checkpoint is still there");
    assert!(ck["step"].as_u64().unwrap() > 0);
    assert!(!lock_left, "lock left behind");
    assert!(
        leftovers.is_empty(),
        "temporary files left behind: {leftovers:?}"
    );
}

/// A full disk without a mount: the third checkpoint.json write fails with
/// an injected ENOSPC after its temporary file is written (the fault hook
/// `JAM_TEST_FAIL_WRITE`, as the disk fills in a real one). One line, exit
/// 1, the second checkpoint byte for byte as it was written, no temporary
/// file, lock released, and the resume ends bit for bit at the
/// uninterrupted result.
#[test]
fn an_injected_full_disk_keeps_the_last_good_checkpoint_and_resumes_bit_for_bit() {
    let (tmp, a) = uninterrupted_small_run();
    let b = tmp.path().join("b");
    // Checkpoints at steps 2500, 5000, 7500: at step 5001 the second is
    // written; its bytes are what the failed third must leave.
    let mut run = Hooked::spawn(
        tmp.path(),
        &small_args(&b, &[]),
        &["step-5001"],
        &[("JAM_TEST_FAIL_WRITE", "checkpoint.json#3=ENOSPC")],
    );
    run.wait_reached("step-5001");
    let good = checkpoint_bytes(&b);
    assert_eq!(json(&b.join("checkpoint.json"))["step"], 5000);
    run.release("step-5001", false);
    let (status, err) = run.finish();
    assert_one_line_failure(
        status.code(),
        &err,
        &["checkpoint.json", "No space left on device"],
    );
    assert_checkpoint_unchanged(&b, &good);
    assert_nothing_left_behind(&b);
    assert!(!b.join("summary.json").exists());
    resume_equals(&a, &b);
}

/// A read-only directory without a mount: EROFS injected where a temporary
/// file is created (`JAM_TEST_FAIL_WRITE`). A fresh run's run.json and a
/// resumed run's first checkpoint each fail with one line naming
/// "Read-only file system", exit 1, no temporary file, lock released; the
/// stopped run's checkpoint is byte for byte as it was, and the resume
/// without the fault ends bit for bit at the uninterrupted result. (A real
/// read-only file system also refuses the lock file and the time series
/// first: `read_only_directory_gives_a_clear_error_and_loses_nothing`.)
#[test]
fn an_injected_read_only_error_is_one_line_and_loses_nothing() {
    let (tmp, a) = uninterrupted_small_run();
    let (b, c) = (tmp.path().join("b"), tmp.path().join("c"));
    // A fresh run that cannot write run.json.
    let out = jam()
        .args(small_args(&c, &[]))
        .env("JAM_TEST_FAIL_WRITE", "run.json#1=EROFS")
        .output()
        .unwrap();
    one_line_failure(&out, &["run.json", "Read-only file system"]);
    assert!(!c.join("run.json").exists());
    assert_nothing_left_behind(&c);
    // A run stopped at step 3210, after its first checkpoint, resumed
    // where its next checkpoint (step 5000) cannot be created.
    small_run_stopped(&b, "3210");
    let good = checkpoint_bytes(&b);
    let out = resume_command(&b)
        .env("JAM_TEST_FAIL_WRITE", "checkpoint.json#1=EROFS")
        .output()
        .unwrap();
    one_line_failure(&out, &["checkpoint.json", "Read-only file system"]);
    assert_checkpoint_unchanged(&b, &good);
    assert_eq!(json(&b.join("checkpoint.json"))["step"], 3210);
    assert_nothing_left_behind(&b);
    resume_equals(&a, &b);
}

/// SIGKILL at many points — before run.json exists, before the first
/// checkpoint, inside checkpoint writes, and at pseudo-random steps — and
/// resuming each time still gives the uninterrupted run's bits. Every kill
/// is sent while the run waits at a hook point, so each lands where it is
/// meant to, on any machine.
#[test]
fn sigkill_at_many_points_then_resume_is_bit_exact() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = |dir: &Path, resume: bool| -> Vec<String> {
        let mut v: Vec<String> = if resume {
            vec!["run".into(), "--resume".into(), dir.display().to_string()]
        } else {
            vec!["run".into(), "--out".into(), dir.display().to_string()]
        };
        if !resume {
            for s in [
                "--n",
                "256",
                "--strain",
                "3",
                "--transient",
                "0.5",
                "--checkpoint-every",
                "0.1",
                "--centres",
                "4",
            ] {
                v.push(s.into());
            }
        }
        v.push("--quiet".into());
        v
    };
    run_ok(
        &args(&a, false)
            .iter()
            .map(String::as_str)
            .collect::<Vec<_>>(),
    );
    // Where to kill: while run.json's temporary file is written (so it
    // does not exist yet); at step 321, before the first checkpoint (every
    // 500 steps, 15000 in all); between the temporary checkpoint.json and
    // its rename, between the renamed checkpoint.json and the renamed
    // checkpoint.xyz, and at the second checkpoint of a session; then at 20
    // pseudo-random steps ahead of where each session starts (a fixed LCG,
    // so a failure can be replayed).
    enum At {
        Point(&'static str),
        Ahead(u64),
    }
    let mut kills = vec![
        At::Point("before-rename-run.json"),
        At::Point("step-321"),
        At::Point("before-rename-checkpoint.json#1"),
        At::Point("before-rename-checkpoint.xyz#1"),
        At::Point("before-rename-checkpoint.json#2"),
    ];
    let mut state = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..20 {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        kills.push(At::Ahead(1 + (state >> 33) % 1200));
    }
    let total = 15_000;
    for (k, at) in kills.iter().enumerate() {
        // Killed before run.json existed: start again with the same command.
        let started = b.join("run.json").exists();
        let from = if b.join("checkpoint.json").exists() {
            json(&b.join("checkpoint.json"))["step"].as_u64().unwrap()
        } else {
            0
        };
        let point = match at {
            At::Point(p) => (*p).to_string(),
            At::Ahead(d) => format!("step-{}", (from + d).min(total)),
        };
        let mut run = Hooked::spawn(tmp.path(), &args(&b, started), &[&point], &[]);
        run.wait_reached(&point);
        if let Some(file) = point
            .strip_prefix("before-rename-")
            .map(|p| p.split('#').next().unwrap())
        {
            assert!(
                b.join(format!("{file}.tmp")).exists(),
                "kill {k} at {point}: no temporary {file}"
            );
            assert!(
                file != "run.json" || !b.join("run.json").exists(),
                "run.json exists before its rename"
            );
        }
        run.kill_at(&point);
        assert!(
            !b.join("summary.json").exists(),
            "kill {k} at {point}: the run had finished"
        );
    }
    resume_equals(&a, &b);
}

/// A grid too coarse for one centre per box: every correlation frame is
/// left out and counted, the statics are still summarised, nothing panics.
#[test]
fn grid_collisions_are_counted_not_fatal() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    small_run(&dir, &["--grid-h", "3"]);
    let s = json(&dir.join("summary.json"));
    assert!(s["corr_frames_skipped"].as_u64().unwrap() > 0);
    assert_eq!(s["corr_frames"], 0);
    assert!(s["corr_warning"].as_str().unwrap().contains("--grid-h"));
    assert!(
        s["fit"]["error_message"]
            .as_str()
            .unwrap()
            .contains("no correlations")
    );
    assert!(s["p"]["mean"].as_f64().unwrap() > 0.0);
    assert!(!dir.join("corr.csv").exists());
}

/// Every file of a directory, by name, with its bytes.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .map(|e| {
            (
                e.file_name().to_string_lossy().to_string(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    files.sort();
    files
}

/// A read-only file system (a tmpfs remounted read-only, which stops root
/// too): a new run and a resume each fail with one clear line, the stopped
/// run's files are untouched, and once writable again it resumes to the end.
/// Needs root (see [`mount_tmpfs_or_skip`]).
#[test]
fn read_only_directory_gives_a_clear_error_and_loses_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let mnt = tmp.path().join("ro");
    if !mount_tmpfs_or_skip(
        &mnt,
        "size=50m",
        "read_only_directory_gives_a_clear_error_and_loses_nothing",
        "an_injected_read_only_error_is_one_line_and_loses_nothing",
    ) {
        return;
    }
    let dir = mnt.join("run");
    // A run stopped by SIGTERM at step 1234: a checkpoint to resume from.
    let mut first = Hooked::spawn(tmp.path(), &long_run_args(&dir), &["step-1234"], &[]);
    first.sigterm_at("step-1234");
    let (status, err) = first.finish();
    assert_eq!(status.code(), Some(1), "{err}");
    let before = snapshot(&dir);
    let remount = |opts: &str| {
        Command::new("mount")
            .args(["-o", opts, mnt.to_str().unwrap()])
            .status()
            .is_ok_and(|s| s.success())
    };
    assert!(remount("remount,ro"), "cannot remount read-only");
    let resumed = resume_command(&dir).output().unwrap();
    let fresh = jam()
        .args(["run", "--out", mnt.join("new").to_str().unwrap(), "--quiet"])
        .output()
        .unwrap();
    let after = snapshot(&dir);
    assert!(remount("remount,rw"), "cannot remount read-write");
    let finished = resume_command(&dir).output().unwrap();
    let done = dir.join("summary.json").exists();
    Command::new("umount").arg(&mnt).status().unwrap();
    for out in [&resumed, &fresh] {
        one_line_failure(out, &["Read-only file system"]);
    }
    assert!(before == after, "a failed resume changed the run's files");
    assert!(finished.status.success(), "{finished:?}");
    assert!(done, "the resumed run did not finish");
}

/// A sweep killed (SIGKILL) after a rate's run began but before its first
/// checkpoint is picked up by re-running the same `jam sweep`: that rate
/// starts over with its saved parameters, and every rate ends with the bits
/// of an uninterrupted sweep.
#[test]
fn a_sweep_killed_before_a_rates_first_checkpoint_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let args = |dir: &Path| -> Vec<String> {
        [
            "sweep",
            "--out",
            dir.to_str().unwrap(),
            "--rates",
            "1e-2,1e-3",
            "--n",
            "256",
            "--strain",
            "1",
            "--transient",
            "0.25",
            "--quiet",
            "--checkpoint-every",
            "100",
            "--centres",
            "4",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    run_ok(&args(&a).iter().map(String::as_str).collect::<Vec<_>>());
    let second = |dir: &Path| dir.join("phi-0.8433").join("rate-1e-3");
    // SIGKILL at step 10 of the second rate (the second time the process
    // reaches step 10): after its run.json, before its only checkpoint, at
    // the run's end.
    let mut sweep = Hooked::spawn(tmp.path(), &args(&b), &["step-10#2"], &[]);
    sweep.kill_at("step-10#2");
    assert!(second(&b).join("run.json").exists());
    assert!(!second(&b).join("checkpoint.json").exists());
    run_ok(&args(&b).iter().map(String::as_str).collect::<Vec<_>>());
    for rate in ["rate-1e-2", "rate-1e-3"] {
        same_results(
            &a.join("phi-0.8433").join(rate),
            &b.join("phi-0.8433").join(rate),
        );
    }
    // Re-run with another option: refused, naming it, nothing touched.
    let before = std::fs::read(b.join("sweep.json")).unwrap();
    let mut other = args(&b);
    let k = other.iter().position(|a| a == "--strain").unwrap();
    other[k + 1] = "2".into();
    let other: Vec<&str> = other.iter().map(String::as_str).collect();
    fails(
        &other,
        1,
        "holds a run with other parameters (strain 1.0 there, 2.0 asked)",
    );
    assert_eq!(before, std::fs::read(b.join("sweep.json")).unwrap());
}

/// The directory lock is an OS advisory lock: a `.lock` file that no
/// process holds (left by a killed process, or by a node that was lost:
/// the file server releases its locks) is taken over, whatever it names;
/// a lock held by a live process is never taken over, and the refusal
/// names the holder's host and pid from the file, as for a run on another
/// node of a shared file system.
#[test]
fn a_held_lock_refuses_and_a_released_one_is_taken_over() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    std::fs::create_dir_all(&dir).unwrap();
    let args = small_args(&dir, &[]);
    // Held: by this test process, naming another node.
    let mut held = std::fs::File::options()
        .create(true)
        .truncate(true)
        .write(true)
        .open(dir.join(".lock"))
        .unwrap();
    use std::io::Write;
    writeln!(
        held,
        "node-17 4242 12345 00000000-0000-0000-0000-000000000000"
    )
    .unwrap();
    held.lock().unwrap();
    let out = jam().args(&args).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("in use by another jam process (host node-17, pid 4242)"),
        "{err}"
    );
    assert!(
        !dir.join("run.json").exists(),
        "the refused run wrote into the directory"
    );
    // Released (the holder died): the same file is taken over.
    drop(held);
    run_ok(&args);
    assert!(dir.join("summary.json").exists());
    assert!(!dir.join(".lock").exists(), "lock left behind");
}

/// `jam fit --model power`: a length against the rate, rows largest rate
/// first, recovers the exponent of an exact power law (weighted by sigma),
/// and the range keeps only the rates inside it.
#[test]
fn fit_power_recovers_an_exponent() {
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("ell.csv");
    let mut text = String::from("x,ell,sigma\n");
    for rate in [1e-3, 5e-4, 2e-4, 1e-4, 5e-5, 2e-5, 1e-5] {
        let ell = 3.0 * f64::powf(rate, -0.415);
        text += &format!("{rate},{ell},{}\n", 0.05 * ell);
    }
    // An outlier outside the range asked for below.
    text += "1e-2,1000,1\n";
    std::fs::write(&path, text).unwrap();
    let out = run_ok(&[
        "fit",
        path.to_str().unwrap(),
        "--column",
        "ell",
        "--model",
        "power",
        "--range",
        "1e-5:1e-3",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a = v["params"]["a"].as_f64().unwrap();
    let c = v["params"]["c"].as_f64().unwrap();
    assert!((a + 0.415).abs() < 1e-9, "{v}");
    assert!((c - 3.0).abs() < 1e-8, "{v}");
    assert_eq!(v["details"]["n_points"].as_u64(), Some(7), "{v}");
    assert!(v["stderr"]["a"].as_f64().unwrap() > 0.0, "{v}");
}

/// `jam bench` times the steps it is given after the warm-up it is given,
/// from a state it saved, and reports figures that agree with each other.
#[test]
fn bench_reports_the_steps_it_timed() {
    let dir = tempfile::tempdir().unwrap();
    let state = dir.path().join("state.xyz");
    let state = state.to_str().unwrap();
    run_ok(&["bench", "--n", "256", "--steps", "10", "--save", state]);
    let out = run_ok(&[
        "bench",
        "--from",
        state,
        "--steps",
        "30",
        "--warm-up",
        "7",
        "--integrator",
        "heun",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["n"], 256);
    assert_eq!(v["steps"], 30);
    assert_eq!(v["warm_up_steps"], 7);
    assert_eq!(v["integrator"], "heun");
    let seconds = v["seconds"].as_f64().unwrap();
    let rate = v["particle_steps_per_s"].as_f64().unwrap();
    assert!(seconds > 0.0);
    assert!((rate * seconds / (256.0 * 30.0) - 1.0).abs() < 1e-9);
    // Heun: two force evaluations per step.
    let evals = v["force_evaluations_per_s"].as_f64().unwrap();
    assert!((evals / rate - 2.0).abs() < 1e-9, "{evals} against {rate}");
    assert!(v["neighbour_rebuilds"].as_u64().unwrap() <= 30);
    // The builds' time is part of the timed steps' time (0 when none).
    let build = v["rebuild_seconds"].as_f64().unwrap();
    assert!((0.0..=seconds).contains(&build), "{build} of {seconds}");
    assert_eq!(build > 0.0, v["neighbour_rebuilds"].as_u64().unwrap() > 0);
    fails(
        &["bench", "--n", "256", "--steps", "0"],
        1,
        "steps must be >= 1",
    );
}

/// Windows on their own interval see the same configurations as a run whose
/// line correlations share that interval (observation does not change the
/// dynamics), and line frames do not depend on the window interval.
#[test]
fn window_interval_is_independent_of_the_line_interval() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    small_run(&a, &["--corr-every", "0.1", "--window-every", "0.3"]);
    small_run(&b, &["--corr-every", "0.3", "--window-every", "0.3"]);
    let (sa, sb) = (json(&a.join("summary.json")), json(&b.join("summary.json")));
    // Strain 0.5 .. 2 after the transient: 15 line frames at 0.1, 5 at 0.3.
    assert_eq!(sa["corr_frames"], 15);
    assert_eq!(sa["window_frames"], 5);
    assert_eq!(sb["corr_frames"], 5);
    assert_eq!(
        std::fs::read(a.join("windows.csv")).unwrap(),
        std::fs::read(b.join("windows.csv")).unwrap()
    );
    assert_eq!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(b.join("timeseries.csv")).unwrap()
    );
    let c = tmp.path().join("c");
    small_run(&c, &["--corr-every", "0.1", "--window-every", "0.1"]);
    assert_eq!(
        std::fs::read(a.join("corr.csv")).unwrap(),
        std::fs::read(c.join("corr.csv")).unwrap()
    );
    let out = jam()
        .args(["run", "--out", tmp.path().join("d").to_str().unwrap()])
        .args(["--window-every", "0", "--quiet"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--window-every must be"));
}

/// Least-squares slope of ln y against ln x, with weights 1/(sigma/y)^2: a
/// second implementation of the power-law exponent.
fn log_slope(x: &[f64], y: &[f64], sigma: &[f64]) -> f64 {
    let w: Vec<f64> = y.iter().zip(sigma).map(|(y, s)| (y / s).powi(2)).collect();
    let (u, v): (Vec<f64>, Vec<f64>) = x.iter().zip(y).map(|(x, y)| (x.ln(), y.ln())).unzip();
    let sw: f64 = w.iter().sum();
    let ub = w.iter().zip(&u).map(|(w, u)| w * u).sum::<f64>() / sw;
    let vb = w.iter().zip(&v).map(|(w, v)| w * v).sum::<f64>() / sw;
    let suv: f64 = (0..x.len()).map(|i| w[i] * (u[i] - ub) * (v[i] - vb)).sum();
    let suu: f64 = (0..x.len()).map(|i| w[i] * (u[i] - ub).powi(2)).sum();
    suv / suu
}

/// The sweep's xi power law carries the start's systematic: the largest
/// change of the exponent when every rate's xi is taken from the low (or the
/// high) start, recomputed here from the run summaries.
#[test]
fn sweep_power_law_carries_the_start_systematic() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("s");
    run_ok(&[
        "sweep",
        "--out",
        dir.to_str().unwrap(),
        "--rates",
        "1e-2,3e-3,1e-3",
        "--n",
        "1024",
        "--strain",
        "2",
        "--transient",
        "0.5",
        "--quiet",
        "--centres",
        "4",
    ]);
    let sweep = json(&dir.join("sweep.json"));
    let mut x = Vec::new();
    let mut y = Vec::new();
    let mut s = Vec::new();
    let mut sides = [Vec::new(), Vec::new()];
    for run in sweep["runs"].as_array().unwrap() {
        let fit = &run["summary"]["fit"];
        x.push(run["rate"].as_f64().unwrap());
        y.push(fit["xi"].as_f64().unwrap());
        s.push(fit["xi_error"].as_f64().unwrap());
        let sys = fit["xi_systematic"].as_f64().unwrap();
        let mut widest: f64 = 0.0;
        for (k, side) in sides.iter_mut().enumerate() {
            let v = fit["xi_shifted"][k].as_f64().unwrap();
            widest = widest.max((v - y[y.len() - 1]).abs());
            side.push(v);
        }
        assert!(
            (widest - sys).abs() <= 1e-12 * sys.max(1.0),
            "{widest} vs {sys}"
        );
    }
    // increasing rate, as the sweep fits
    let mut order: Vec<usize> = (0..x.len()).collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<_>>();
    let (x, y, s) = (pick(&x), pick(&y), pick(&s));
    let a = log_slope(&x, &y, &s);
    let want = sides
        .iter()
        .map(|side| (log_slope(&x, &pick(side), &s) - a).abs())
        .fold(0.0, f64::max);
    let law = sweep["power_laws"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["quantity"] == "xi" && l["against"] == "rate")
        .unwrap();
    assert!((law["exponent"].as_f64().unwrap() - a).abs() < 1e-9);
    let got = law["exponent_systematic"].as_f64().unwrap();
    assert!(
        (got - want).abs() < 1e-9 * want.max(1e-3),
        "{got} vs {want}"
    );
    assert!(want > 0.0);
}

/// summary.json and run.json carry the box side L, equal to the Lattice of
/// checkpoint.xyz, and `jam fit` takes it from there when --L is not given.
#[test]
fn box_side_is_recorded_and_used_by_fit() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    small_run(&dir, &[]);
    let xyz = std::fs::read_to_string(dir.join("checkpoint.xyz")).unwrap();
    let lattice = xyz
        .lines()
        .nth(1)
        .unwrap()
        .split("Lattice=\"")
        .nth(1)
        .unwrap();
    let l: f64 = lattice.split_whitespace().next().unwrap().parse().unwrap();
    assert_eq!(json(&dir.join("summary.json"))["L"].as_f64().unwrap(), l);
    assert_eq!(json(&dir.join("run.json"))["L"].as_f64().unwrap(), l);
    let corr = dir.join("corr.csv");
    let with = run_ok(&[
        "fit",
        corr.to_str().unwrap(),
        "--json",
        "--L",
        &l.to_string(),
    ]);
    let without = run_ok(&["fit", corr.to_str().unwrap(), "--json"]);
    assert_eq!(with.stdout, without.stdout);
    // A table with nothing beside it still needs --L.
    let lone = tmp.path().join("lone.csv");
    std::fs::copy(&corr, &lone).unwrap();
    let out = jam()
        .args(["fit", lone.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("needs the box side --L"));
}

/// Negative rates are values (`--rates -1e-2` shears the other way), and a
/// skin that would make the neighbour search cover the box is refused in
/// one line before any step.
#[test]
fn negative_rates_and_an_oversized_skin() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("neg");
    run_ok(&[
        "sweep",
        "--rates",
        "-1e-2",
        "--n",
        "64",
        "--strain",
        "0.2",
        "--transient",
        "0.1",
        "--quiet",
        "--centres",
        "2",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let s = json(
        &dir.join("phi-0.8433")
            .join("rate--1e-2")
            .join("summary.json"),
    );
    assert_eq!(s["rate"].as_f64().unwrap(), -1e-2);
    // sheared the other way: sigma = -P_xy is negative
    assert!(s["sigma"]["mean"].as_f64().unwrap() < 0.0);
    let out = jam()
        .args(["run", "--n", "256", "--skin", "1e9", "--quiet"])
        .args(["--out", tmp.path().join("skin").to_str().unwrap()])
        .output()
        .unwrap();
    one_line_failure(&out, &["--skin 1000000000 is beyond L/4"]);
    assert!(!tmp.path().join("skin").join("timeseries.csv").exists());
}

/// An exp2 that the protocol keeps only because its chi^2 is not quadratic
/// is judged by its jackknife interval: at N = 4096, 1e-3, 2 sampled strain
/// units, the start rule `xi <= x_s` (the protocol's before the factor 3 of
/// `START_XI_MULTIPLE`) keeps an exp2 that carries `NonQuadraticChi2` alone,
/// its ell has a jackknife error above 50 %, and the fit reports exp1,
/// saying why. The run's own summary (factor 3) must agree with a refit of
/// its checkpoint by the library with the same protocol.
#[test]
fn a_non_quadratic_exp2_with_a_wide_jackknife_interval_falls_back() {
    use jam_fit::{DEFAULT_X_MIN, Protocol, StartRule};
    use jam_run::fitting::{fit_with_jackknife, fit_with_jackknife_using};
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    run_ok(&[
        "run",
        "--n",
        "4096",
        "--strain",
        "3",
        "--transient",
        "1",
        "--quiet",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let ck: jam_run::Checkpoint =
        serde_json::from_str(&std::fs::read_to_string(dir.join("checkpoint.json")).unwrap())
            .unwrap();
    let mut pooled = jam_corr::LineAccumulator::new();
    for b in &ck.line_blocks {
        pooled.merge(b).unwrap();
    }
    let line = pooled.result().unwrap();
    let one_xi = Protocol {
        start: StartRule::MultipleOfXi {
            factor: 1.0,
            floor: DEFAULT_X_MIN,
        },
        ..Protocol::PAPER
    };
    let fit = fit_with_jackknife_using(&line, &ck.line_blocks, ck.length, &one_xi);
    assert_eq!(fit.json["model"], "exp2", "the protocol itself kept exp2");
    assert_eq!(fit.json["non_quadratic"], true);
    let status = fit.json["exp2"]["status"].as_array().unwrap();
    assert!(
        !status.is_empty() && status.iter().all(|r| r["reason"] == "NonQuadraticChi2"),
        "{status:?}"
    );
    let why = serde_json::to_value(&fit.summary).unwrap();
    assert_eq!(why["model"], "exp1");
    let why = &why["exp2_rejected_by_jackknife"];
    assert!(why["ell_jackknife_relative_error"].as_f64().unwrap() > 0.5);
    assert_eq!(why["limit"].as_f64().unwrap(), 0.5);
    // The run's summary is the library's fit with the run's protocol.
    let s = json(&dir.join("summary.json"));
    let own = fit_with_jackknife(&line, &ck.line_blocks, ck.length);
    assert_eq!(s["fit"], serde_json::to_value(&own.summary).unwrap());
}
