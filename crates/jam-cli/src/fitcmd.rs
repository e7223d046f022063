//! `jam fit FILE.csv`: fit a correlation function from a CSV table.

use std::path::Path;

use jam_fit::{Protocol, fit_exp1, fit_exp2, fit_power, fit_protocol_with};
use serde_json::{Value, json};

use jam_run::fitting::{outcome_json, status_json};

/// The box side `L` of the run a table came from: `summary.json` or
/// `run.json` in the same directory (written since jam records L there).
fn box_side_beside(path: &Path) -> Option<f64> {
    let dir = path.parent()?;
    ["summary.json", "run.json"].iter().find_map(|name| {
        let text = std::fs::read_to_string(dir.join(name)).ok()?;
        let v: Value = serde_json::from_str(&text).ok()?;
        v.get("L")?.as_f64().filter(|l| l.is_finite() && *l > 0.0)
    })
}

/// Fit and return the report as JSON.
pub fn fit_file(
    path: &Path,
    column: &str,
    l: Option<f64>,
    model: &str,
    range: Option<(f64, f64)>,
) -> Result<Value, String> {
    // Checked before the file is read, so a wrong option is what the user
    // hears about first. `None`: the power fit, which needs no box side.
    let l = match (model, l.or_else(|| box_side_beside(path))) {
        ("power", _) => None,
        ("exp2" | "exp1" | "auto", Some(l)) => Some(l),
        ("exp2" | "exp1" | "auto", None) => {
            return Err(format!(
                "--model {model} needs the box side --L (or a summary.json or run.json with L beside the file)"
            ));
        }
        (other, _) => return Err(unknown_model(other)),
    };
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let t = jam_fit::read_table(&text, column).map_err(|e| format!("{}: {e}", path.display()))?;
    let (x, y, s) = (t.x, t.y, t.sigma);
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
    let e = |e: jam_fit::FitError| e.to_string();
    let Some(l) = l else {
        return power(&xs, &ys, ss.as_deref(), range).map_err(e);
    };
    let sig = ss.as_deref();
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
            let o = fit_protocol_with(&xs, &ys, sig, l, &Protocol::PAPER).map_err(e)?;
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
        other => Err(unknown_model(other)),
    }
}

/// `y = c x^a` over the points with `x` in `range` (all without one),
/// sorted by `x` first (a table of rates is usually largest first).
fn power(
    x: &[f64],
    y: &[f64],
    sigma: Option<&[f64]>,
    range: Option<(f64, f64)>,
) -> Result<Value, jam_fit::FitError> {
    let mut order: Vec<usize> = (0..x.len())
        .filter(|&k| range.is_none_or(|(lo, hi)| (lo..=hi).contains(&x[k])))
        .collect();
    order.sort_by(|&a, &b| x[a].total_cmp(&x[b]));
    let pick = |v: &[f64]| order.iter().map(|&k| v[k]).collect::<Vec<f64>>();
    let (xs, ys) = (pick(x), pick(y));
    let ss = sigma.map(pick);
    let r = fit_power(&xs, &ys, ss.as_deref())?;
    Ok(json!({
        "params": {"c": r.params.c, "a": r.params.a},
        "stderr": {"c": r.stderr.c, "a": r.stderr.a},
        "status": status_json(&r.status),
        "details": {"model": "power", "chi2_per_dof": r.chi2_per_dof, "n_points": r.n_points, "range": [r.range.0, r.range.1], "scaled_by_chi2": r.scaled_by_chi2, "error_source": format!("{:?}", r.error_source)},
    }))
}

fn unknown_model(model: &str) -> String {
    format!("--model must be exp2, exp1, auto or power, got {model}")
}
