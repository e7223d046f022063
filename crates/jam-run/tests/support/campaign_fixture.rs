//! The campaign fixture shared by the campaign tests of `jam-run`
//! (`tests/campaign.rs`, the library) and `jam-cli` (`tests/slurm.rs`, the
//! `jam` binary on a real Slurm): the file they write and how they compare
//! what `collect` wrote. Included by `#[path = ...] mod campaign_fixture;`.

use std::fs;
use std::path::{Path, PathBuf};

/// The sampling every test campaign shares (`[run]` keys).
pub const SAMPLING: &str = "corr_every = 0.02\nwindow_every = 0.1\ncentres = 4\n";

/// A campaign file: `out = "out"`, two replicas, a `[run]` table of `run`
/// (`key = value` lines) and [`SAMPLING`], one chain at phi = 0.8433 of
/// `rates` (`(rate, strain, transient)` as the file writes them, one a
/// line) and a `[slurm]` table of `slurm`.
pub fn campaign_toml(run: &str, rates: &[(&str, &str, &str)], slurm: &str) -> String {
    let rates: String = rates
        .iter()
        .map(|(rate, strain, transient)| {
            format!("    {{ rate = {rate}, strain = {strain}, transient = {transient} }},\n")
        })
        .collect();
    format!(
        "\nout = \"out\"\nreplicas = 2\n\n[run]\n{run}{SAMPLING}\n[[chains]]\nphi = 0.8433\nrates = [\n{rates}]\n\n[slurm]\n{slurm}"
    )
}

/// Write `text` as `dir/campaign.toml`; its path.
pub fn write_campaign(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("campaign.toml");
    fs::write(&path, text).unwrap();
    path
}

/// Every file `collect` writes: `campaign.csv`, `campaign.json`, the power-law
/// plots and everything under `merged/`, by path relative to `out`, sorted.
pub fn collected(out: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut files = Vec::new();
    let mut stack = vec![out.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            let rel = p.strip_prefix(out).unwrap().to_path_buf();
            if p.is_dir() {
                if rel.starts_with("merged") {
                    stack.push(p);
                }
            } else if rel.starts_with("merged")
                || rel
                    .extension()
                    .is_some_and(|x| x == "svg" || x == "csv" || x == "json")
            {
                files.push((rel, fs::read(&p).unwrap()));
            }
        }
    }
    files.sort();
    files
}

/// Two [`collected`] sets hold the same files, bit for bit; `between` ends
/// the failure message ("between the two campaigns").
pub fn assert_same_files(a: &[(PathBuf, Vec<u8>)], b: &[(PathBuf, Vec<u8>)], between: &str) {
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for ((path, x), (_, y)) in a.iter().zip(b) {
        assert!(x == y, "{} differs {between}", path.display());
    }
}
