//! `jam campaign plan|task|status|collect FILE`: a campaign described by
//! one TOML file, run as a Slurm job array (docs/cluster.md,
//! `jam_run::campaign`).

use std::path::PathBuf;
use std::time::Duration;

use clap::{Args, Subcommand};
use jam_run::RunError;
use jam_run::campaign::{self, Campaign, CampaignError, RunState};

/// `jam campaign ...`.
#[derive(Args)]
pub struct CampaignCli {
    #[command(subcommand)]
    command: CampaignCommand,
}

#[derive(Subcommand)]
enum CampaignCommand {
    /// List the tasks and write the Slurm array script OUT/campaign.sbatch.
    Plan {
        /// The campaign file (TOML).
        file: PathBuf,
    },
    /// Run or resume one task (one chain of one replica); SIGTERM or
    /// SIGINT: checkpoint and exit 1, run it again to continue.
    Task {
        /// The campaign file (TOML).
        file: PathBuf,
        /// The task's index in the plan ($SLURM_ARRAY_TASK_ID).
        index: usize,
        /// Worker threads (default: the campaign's `[run] threads`, else all cores).
        #[arg(long)]
        threads: Option<usize>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Stop with a checkpoint after this many steps of each run (for tests).
        #[arg(long, hide = true)]
        stop_after: Option<u64>,
    },
    /// Where every run stands: done, running, stalled, failed, not started.
    Status {
        /// The campaign file (TOML).
        file: PathBuf,
        /// Seconds without a new checkpoint after which a locked run counts as stalled.
        #[arg(long, default_value_t = 3600)]
        stalled_after: u64,
        /// Print JSON instead of a table.
        #[arg(long)]
        json: bool,
    },
    /// Merge the replicas of every rate, tabulate (campaign.csv,
    /// campaign.json) and fit the power laws against the rate.
    Collect {
        /// The campaign file (TOML).
        file: PathBuf,
    },
}

fn load(file: &std::path::Path) -> Result<Campaign, String> {
    Campaign::load(file).map_err(|e| e.to_string())
}

/// Run one `jam campaign` command; the text to print, or one line of error.
pub fn campaign(cli: CampaignCli) -> Result<String, String> {
    match cli.command {
        CampaignCommand::Plan { file } => {
            let c = load(&file)?;
            let jam = std::env::current_exe()
                .map_err(|e| format!("cannot find the jam program's path: {e}"))?;
            let script = campaign::write_sbatch(&c, &jam).map_err(|e| e.to_string())?;
            let mut text = String::from("task  phi  replica  seed  runs (in order)\n");
            for t in campaign::plan(&c) {
                let dirs: Vec<String> = t.dirs.iter().map(|d| d.display().to_string()).collect();
                text.push_str(&format!(
                    "{}  {}  {}  {}  {}\n",
                    t.index,
                    t.phi,
                    t.replica,
                    t.seed,
                    dirs.join(" ")
                ));
            }
            text.push_str(&format!("submit with: sbatch {}", script.display()));
            Ok(text)
        }
        CampaignCommand::Task {
            file,
            index,
            threads,
            quiet,
            stop_after,
        } => {
            let c = load(&file)?;
            let opts = crate::control::run_options(c.out.clone(), quiet, stop_after)?;
            let rows = crate::with_threads(threads.or(c.run.threads), || {
                campaign::run_task(&c, index, &opts).map_err(|e| match e {
                    CampaignError::Run(RunError::Stopped {
                        step,
                        total,
                        strain,
                        dir,
                    }) => format!(
                        "task {index} stopped at step {step} of {total} (strain {strain:.6}) in {dir}; checkpoint written: continue with `jam campaign task {} {index}`",
                        file.display()
                    ),
                    e => e.to_string(),
                })
            })?;
            let rates: Vec<String> = rows.iter().map(|(r, _)| r.to_string()).collect();
            Ok(format!(
                "task {index} finished: rates {} done",
                rates.join(", ")
            ))
        }
        CampaignCommand::Status {
            file,
            stalled_after,
            json,
        } => {
            let c = load(&file)?;
            let rows = campaign::status(&c, Duration::from_secs(stalled_after));
            if json {
                return serde_json::to_string_pretty(&rows).map_err(|e| e.to_string());
            }
            let mut text = String::from("task  phi  rate  seed  state  dir\n");
            let mut done = 0;
            for r in &rows {
                done += usize::from(r.state == RunState::Done);
                text.push_str(&format!(
                    "{}  {}  {:e}  {}  {}  {}\n",
                    r.task,
                    r.phi,
                    r.rate,
                    r.seed,
                    r.state,
                    r.dir.display()
                ));
            }
            text.push_str(&format!("{done} of {} runs done", rows.len()));
            Ok(text)
        }
        CampaignCommand::Collect { file } => {
            let c = load(&file)?;
            let result = campaign::collect(&c).map_err(|e| e.to_string())?;
            Ok(format!(
                "{}\nresults in {}",
                serde_json::to_string_pretty(&result["power_laws"]).unwrap_or_default(),
                c.out.join("campaign.csv").display()
            ))
        }
    }
}
