//! `jam sweep`: chains of runs from the largest rate to the smallest, each
//! starting from the previous rate's final configuration, then power-law
//! fits against the rate. A stopped sweep resumes where it stopped.

use std::path::{Path, PathBuf};

use jam_fit::fit_power;
use serde_json::{Value, json};

use crate::RunError;
use crate::config::RunConfig;
use crate::files::{read_json, write_atomic, write_json};
use crate::plots::{Series, plot};
use crate::run::{self, RunOptions};

/// Directory of one run of the sweep.
pub fn run_dir(out: &Path, phi: f64, rate: f64) -> PathBuf {
    out.join(format!("phi-{phi}"))
        .join(format!("rate-{rate:e}"))
}

/// One link of a chain: a rate with the strain and transient of its run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Link {
    /// Shear rate.
    pub rate: f64,
    /// Total strain of the run, transient included.
    pub strain: f64,
    /// Transient before sampling (strain units).
    pub transient: f64,
}

/// Run (or resume) the whole sweep: for every `phi`, the `rates` from the
/// largest to the smallest, each run starting from the previous rate's last
/// configuration, in `out/phi-PHI/rate-RATE`; then `sweep.csv`,
/// `sweep.json` and the power-law fits against the rate.
///
/// Each run gets `opts`' stop flag and progress callback, in its own
/// directory under `opts.out`; `opts.stop_after` counts steps per run.
///
/// # Errors
/// As [`run::start`]; also when a rate's directory holds a run with other
/// parameters.
pub fn sweep(
    base: &RunConfig,
    phis: &[f64],
    rates: &[f64],
    opts: &RunOptions,
) -> Result<Value, RunError> {
    let out = opts.out.as_path();
    if rates.is_empty() || phis.is_empty() {
        return Err(RunError::Failed(
            "--rates and --phis need at least one value each".into(),
        ));
    }
    let links: Vec<Link> = rates
        .iter()
        .map(|&rate| Link {
            rate,
            strain: base.strain,
            transient: base.transient,
        })
        .collect();
    let mut rows = Vec::new();
    for &phi in phis {
        for (rate, summary) in chain(base, phi, &links, out, opts)? {
            rows.push((phi, rate, summary));
        }
    }
    Ok(write_outputs(out, &rows)?)
}

/// The links of a chain in the order they run: from the largest |rate| to
/// the smallest (each starts from the previous one's final configuration).
pub fn chain_order(links: &[Link]) -> Vec<Link> {
    let mut links = links.to_vec();
    links.sort_by(|a, b| b.rate.abs().total_cmp(&a.rate.abs()));
    links
}

/// Run (or resume) one chain of `phi` in `out/phi-PHI/rate-RATE`
/// ([`run_dir`]): the links in [`chain_order`], the first from `base.from`
/// (or `base.seed`'s random start), each later one from the previous run's
/// `checkpoint.xyz`. A finished run (`summary.json`) is read, not re-run;
/// an interrupted one (a `checkpoint.json` or a `run.json`) is resumed.
/// Returns each link's rate and summary, in running order.
///
/// # Errors
/// As [`run::start`]; also when a rate's directory holds a run with other
/// parameters.
pub fn chain(
    base: &RunConfig,
    phi: f64,
    links: &[Link],
    out: &Path,
    opts: &RunOptions,
) -> Result<Vec<(f64, Value)>, RunError> {
    let mut rows = Vec::new();
    let mut from = base.from.clone();
    for link in chain_order(links) {
        let Link {
            rate,
            strain,
            transient,
        } = link;
        let dir = run_dir(out, phi, rate);
        let opts = RunOptions {
            out: dir.clone(),
            ..opts.clone()
        };
        let wanted = RunConfig {
            phi,
            rate,
            strain,
            transient,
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
            to_value(&run::resume(&opts)?)?
        } else {
            to_value(&run::start(wanted, &opts)?)?
        };
        from = Some(dir.join("checkpoint.xyz").display().to_string());
        rows.push((rate, summary));
    }
    Ok(rows)
}

/// A summary as JSON: the sweep tabulates summaries of this jam and those
/// read from the directories of earlier ones alike.
fn to_value(summary: &crate::Summary) -> Result<Value, String> {
    serde_json::to_value(summary).map_err(|e| e.to_string())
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
    let from_file = wanted.from.is_some();
    let mut wanted = serde_json::to_value(wanted).map_err(|e| e.to_string())?;
    for v in [&mut saved, &mut wanted] {
        if let Some(map) = v.as_object_mut() {
            map.remove("from");
            // A run from a file records the file's particle count.
            if from_file {
                map.remove("n");
            }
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

/// A table of runs (`sweep.csv`, `campaign.csv`) at `path`: one row per
/// `(phi, rate, summary)`, the means and fitted lengths with their errors
/// and start systematics. A merged summary has the same keys.
pub(crate) fn write_table(path: &Path, rows: &[(f64, f64, Value)]) -> Result<(), String> {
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
    write_atomic(path, |w| w.write_all(csv.as_bytes()))?;
    Ok(())
}

/// One power law to fit: `name` with value and error at the summary paths
/// `val`, `err`, against `"rate"` (|rate|) or `"xi"`.
struct PowerLaw {
    name: &'static str,
    val: [&'static str; 2],
    err: [&'static str; 2],
    against: &'static str,
}

const POWER_LAWS: [PowerLaw; 5] = [
    PowerLaw {
        name: "xi",
        val: ["fit", "xi"],
        err: ["fit", "xi_error"],
        against: "rate",
    },
    PowerLaw {
        name: "ell",
        val: ["fit", "ell"],
        err: ["fit", "ell_error"],
        against: "rate",
    },
    PowerLaw {
        name: "B_over_A",
        val: ["fit", "B_over_A"],
        err: ["fit", "B_over_A_error"],
        against: "rate",
    },
    PowerLaw {
        name: "p_over_rate",
        val: ["p_over_rate", "mean"],
        err: ["p_over_rate", "error"],
        against: "rate",
    },
    PowerLaw {
        name: "p_over_rate",
        val: ["p_over_rate", "mean"],
        err: ["p_over_rate", "error"],
        against: "xi",
    },
];

fn write_outputs(out: &Path, rows: &[(f64, f64, Value)]) -> Result<Value, String> {
    write_table(&out.join("sweep.csv"), rows)?;
    let fits = power_laws(out, rows)?;
    let result = json!({ "runs": rows.iter().map(|(phi, rate, s)| json!({"phi": phi, "rate": rate, "summary": s})).collect::<Vec<_>>(), "power_laws": fits });
    write_json(&out.join("sweep.json"), &result)?;
    Ok(json!({ "power_laws": result["power_laws"].clone() }))
}

/// Every power law of [`POWER_LAWS`] per `phi` over `rows` (`(phi, rate,
/// summary)`), plotted in `out` as `NAME-vs-AGAINST-phi-PHI.svg`.
pub(crate) fn power_laws(out: &Path, rows: &[(f64, f64, Value)]) -> Result<Vec<Value>, String> {
    // Power laws per phi: quantity against |rate| (and p/rate against xi).
    let mut fits = Vec::new();
    let mut phis: Vec<f64> = rows.iter().map(|r| r.0).collect();
    phis.dedup();
    for &phi in &phis {
        let sel: Vec<&(f64, f64, Value)> = rows.iter().filter(|r| r.0 == phi).collect();
        for law in &POWER_LAWS {
            fits.push(power_law(out, phi, &sel, law)?);
        }
    }
    Ok(fits)
}

/// Fit one power law over the runs `sel` of one `phi`, with the start's
/// systematic on its exponent, and plot it.
fn power_law(
    out: &Path,
    phi: f64,
    sel: &[&(f64, f64, Value)],
    law: &PowerLaw,
) -> Result<Value, String> {
    let PowerLaw {
        name,
        val,
        err,
        against,
    } = *law;
    // (x, y, error of y, the run's summary), in increasing x.
    let mut pts: Vec<(f64, f64, f64, &Value)> = Vec::new();
    for (_, rate, v) in sel {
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
    let r = match fit_power(&x, &y, sig) {
        Ok(r) => r,
        Err(e) => {
            return Ok(
                json!({"phi": phi, "quantity": name, "against": against, "error_message": e.to_string(), "points": x.len()}),
            );
        }
    };
    // The start's systematic: the same power law through the values fitted
    // from the low (then the high) start at every rate, since the protocol
    // moves every start together.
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
    let (a, c) = (r.params.a, r.params.c);
    plot(
        &out.join(format!("{name}-vs-{against}-phi-{phi}.svg")),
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
    Ok(
        json!({"phi": phi, "quantity": name, "against": against, "exponent": a, "exponent_error": r.stderr.a, "exponent_systematic": systematic, "prefactor": c, "points": x.len(), "chi2_per_dof": r.chi2_per_dof}),
    )
}
