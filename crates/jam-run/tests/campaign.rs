//! Campaigns (`jam_run::campaign`): the file format and its one-line
//! refusals, the plan's tasks, and a tiny campaign run task by task and
//! collected, whose collected files do not depend on the order of the
//! tasks, on their thread counts or on interruptions (bit for bit).

#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::fs;
use std::path::Path;
use std::time::Duration;

use jam_run::campaign::{self, Campaign, CampaignError, RunState};
use jam_run::{RunError, RunOptions};

#[path = "support/campaign_fixture.rs"]
mod campaign_fixture;
use campaign_fixture::{assert_same_files, campaign_toml, collected, write_campaign as write};

/// A tiny campaign: N = 128, one phi, two rates, two replicas (4 runs of
/// 300 and 200 steps).
fn tiny() -> String {
    campaign_toml(
        "n = 128\nseed = 1\ncheckpoint_every = 0.1\n",
        &[("5e-3", "0.4", "0.1"), ("1e-2", "0.6", "0.1")],
        "time = \"00:10:00\"\ncpus_per_task = 2\npartition = \"short\"\nsignal_lead = 90\n",
    )
}

fn load_err(text: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let e = Campaign::load(&write(tmp.path(), text)).unwrap_err();
    let msg = e.to_string();
    assert_eq!(msg.lines().count(), 1, "not one line: {msg}");
    msg
}

#[test]
fn a_campaign_file_is_read_and_planned_as_one_task_per_chain_and_replica() {
    let tmp = tempfile::tempdir().unwrap();
    let two_phis = tiny().replace(
        "[slurm]",
        "[[chains]]\nphi = 0.85\nrates = [{ rate = 1e-2, strain = 0.6, transient = 0.1 }]\n\n[slurm]",
    );
    let c = Campaign::load(&write(tmp.path(), &two_phis)).unwrap();
    assert_eq!(c.out, std::path::absolute(tmp.path().join("out")).unwrap());
    assert_eq!(c.run.n, 128);
    // Unset keys keep RunConfig's defaults.
    assert_eq!(c.run.dt, jam_run::RunConfig::default().dt);
    let tasks = campaign::plan(&c);
    assert_eq!(tasks.len(), 4);
    let t = &tasks[1];
    assert_eq!((t.index, t.phi, t.replica, t.seed), (1, 0.8433, 1, 2));
    // Running order: the largest rate first, whatever the file's order.
    assert_eq!(
        t.dirs,
        vec![
            c.out.join("seed-2/phi-0.8433/rate-1e-2"),
            c.out.join("seed-2/phi-0.8433/rate-5e-3")
        ]
    );
    assert_eq!(
        (tasks[2].phi, tasks[2].seed, tasks[2].dirs.len()),
        (0.85, 1, 1)
    );

    let script = campaign::sbatch_script(&c, Path::new("/opt/jam")).unwrap();
    for line in [
        "#SBATCH --array=0-3",
        "#SBATCH --time=00:10:00",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=short",
        "#SBATCH --requeue",
        "#SBATCH --signal=B:TERM@90",
        "#SBATCH --open-mode=append",
        "jam='/opt/jam'",
        r#""$jam" campaign task "$campaign" "$task""#,
        r#"scontrol requeue "${SLURM_ARRAY_JOB_ID}_${task}""#,
    ] {
        assert!(script.contains(line), "no {line:?} in\n{script}");
    }
    assert_eq!(campaign::parse_slurm_time("1-02:03:04"), Some(93784));
    assert_eq!(campaign::parse_slurm_time("5"), Some(300));
    assert_eq!(campaign::parse_slurm_time("1:x"), None);
}

#[test]
fn bad_campaign_files_are_refused_in_one_line_naming_the_key() {
    let cases: [(String, &str); 11] = [
        (tiny().replace("replicas = 2", "replicas = 2\nreplica = 3"), "unknown field `replica`"),
        (tiny().replace("centres = 4", "centres = 4\ncenters = 4"), "unknown field `centers`"),
        (tiny().replace("strain = 0.4", "strain = inf"), "chains[0].rates[0] strain must be a finite number > 0, got inf"),
        (tiny().replace("strain = 0.4", "strain = -1.0"), "chains[0].rates[0] strain must be a finite number > 0"),
        (tiny().replace("seed = 1", "seed = 1\ndt = nan"), "[run] dt must be a finite number > 0, got NaN"),
        (tiny().replace("rate = 5e-3", "rate = 1e-2"), "rate 0.01 is given twice for phi 0.8433"),
        (tiny().replace("transient = 0.1 },\n    { rate = 1e-2", "transient = 0.4 },\n    { rate = 1e-2"), "--transient (0.4) must be below --strain (0.4)"),
        (
            tiny().replace(
                "rates = [\n    { rate = 5e-3, strain = 0.4, transient = 0.1 },\n    { rate = 1e-2, strain = 0.6, transient = 0.1 },\n]",
                "rates = []",
            ),
            "chains[0] (phi 0.8433): rates is empty",
        ),
        (tiny().replace("phi = 0.8433", "phi = 0.8433\nfrom = \"start.xyz\""), "every replica would start from the same `from` file"),
        (tiny().replace("time = \"00:10:00\"", "time = \"ten minutes\""), "[slurm] time must be"),
        (tiny().replace("strain = 0.4,", "strain = \"0.4\","), "line 16"),
    ];
    for (text, want) in &cases {
        let msg = load_err(text);
        assert!(msg.contains(want), "{want:?} not in {msg:?}");
        assert!(msg.contains("campaign.toml"), "no file named in {msg:?}");
    }
    let tmp = tempfile::tempdir().unwrap();
    let e = Campaign::load(&tmp.path().join("missing.toml")).unwrap_err();
    assert!(matches!(e, CampaignError::Read { .. }), "{e}");
    let c = Campaign::load(&write(tmp.path(), &tiny())).unwrap();
    let e = campaign::run_task(&c, 4, &RunOptions::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "task 4 does not exist: the campaign has 2 tasks, 0 to 1"
    );
}

/// Run every task of the campaign in `order`, with `threads` threads,
/// stopping every run after `stop_after` steps (when given) and running
/// the task again until it finishes, as a requeued Slurm task would.
fn run_all(c: &Campaign, order: &[usize], threads: usize, stop_after: Option<u64>) -> usize {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let mut stops = 0;
    for &i in order {
        let opts = RunOptions {
            stop_after,
            ..RunOptions::default()
        };
        loop {
            match pool.install(|| campaign::run_task(c, i, &opts)) {
                Ok(rows) => {
                    assert_eq!(rows.len(), 2);
                    break;
                }
                Err(CampaignError::Run(RunError::Stopped { .. })) => stops += 1,
                Err(e) => panic!("task {i}: {e}"),
            }
            assert!(stops < 100, "task {i} does not finish");
        }
    }
    stops
}

#[test]
fn a_tiny_campaign_collects_the_same_bits_in_any_task_order_thread_count_or_interruption() {
    let tmp = tempfile::tempdir().unwrap();
    let c = Campaign::load(&write(tmp.path(), &tiny())).unwrap();
    let long = Duration::from_secs(3600);
    assert!(
        campaign::status(&c, long)
            .iter()
            .all(|r| r.state == RunState::NotStarted)
    );
    let e = campaign::collect(&c).unwrap_err();
    assert!(
        e.to_string()
            .contains("is not started: collect needs every run finished"),
        "{e}"
    );

    // First: task 0 then 1, one thread, no interruption.
    assert_eq!(run_all(&c, &[0, 1], 1, None), 0);
    let status = campaign::status(&c, long);
    assert_eq!(status.len(), 4);
    assert!(
        status.iter().all(|r| r.state == RunState::Done),
        "{status:?}"
    );
    let result = campaign::collect(&c).unwrap();
    let runs = result["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["rate"], 1e-2);
    assert_eq!(runs[0]["replicas"], 2);
    assert_eq!(runs[0]["merged"], "merged/phi-0.8433/rate-1e-2");
    assert_eq!(runs[0]["summary"]["R"], 2);
    assert!(runs[1]["summary"]["p"]["mean"].as_f64().unwrap() > 0.0);
    assert_eq!(result["power_laws"].as_array().unwrap().len(), 5);
    let csv = fs::read_to_string(c.out.join("campaign.csv")).unwrap();
    assert_eq!(csv.lines().count(), 3, "{csv}");
    assert!(csv.starts_with("phi,rate,model,E,E_err,p,p_err"));
    let first = collected(&c.out);
    assert!(
        first.len() >= 12,
        "{:?}",
        first.iter().map(|f| &f.0).collect::<Vec<_>>()
    );

    // Again in the same place: task 1 then 0, two threads, every run
    // stopped every 70 steps and resumed.
    fs::rename(&c.out, tmp.path().join("first")).unwrap();
    let stops = run_all(&c, &[1, 0], 2, Some(70));
    assert!(stops >= 8, "{stops} stops");
    // A stopped run, unlocked, is stalled until its task runs again.
    campaign::collect(&c).unwrap();
    let second = collected(&c.out);
    assert_same_files(&first, &second, "between the two campaigns");
}

#[test]
fn status_tells_stalled_and_failed_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let c = Campaign::load(&write(tmp.path(), &tiny())).unwrap();
    let opts = RunOptions {
        stop_after: Some(20),
        ..RunOptions::default()
    };
    let e = campaign::run_task(&c, 0, &opts).unwrap_err();
    assert!(
        matches!(e, CampaignError::Run(RunError::Stopped { .. })),
        "{e}"
    );
    let status = campaign::status(&c, Duration::from_secs(3600));
    match &status[0].state {
        RunState::Stalled {
            step,
            total,
            locked,
            ..
        } => assert_eq!((*step, *total, *locked), (20, 300, false)),
        s => panic!("{s:?}"),
    }
    assert_eq!(status[1].state, RunState::NotStarted);
    // A run directory that another campaign filled with other parameters:
    // the task fails, and status shows the recorded reason.
    let dir = &campaign::plan(&c)[1].dirs[0];
    fs::create_dir_all(dir).unwrap();
    let other = jam_run::RunConfig {
        n: 64,
        ..jam_run::RunConfig::default()
    };
    fs::write(
        dir.join("run.json"),
        serde_json::json!({ "config": other }).to_string(),
    )
    .unwrap();
    let e = campaign::run_task(&c, 1, &RunOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("holds a run with other parameters"),
        "{e}"
    );
    let status = campaign::status(&c, Duration::from_secs(3600));
    match &status[2].state {
        RunState::Failed { message } => {
            assert!(message.contains("n 64 there, 128 asked"), "{message}")
        }
        s => panic!("{s:?}"),
    }
}
