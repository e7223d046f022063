//! CSV tables compared as numbers, shared by the pooling tests of
//! `jam-run` (`tests/merge.rs`, `tests/blocks.rs`). Included by
//! `#[path = "support/tables.rs"] mod tables;`.

/// The rows of a CSV table as numbers (`NaN` parses), with its header.
pub fn table(text: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

/// Relative agreement, NaN matching NaN.
pub fn close(a: f64, b: f64, rel: f64) -> bool {
    (a.is_nan() && b.is_nan()) || (a - b).abs() <= rel * a.abs().max(b.abs()).max(1e-300)
}

/// Two CSV tables with the same header, the same shape and every number
/// within `rel` of the other's.
pub fn assert_tables_close(a: &str, b: &str, rel: f64) {
    let ((ha, ra), (hb, rb)) = (table(a), table(b));
    assert_eq!(ha, hb, "headers");
    assert_eq!(ra.len(), rb.len(), "rows");
    for (x, y) in ra.iter().zip(&rb) {
        assert_eq!(x.len(), y.len(), "columns");
        for (u, v) in x.iter().zip(y) {
            assert!(close(*u, *v, rel), "{x:?} vs {y:?}");
        }
    }
}
