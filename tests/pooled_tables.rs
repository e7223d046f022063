//! The pooled measurements under docs/data/chain-65536 (docs/pool_runs.sh)
//! are what their committed blocks give: for every `blocks.json` there,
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
        let path = dir.join("blocks.json");
        if !path.exists() {
            continue;
        }
        pools += 1;
        let name = dir.display();
        let set = BlockSet::load(&path, BlockFilter::Full).unwrap();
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
    assert!(pools > 0, "no blocks.json under {}", data.display());
}
