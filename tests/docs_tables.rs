//! The performance tables in the docs are the output of their committed
//! scripts on their committed raw data (docs/performance.md, "Raw data"):
//! each summary script is run on its JSON lines and every table row it
//! prints must appear, character for character, in the page that quotes
//! it. A number edited by hand, or raw data replaced without regenerating
//! the table, fails here.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Stdio};

/// `python3 docs/SCRIPT < docs/INPUT`, its table rows (lines starting
/// `| ` followed by a digit or a code name; headers and rules excluded).
fn rows(script: &str, input: &str) -> Vec<String> {
    let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("docs");
    let out = Command::new("python3")
        .arg(docs.join(script))
        .stdin(std::fs::File::open(docs.join(input)).unwrap())
        .stderr(Stdio::inherit())
        .output()
        .expect("python3 (the docs' scripts need it; `env` lists it on every machine)");
    assert!(out.status.success(), "{script} < {input} failed");
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<String> = text
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| N |") && !l.starts_with("| code |"))
        .map(str::to_string)
        .collect();
    assert!(!rows.is_empty(), "{script} < {input} printed no table rows");
    rows
}

fn page(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("docs")
            .join(name),
    )
    .unwrap()
}

fn assert_quoted(page_name: &str, script: &str, input: &str) {
    let text = page(page_name);
    for row in rows(script, input) {
        assert!(
            text.contains(&row),
            "docs/{page_name} does not quote this row of `python3 docs/{script} < docs/{input}`:\n{row}"
        );
    }
}

#[test]
fn run_12_tables_are_their_scripts_output() {
    let p = "performance.md";
    assert_quoted(p, "measure-performance.py", "performance-run12.jsonl");
    assert_quoted(p, "performance_split.py", "performance-run12.jsonl");
    assert_quoted(p, "measure-warm-up.py", "performance-run12-warm-up.jsonl");
    assert_quoted(p, "measure-skin.py", "performance-run12-skin.jsonl");
}

/// The history quotes the full tables of runs 4 and 8–11 (runs 1–3 and
/// 5–7 only as condensed summaries of their ratios).
#[test]
fn history_tables_are_their_scripts_output() {
    for k in [4, 8, 9, 10, 11] {
        assert_quoted(
            "performance-history.md",
            "measure-performance.py",
            &format!("performance-run{k}.jsonl"),
        );
    }
}

#[test]
fn campaign_budgets_are_their_scripts_output() {
    let p = "reproduction.md";
    assert_quoted(p, "campaign_budget.py", "campaigns/ell-65536.toml");
    assert_quoted(p, "campaign_budget.py", "campaigns/ell-262144.toml");
}
