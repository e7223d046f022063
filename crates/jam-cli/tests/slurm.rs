//! A campaign as a Slurm job array on a real one-node Slurm (Debian's
//! `slurm-wlm` 22.05 and `munge`, installed with apt-get when `slurmctld`
//! is missing). The test configures and starts `munged`, `slurmctld` and
//! `slurmd` in a temporary directory (its own ports, no cgroups), runs a
//! small campaign locally, then submits the same campaign's generated
//! `campaign.sbatch` with `--time=1` (Slurm's minimum) and
//! `--signal=B:TERM@58`: every task is stopped by Slurm's signal mid-run,
//! checkpoints, requeues itself and resumes. The collected files must equal
//! the local campaign's bit for bit. A daemon that cannot be installed or
//! started fails the test with the reason; a Drop guard stops the daemons.
//!
//! Slurm holds a requeued job for about two minutes before it may start
//! again (its `BeginTime`); the test releases such a job at once with
//! `scontrol update JobId=... StartTime=now`, which a user can do too.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::fs;
use std::io::Read;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const JAM: &str = env!("CARGO_BIN_EXE_jam");

#[path = "../../jam-run/tests/support/campaign_fixture.rs"]
mod campaign_fixture;
use campaign_fixture::{assert_same_files, campaign_toml, collected, write_campaign};

/// Two tasks (two replicas of one chain of two rates, N = 1024, strains
/// `s1`, `s2` calibrated to about [`TASK_SECONDS`] per task): with
/// `--time=1` and a lead of 58 s, Slurm's signal comes 2-32 s after a
/// task's start (slurmctld checks limits about every 30 s), so every task
/// is stopped and requeued at least once.
fn campaign(s1: &str, s2: &str) -> String {
    campaign_toml(
        "n = 1024\nseed = 3\ncheckpoint_every = 0.5\nthreads = 1\n",
        &[("2e-2", s1, "0.5"), ("1e-2", s2, "0.5")],
        "time = \"1\"\ncpus_per_task = 1\nsignal_lead = 58\njob_name = \"jam-test\"\n",
    )
}

fn which(name: &str) -> Option<PathBuf> {
    let path = std::env::var("PATH").unwrap_or_default();
    path.split(':')
        .chain(["/usr/sbin", "/sbin", "/usr/bin"])
        .map(|d| Path::new(d).join(name))
        .find(|p| p.is_file())
}

fn tool(name: &str) -> PathBuf {
    which(name).unwrap_or_else(|| panic!("{name} is not installed (slurm-wlm, munge)"))
}

/// Install Slurm and munge with apt-get when `slurmctld` is missing.
fn ensure_slurm() {
    if which("slurmctld").is_some() && which("munged").is_some() {
        return;
    }
    let install = || {
        Command::new("apt-get")
            .args(["install", "-y", "slurm-wlm", "munge"])
            .env("DEBIAN_FRONTEND", "noninteractive")
            .output()
    };
    let mut out = install();
    if !out.as_ref().is_ok_and(|o| o.status.success()) {
        let _ = Command::new("apt-get").arg("update").output();
        out = install();
    }
    match out {
        Ok(o) if o.status.success() => {}
        Ok(o) => panic!(
            "slurmctld is not installed and `apt-get install -y slurm-wlm munge` failed ({}): {}",
            o.status,
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => panic!("slurmctld is not installed and apt-get cannot run: {e}"),
    }
}

fn free_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port()
}

/// The daemons of a one-node cluster; stopped on drop (also when the test fails).
struct Cluster {
    dir: PathBuf,
    conf: PathBuf,
    daemons: Vec<(&'static str, Child)>,
}

impl Cluster {
    fn start(dir: &Path) -> Self {
        ensure_slurm();
        let dir = dir.join("slurm");
        for d in ["state", "spool", "log"] {
            fs::create_dir_all(dir.join(d)).unwrap();
        }
        fs::set_permissions(&dir, fs::Permissions::from_mode(0o755)).unwrap();
        let key = dir.join("munge.key");
        let mut bytes = vec![0u8; 1024];
        fs::File::open("/dev/urandom")
            .unwrap()
            .read_exact(&mut bytes)
            .unwrap();
        fs::write(&key, &bytes).unwrap();
        fs::set_permissions(&key, fs::Permissions::from_mode(0o600)).unwrap();
        let socket = dir.join("munge.sock");
        let p = |name: &str| dir.join(name).display().to_string();
        let cpus = std::thread::available_parallelism().map_or(1, |n| n.get());
        let conf = dir.join("slurm.conf");
        fs::write(
            &conf,
            format!(
                "ClusterName=jamtest
SlurmctldHost=localhost
AuthType=auth/munge
AuthInfo=socket={socket}
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
SlurmctldPort={ctld_port}
SlurmdPort={d_port}
StateSaveLocation={state}
SlurmdSpoolDir={spool}
SlurmctldPidFile={ctld_pid}
SlurmdPidFile={d_pid}
SlurmctldLogFile={ctld_log}
SlurmdLogFile={d_log}
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
OverTimeLimit=0
KillWait=5
MinJobAge=600
SchedulerType=sched/backfill
NodeName=localhost CPUs={cpus} State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
",
                socket = socket.display(),
                ctld_port = free_port(),
                d_port = free_port(),
                state = p("state"),
                spool = p("spool"),
                ctld_pid = p("slurmctld.pid"),
                d_pid = p("slurmd.pid"),
                ctld_log = p("log/slurmctld.log"),
                d_log = p("log/slurmd.log"),
            ),
        )
        .unwrap();
        let mut cluster = Cluster {
            dir: dir.clone(),
            conf: conf.clone(),
            daemons: Vec::new(),
        };
        let spawn = |cluster: &mut Cluster, name: &'static str, cmd: &mut Command| {
            let log = fs::File::create(dir.join(format!("log/{name}.out"))).unwrap();
            let child = cmd
                .env("SLURM_CONF", &conf)
                .stdout(log.try_clone().unwrap())
                .stderr(log)
                .spawn()
                .unwrap_or_else(|e| panic!("cannot start {name}: {e}"));
            cluster.daemons.push((name, child));
        };
        spawn(
            &mut cluster,
            "munged",
            Command::new(tool("munged")).args([
                "-F",
                "-f",
                &format!("--socket={}", socket.display()),
                &format!("--key-file={}", key.display()),
                &format!("--log-file={}", p("log/munged.log")),
                &format!("--pid-file={}", p("munged.pid")),
                &format!("--seed-file={}", p("munged.seed")),
            ]),
        );
        cluster.wait_for("munged's socket", Duration::from_secs(20), |_| {
            socket.exists()
        });
        let conf_s = conf.display().to_string();
        spawn(
            &mut cluster,
            "slurmctld",
            Command::new(tool("slurmctld")).args(["-D", "-f", &conf_s]),
        );
        spawn(
            &mut cluster,
            "slurmd",
            Command::new(tool("slurmd")).args(["-D", "-f", &conf_s, "-N", "localhost"]),
        );
        cluster.wait_for("the node to be idle", Duration::from_secs(60), |c| {
            let o = c.slurm("sinfo", &["-h", "-n", "localhost", "-o", "%t"]);
            String::from_utf8_lossy(&o.stdout).trim() == "idle"
        });
        cluster
    }

    /// Run a Slurm client command against this cluster.
    fn slurm(&self, name: &str, args: &[&str]) -> Output {
        Command::new(tool(name))
            .args(args)
            .env("SLURM_CONF", &self.conf)
            .output()
            .unwrap_or_else(|e| panic!("cannot run {name}: {e}"))
    }

    /// Whether the node still tears down a job (`State=...+COMPLETING`, or
    /// a state that cannot be read, which counts as still busy).
    fn node_completing(&self) -> bool {
        let o = self.slurm("scontrol", &["-o", "show", "node", "localhost"]);
        let text = String::from_utf8_lossy(&o.stdout);
        !o.status.success() || !text.contains("State=") || text.contains("COMPLETING")
    }

    /// Poll `ready` every 0.5 s; fail after `limit`, with the daemons' logs.
    fn wait_for(&mut self, what: &str, limit: Duration, mut ready: impl FnMut(&Self) -> bool) {
        let start = Instant::now();
        while !ready(self) {
            let exited = self
                .daemons
                .iter_mut()
                .find_map(|(name, child)| Some((*name, child.try_wait().ok()??)));
            if let Some((name, status)) = exited {
                panic!(
                    "{name} exited ({status}) while waiting for {what}:\n{}",
                    self.logs()
                );
            }
            assert!(
                start.elapsed() < limit,
                "timed out after {limit:?} waiting for {what}:\n{}",
                self.logs()
            );
            std::thread::sleep(Duration::from_millis(500));
        }
    }

    /// The last lines of every daemon log, for a failure message.
    fn logs(&self) -> String {
        let mut text = String::new();
        for e in fs::read_dir(self.dir.join("log")).unwrap().flatten() {
            let body = fs::read_to_string(e.path()).unwrap_or_default();
            let lines: Vec<&str> = body.lines().collect();
            let tail = lines[lines.len().saturating_sub(15)..].join("\n");
            text.push_str(&format!("--- {}\n{tail}\n", e.path().display()));
        }
        text
    }
}

impl Drop for Cluster {
    fn drop(&mut self) {
        let _ = self.slurm("scancel", &["--user=root"]);
        // slurmd, slurmctld, then munged: SIGTERM, then SIGKILL after 10 s.
        for (_, child) in self.daemons.iter_mut().rev() {
            let _ = Command::new("kill").arg(child.id().to_string()).status();
            let start = Instant::now();
            while child.try_wait().ok().flatten().is_none() {
                if start.elapsed() > Duration::from_secs(10) {
                    let _ = child.kill();
                    let _ = child.wait();
                    break;
                }
                std::thread::sleep(Duration::from_millis(100));
            }
        }
    }
}

/// Wall seconds one task should take on its own: beyond the 2-32 s in
/// which Slurm's signal comes, so that every task is stopped mid-run.
const TASK_SECONDS: f64 = 45.0;

/// The strains `S1,S2` of the two rates that make one task take about
/// `seconds` here: a 2000-step run of the same system measures the speed
/// (on a faster or less busy machine the tasks get longer strains, so that
/// Slurm's signal still comes mid-run). Steps of a task: `250 S1 + 500 S2`
/// (dt 0.2 at rates 2e-2 and 1e-2), with `S2 = 0.8 S1`.
///
/// The calibration runs through `srun`, so it gets the tasks' share of the
/// CPU: `slurmd` starts jobs at nice 0, and a calibration under `nice`
/// beside other work once measured a slow machine, sized the tasks too
/// short, and they finished before Slurm's signal. The speed is the run's
/// own (`run.json`'s `timing`), without start-up and plotting.
fn calibrated_strains(cluster: &Cluster, root: &Path, seconds: f64) -> String {
    let dir = root.join("calibration");
    let args = [
        "--ntasks=1",
        "--cpus-per-task=1",
        JAM,
        "run",
        "--out",
        dir.to_str().unwrap(),
        "--n",
        "1024",
        "--seed",
        "3",
        "--rate",
        "2e-2",
        "--strain",
        "8",
        "--transient",
        "0.5",
        "--corr-every",
        "0.02",
        "--window-every",
        "0.1",
        "--checkpoint-every",
        "0.5",
        "--centres",
        "4",
        "--threads",
        "1",
        "--quiet",
    ];
    ok(&cluster.slurm("srun", &args), "calibration run (srun)");
    let run: serde_json::Value =
        serde_json::from_str(&fs::read_to_string(dir.join("run.json")).unwrap()).unwrap();
    let timing = &run["timing"];
    let steps_per_s = timing["steps_this_session"].as_f64().unwrap()
        / timing["seconds_this_session"].as_f64().unwrap();
    assert!(
        steps_per_s.is_finite() && steps_per_s > 0.0,
        "calibration speed {steps_per_s} steps/s from {timing}"
    );
    let s1 = (seconds * steps_per_s / 650.0).ceil().max(20.0);
    format!("{s1},{}", 0.8 * s1)
}

fn jam(args: &[&str]) -> Output {
    Command::new(JAM).args(args).output().unwrap()
}

fn ok(out: &Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what}: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn a_campaign_run_as_a_slurm_array_with_requeues_collects_the_local_bits() {
    let tmp = tempfile::tempdir().unwrap();
    let root = tmp.path();
    let mut cluster = Cluster::start(root);

    let strains = std::env::var("JAM_TEST_SLURM_STRAINS")
        .unwrap_or_else(|_| calibrated_strains(&cluster, root, TASK_SECONDS));
    let (s1, s2) = strains.split_once(',').unwrap();
    let file = write_campaign(root, &campaign(s1, s2));
    let f = file.to_str().unwrap();
    let out = root.join("out");

    // The campaign run locally: both tasks at once, then collected.
    let started = Instant::now();
    let tasks: Vec<Child> = (0..2)
        .map(|i| {
            Command::new(JAM)
                .args(["campaign", "task", f, &i.to_string(), "--quiet"])
                .stdout(Stdio::null())
                .spawn()
                .unwrap()
        })
        .collect();
    for mut t in tasks {
        assert!(t.wait().unwrap().success(), "a local task failed");
    }
    let local_secs = started.elapsed().as_secs_f64();
    ok(&jam(&["campaign", "collect", f]), "local collect");
    let local = collected(&out);
    assert!(local.len() >= 12, "{} collected files", local.len());
    fs::rename(&out, root.join("local")).unwrap();

    // The same campaign as a Slurm array, in the same place.
    let plan = ok(&jam(&["campaign", "plan", f]), "plan");
    assert!(plan.contains("submit with: sbatch"), "{plan}");
    let script = out.join("campaign.sbatch");
    let sub = cluster.slurm("sbatch", &["--parsable", script.to_str().unwrap()]);
    let job = ok(&sub, "sbatch").trim().to_string();
    let started = Instant::now();
    let mut released = 0;
    let mut pending_since = std::collections::HashMap::new();
    cluster.wait_for(
        "the array's tasks to finish",
        Duration::from_secs(900),
        |c| {
            let q = c.slurm("squeue", &["-h", "-j", &job, "-o", "%i %T %r"]);
            let text = String::from_utf8_lossy(&q.stdout).into_owned();
            for line in text.lines() {
                let f: Vec<&str> = line.split_whitespace().collect();
                // A requeued task waits for its BeginTime (about 2 minutes):
                // release it once the node has cleaned up its last run (no
                // job COMPLETING on it) and 2 s after the requeue was seen
                // (released at once, a task was once launched while its old
                // run was still being torn down, and failed). The teardown
                // takes about 0.2 s (slurmd's log); a fixed 10 s wait before
                // made every 30 s cycle of signal and requeue a third idle.
                if let [id, "PENDING", "BeginTime"] = f.as_slice() {
                    let since = *pending_since
                        .entry(id.to_string())
                        .or_insert_with(Instant::now);
                    if since.elapsed() > Duration::from_secs(2) && !c.node_completing() {
                        let r = c.slurm(
                            "scontrol",
                            &["update", &format!("JobId={id}"), "StartTime=now"],
                        );
                        released += usize::from(r.status.success());
                        pending_since.remove(*id);
                    }
                } else if let [id, ..] = f.as_slice() {
                    pending_since.remove(*id);
                }
            }
            q.status.success() && text.trim().is_empty()
        },
    );
    let slurm_secs = started.elapsed().as_secs_f64();

    // Every array task completed, after at least one stop and requeue each.
    let shown = cluster.slurm("scontrol", &["-o", "show", "job", &job]);
    let shown = String::from_utf8_lossy(&shown.stdout).into_owned();
    let task_logs = || {
        (0..2)
            .map(|i| {
                fs::read_to_string(out.join(format!("slurm/task-{i}.log"))).unwrap_or_default()
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    for line in shown.lines() {
        assert!(
            line.contains("JobState=COMPLETED"),
            "{line}\n{}\n{}",
            task_logs(),
            cluster.logs()
        );
    }
    let mut requeues = Vec::new();
    for i in 0..2 {
        let log = fs::read_to_string(out.join(format!("slurm/task-{i}.log"))).unwrap_or_default();
        let n = log.matches("requeueing").count();
        assert!(n >= 1, "task {i} was never stopped and requeued:\n{log}");
        assert!(
            log.contains(&format!("task {i}: exit 0")),
            "task {i}:\n{log}"
        );
        requeues.push(n);
    }
    let status = ok(&jam(&["campaign", "status", f]), "status");
    assert!(status.contains("4 of 4 runs done"), "{status}");
    ok(&jam(&["campaign", "collect", f]), "collect");
    let slurm = collected(&out);
    assert_same_files(&local, &slurm, "between the local and the Slurm campaign");
    println!(
        "strains {s1},{s2}: local {local_secs:.0} s, Slurm {slurm_secs:.0} s, requeues per task {requeues:?}, begin times released {released}"
    );
}
