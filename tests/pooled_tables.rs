//! The pooled measurements under docs/data/chain-65536 (docs/pool_runs.sh)
//! are what their committed blocks give: for every pool there (a directory
//! with a `blocks.json` or blocks files `blocks-NN-RUN.json`, one per run),
//! the pooled line and window tables of its blocks are its directory's
//! `corr.csv` and `windows.csv` byte for byte, and the fit of its blocks by
//! the current protocol, with the jackknife over every block, is its
//! `fit-current.json`. A table or fit edited by hand, blocks replaced
//! without rerunning the script, or a protocol change not carried into the
//! committed fits, fails here (rerun docs/pool_runs.sh on the blocks files).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use jam::fit::Protocol;
use jam::run::blocks::{BlockFilter, BlockSet};

fn csv(write: impl FnOnce(&mut Vec<u8>) -> std::io::Result<()>) -> String {
    let mut out = Vec::new();
    write(&mut out).unwrap();
    String::from_utf8(out).unwrap()
}

#[test]
fn every_committed_pool_is_its_blocks_tables_and_fit() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/data/chain-65536");
    let mut pools = 0;
    for entry in std::fs::read_dir(&data).unwrap() {
        let dir = entry.unwrap().path();
        let files = std::fs::read_dir(&dir)
            .unwrap()
            .map(|f| f.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|f| f == "blocks.json" || (f.starts_with("blocks-") && f.ends_with(".json")))
            .count();
        if files == 0 {
            continue;
        }
        pools += 1;
        let name = dir.display();
        // The directory as BlockSet::load pools it (its blocks files in name
        // order): what docs/pool_runs.sh and every script read.
        let set = BlockSet::load(&dir, BlockFilter::Full).unwrap();
        let run_lines = set.sources.len();
        assert!(
            run_lines >= files,
            "{name}: {files} files, {run_lines} source lines"
        );
        let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap();
        let line = set.line_table().unwrap();
        assert!(
            csv(|w| line.to_csv(w)) == read("corr.csv"),
            "{name}: corr.csv"
        );
        let windows = set.window_table().unwrap();
        assert!(
            csv(|w| windows.to_csv(w)) == read("windows.csv"),
            "{name}: windows.csv"
        );
        let fit = set.fit(&Protocol::PAPER).unwrap();
        let committed: serde_json::Value = serde_json::from_str(&read("fit-current.json")).unwrap();
        assert_eq!(
            serde_json::to_value(&fit.summary).unwrap(),
            committed,
            "{name}: fit-current.json"
        );
        assert_eq!(
            fit.summary.jackknife_blocks,
            Some(set.line_blocks.len()),
            "{name}"
        );
    }
    assert!(pools > 0, "no blocks files under {}", data.display());
}
