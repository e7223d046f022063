//! `jam fit FILE.csv`: fit a correlation function from a CSV table.

use std::path::Path;

use jam_fit::{fit_exp1, fit_exp2, fit_protocol};
use serde_json::{Value, json};

use crate::fitting::{outcome_json, status_json};

/// Parse the CSV: a column `x`, the value column, an optional `sigma`.
pub fn read_table(
    text: &str,
    column: &str,
) -> Result<(Vec<f64>, Vec<f64>, Option<Vec<f64>>), String> {
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.starts_with('#'));
    let (_, header) = lines.next().ok_or("the CSV file is empty")?;
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let find = |n: &str| names.iter().position(|h| *h == n);
    let ix = find("x").ok_or("the CSV header has no column `x`")?;
    let iy = find(column).ok_or_else(|| {
        format!("the CSV header has no column `{column}` (choose one with --column)")
    })?;
    let is = find("sigma");
    let (mut x, mut y, mut s) = (Vec::new(), Vec::new(), Vec::new());
    for (no, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |i: usize, what: &str| -> Result<f64, String> {
            let c = cells
                .get(i)
                .ok_or_else(|| format!("line {}: missing column {what}", no + 1))?;
            c.parse::<f64>()
                .map_err(|_| format!("line {}: `{c}` is not a number ({what})", no + 1))
        };
        x.push(get(ix, "x")?);
        y.push(get(iy, column)?);
        if let Some(i) = is {
            s.push(get(i, "sigma")?);
        }
    }
    Ok((x, y, is.map(|_| s)))
}

/// Fit and return the report as JSON.
pub fn fit_file(
    path: &Path,
    column: &str,
    l: f64,
    model: &str,
    range: Option<(f64, f64)>,
) -> Result<Value, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let (x, y, s) = read_table(&text, column)?;
    // Rows with NaN (no pairs) carry no information: drop them, and the x = 0 row.
    let keep: Vec<usize> = (0..x.len())
        .filter(|&k| x[k] > 0.0 && y[k].is_finite())
        .collect();
    if keep.len() != x.len() && keep.len() + 1 < x.len() {
        // More than the x = 0 row dropped: fine, but only NaN values may be dropped.
        if let Some(k) = (0..x.len()).find(|&k| !y[k].is_finite() && !y[k].is_nan()) {
            return Err(format!("row {}: value {} is not finite", k + 1, y[k]));
        }
    }
    let xs: Vec<f64> = keep.iter().map(|&k| x[k]).collect();
    let ys: Vec<f64> = keep.iter().map(|&k| y[k]).collect();
    let ss: Option<Vec<f64>> = s.map(|s| keep.iter().map(|&k| s[k]).collect());
    let sig = ss.as_deref();
    let e = |e: jam_fit::FitError| e.to_string();
    let report = |params: Value, stderr: Value, status: Value, extra: Value| json!({ "params": params, "stderr": stderr, "status": status, "details": extra });
    match model {
        "exp2" => {
            let r = fit_exp2(&xs, &ys, sig, l, range).map_err(e)?;
            Ok(report(
                json!({"A": r.params.a, "xi": r.params.xi, "B": r.params.b, "ell": r.params.ell}),
                json!({"A": r.stderr.a, "xi": r.stderr.xi, "B": r.stderr.b, "ell": r.stderr.ell}),
                status_json(&r.status),
                json!({"model": "exp2", "chi2_per_dof": r.chi2_per_dof, "n_points": r.n_points, "range": [r.range.0, r.range.1], "converged": r.converged, "error_source": format!("{:?}", r.error_source)}),
            ))
        }
        "exp1" => {
            let r = fit_exp1(&xs, &ys, sig, l, range).map_err(e)?;
            Ok(report(
                json!({"A": r.params.a, "xi": r.params.xi, "Bbar": r.params.b_bar}),
                json!({"A": r.stderr.a, "xi": r.stderr.xi, "Bbar": r.stderr.b_bar}),
                status_json(&r.status),
                json!({"model": "exp1", "chi2_per_dof": r.chi2_per_dof, "n_points": r.n_points, "range": [r.range.0, r.range.1], "converged": r.converged, "error_source": format!("{:?}", r.error_source)}),
            ))
        }
        "auto" => {
            let o = fit_protocol(&xs, &ys, sig, l).map_err(e)?;
            let full = outcome_json(&o);
            let chosen = if full["model"] == "exp1" {
                &full["exp1"]
            } else {
                &full["exp2"]
            };
            let mut params = chosen["params"].clone();
            let mut stderr = chosen["stderr"].clone();
            for v in [&mut params, &mut stderr] {
                if let Value::Object(m) = v {
                    let renamed: serde_json::Map<String, Value> = m
                        .iter()
                        .map(|(k, v)| {
                            (
                                match k.as_str() {
                                    "a" => "A",
                                    "b" => "B",
                                    "b_bar" => "Bbar",
                                    o => o,
                                }
                                .to_string(),
                                v.clone(),
                            )
                        })
                        .collect();
                    *v = Value::Object(renamed);
                }
            }
            Ok(report(params, stderr, chosen["status"].clone(), full))
        }
        other => Err(format!("--model must be exp2, exp1 or auto, got {other}")),
    }
}
