//! `jam sweep`: chains of runs from the largest rate to the smallest, each
//! starting from the previous rate's final configuration, then power-law
//! fits against the rate. A stopped sweep resumes where it stopped.

use std::path::{Path, PathBuf};

use jam_fit::fit_power;
use serde_json::{Value, json};

use crate::RunError;
use crate::files::{read_json, write_atomic, write_json};
use crate::plots::{Series, plot};
use crate::run::{self, RunConfig, RunOptions};

/// Directory of one run of the sweep.
pub fn run_dir(out: &Path, phi: f64, rate: f64) -> PathBuf {
    out.join(format!("phi-{phi}"))
        .join(format!("rate-{rate:e}"))
}

/// Run (or resume) the whole sweep: for every `phi`, the `rates` from the
/// largest to the smallest, each run starting from the previous rate's last
/// configuration, in `out/phi-PHI/rate-RATE`; then `sweep.csv`,
/// `sweep.json` and the power-law fits against the rate.
///
/// # Errors
/// As [`run::start`]; also when a rate's directory holds a run with other
/// parameters.
pub fn sweep(
    base: &RunConfig,
    phis: &[f64],
    rates: &[f64],
    out: &Path,
    quiet: bool,
) -> Result<Value, RunError> {
    if rates.is_empty() || phis.is_empty() {
        return Err(RunError::Failed(
            "--rates and --phis need at least one value each".into(),
        ));
    }
    let mut rates = rates.to_vec();
    rates.sort_by(|a, b| b.abs().total_cmp(&a.abs()));
    let mut rows = Vec::new();
    for &phi in phis {
        let mut from = base.from.clone();
        for &rate in &rates {
            let dir = run_dir(out, phi, rate);
            let opts = RunOptions {
                out: dir.clone(),
                quiet,
                stop_after: None,
            };
            let wanted = RunConfig {
                phi,
                rate,
                from: from.clone(),
                ..base.clone()
            };
            same_parameters(&dir, &wanted)?;
            let summary: Value = if dir.join("summary.json").exists() {
                read_json(&dir.join("summary.json"))?
            } else if dir.join("checkpoint.json").exists() || dir.join("run.json").exists() {
                // A run.json without a checkpoint is a run killed before its
                // first checkpoint: resume starts it over with its saved
                // parameters (the same bits).
                run::resume(&opts)?
            } else {
                run::start(wanted, &opts)?
            };
            if !quiet {
                eprintln!("phi {phi} rate {rate:e}: done ({})", dir.display());
            }
            from = Some(dir.join("checkpoint.xyz").display().to_string());
            rows.push((phi, rate, summary));
        }
    }
    Ok(write_outputs(out, &rows)?)
}

/// A rate directory already holding a run (finished or not) must hold one
/// with the parameters asked for now, so that a re-run sweep never mixes
/// runs of other options into its table. The starting file is not compared
/// (a moved sweep directory names it by another path).
fn same_parameters(dir: &Path, wanted: &RunConfig) -> Result<(), String> {
    let path = dir.join("run.json");
    if !path.exists() {
        return Ok(());
    }
    let saved: Value = read_json(&path)?;
    let mut saved = saved.get("config").cloned().unwrap_or(Value::Null);
    let mut wanted = serde_json::to_value(wanted).map_err(|e| e.to_string())?;
    for v in [&mut saved, &mut wanted] {
        if let Some(map) = v.as_object_mut() {
            map.remove("from");
            // Runs from before `window_every` took windows at every
            // correlation frame: the same as asking for that interval.
            if !map.contains_key("window_every")
                && let Some(corr) = map.get("corr_every").cloned()
            {
                map.insert("window_every".into(), corr);
            }
        }
    }
    if saved == wanted {
        return Ok(());
    }
    let differ: Vec<String> = wanted
        .as_object()
        .into_iter()
        .flatten()
        .filter(|(k, v)| saved.get(k.as_str()) != Some(v))
        .map(|(k, v)| {
            let old = saved
                .get(k.as_str())
                .map_or("none".into(), Value::to_string);
            format!("{k} {old} there, {v} asked")
        })
        .collect();
    Err(format!(
        "{} holds a run with other parameters ({}); re-run with its options or choose another --out",
        dir.display(),
        if differ.is_empty() {
            "unreadable config".to_string()
        } else {
            differ.join(", ")
        }
    ))
}

fn get(v: &Value, path: &[&str]) -> Option<f64> {
    let mut cur = v;
    for p in path {
        cur = cur.get(p)?;
    }
    cur.as_f64()
}

fn write_outputs(out: &Path, rows: &[(f64, f64, Value)]) -> Result<Value, String> {
    let cols: [(&str, &[&str]); 17] = [
        ("E", &["E", "mean"]),
        ("E_err", &["E", "error"]),
        ("p", &["p", "mean"]),
        ("p_err", &["p", "error"]),
        ("sigma", &["sigma", "mean"]),
        ("sigma_err", &["sigma", "error"]),
        ("p_over_rate", &["p_over_rate", "mean"]),
        ("p_over_rate_err", &["p_over_rate", "error"]),
        ("xi", &["fit", "xi"]),
        ("xi_err", &["fit", "xi_error"]),
        ("xi_sys", &["fit", "xi_systematic"]),
        ("ell", &["fit", "ell"]),
        ("ell_err", &["fit", "ell_error"]),
        ("ell_sys", &["fit", "ell_systematic"]),
        ("B_over_A", &["fit", "B_over_A"]),
        ("B_over_A_err", &["fit", "B_over_A_error"]),
        ("B_over_A_sys", &["fit", "B_over_A_systematic"]),
    ];
    let mut csv = String::from("phi,rate,model");
    for (name, _) in &cols {
        csv.push(',');
        csv.push_str(name);
    }
    csv.push('\n');
    for (phi, rate, s) in rows {
        csv.push_str(&format!(
            "{phi},{rate},{}",
            s["fit"]["model"].as_str().unwrap_or("none")
        ));
        for (_, path) in &cols {
            csv.push(',');
            if let Some(v) = get(s, path) {
                csv.push_str(&v.to_string());
            }
        }
        csv.push('\n');
    }
    write_atomic(&out.join("sweep.csv"), |w| w.write_all(csv.as_bytes()))?;
    // Power laws per phi: quantity against |rate| (and p/rate against xi).
    let mut fits = Vec::new();
    let mut phis: Vec<f64> = rows.iter().map(|r| r.0).collect();
    phis.dedup();
    for &phi in &phis {
        let sel: Vec<&(f64, f64, Value)> = rows.iter().filter(|r| r.0 == phi).collect();
        for (name, val, err, against) in [
            ("xi", ["fit", "xi"], ["fit", "xi_error"], "rate"),
            ("ell", ["fit", "ell"], ["fit", "ell_error"], "rate"),
            (
                "B_over_A",
                ["fit", "B_over_A"],
                ["fit", "B_over_A_error"],
                "rate",
            ),
            (
                "p_over_rate",
                ["p_over_rate", "mean"],
                ["p_over_rate", "error"],
                "rate",
            ),
            (
                "p_over_rate",
                ["p_over_rate", "mean"],
                ["p_over_rate", "error"],
                "xi",
            ),
        ] {
            // (x, y, error of y, the run's summary), in increasing x.
            let mut pts: Vec<(f64, f64, f64, &Value)> = Vec::new();
            for (_, rate, v) in &sel {
                let xv = if against == "rate" {
                    Some(rate.abs())
                } else {
                    get(v, &["fit", "xi"])
                };
                if let (Some(xv), Some(yv)) = (xv, get(v, &val)) {
                    pts.push((xv, yv, get(v, &err).unwrap_or(f64::NAN), v));
                }
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let x: Vec<f64> = pts.iter().map(|p| p.0).collect();
            let y: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let s: Vec<f64> = pts.iter().map(|p| p.2).collect();
            let sig = if s.iter().all(|e| e.is_finite() && *e > 0.0) {
                Some(&s[..])
            } else {
                None
            };
            let entry = match fit_power(&x, &y, sig) {
                Ok(r) => {
                    // The start's systematic: the same power law through the
                    // values fitted from the low (then the high) start at
                    // every rate, since the protocol moves every start together.
                    let shifted = format!("{name}_shifted");
                    let exponent_from_side = |side: usize| -> Option<f64> {
                        let ys: Option<Vec<f64>> = pts
                            .iter()
                            .map(|p| p.3["fit"].get(shifted.as_str())?.get(side)?.as_f64())
                            .collect();
                        Some(fit_power(&x, &ys?, sig).ok()?.params.a)
                    };
                    let systematic = (against == "rate" && val[0] == "fit")
                        .then(|| {
                            let lo = exponent_from_side(0)?;
                            let hi = exponent_from_side(1)?;
                            Some((lo - r.params.a).abs().max((hi - r.params.a).abs()))
                        })
                        .flatten();
                    json!({"phi": phi, "quantity": name, "against": against, "exponent": r.params.a, "exponent_error": r.stderr.a, "exponent_systematic": systematic, "prefactor": r.params.c, "points": x.len(), "chi2_per_dof": r.chi2_per_dof})
                }
                Err(e) => {
                    json!({"phi": phi, "quantity": name, "against": against, "error_message": e.to_string(), "points": x.len()})
                }
            };
            if entry.get("exponent").is_some() {
                let a = entry["exponent"].as_f64().unwrap_or(0.0);
                let c = entry["prefactor"].as_f64().unwrap_or(1.0);
                let path = out.join(format!("{name}-vs-{against}-phi-{phi}.svg"));
                plot(
                    &path,
                    &format!("{name} against {against} (phi {phi}), exponent {a:.3}"),
                    against,
                    name,
                    &[
                        Series {
                            name,
                            points: x.iter().copied().zip(y.iter().copied()).collect(),
                            markers: true,
                        },
                        Series {
                            name: "power-law fit",
                            points: x.iter().map(|&xv| (xv, c * xv.powf(a))).collect(),
                            markers: false,
                        },
                    ],
                    true,
                )?;
            }
            fits.push(entry);
        }
    }
    let result = json!({ "runs": rows.iter().map(|(phi, rate, s)| json!({"phi": phi, "rate": rate, "summary": s})).collect::<Vec<_>>(), "power_laws": fits });
    write_json(&out.join("sweep.json"), &result)?;
    Ok(json!({ "power_laws": result["power_laws"].clone() }))
}
