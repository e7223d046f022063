#!/usr/bin/env python3
"""The speed-against-error table of the correlations in docs/accuracy.md
("Correlations: integrator and dt at 1e-4"), from run directories that
started from one steady state:

    python3 docs/integrator_bias.py docs/data/integrator-1e-4 [--csv docs/accuracy-corr-1e-4.csv]

Each subdirectory is one `jam run` (run.json, summary.json, corr.csv,
windows.csv) named INTEGRATOR-DT; heun-0.2 is the reference. For each run:
the cost in force evaluations per strain relative to the reference, xi with
its jackknife error, its difference from the reference in units of the
combined error, x_min of g_y, r_max of C_rot and C_div, C_rot/C_div at large
r and p/gammadot (the measures of docs/reproduction.py), the last four with
jackknife errors over the leave-one-block-out tables of blocks.json
(jam.jackknife_tables, jam.jackknife_error).
Needs the jam package (docs/python.md).
"""

import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reproduction import far_ratio, first_peak, one_run, x_min_gy  # noqa: E402
from sweep_runs import config, jam_package  # noqa: E402

EVALS = {"euler": 1, "heun": 2}


def rows(table, keep):
    """The columns of a corr/windows dict of jam.jackknife_tables as rows
    (dicts), those where `keep` holds (pairs or windows > 0), as
    reproduction.py's measures take them."""
    cols = {k: v for k, v in table.items() if hasattr(v, "__len__")}
    n = len(next(iter(cols.values())))
    return [{k: float(v[i]) for k, v in cols.items()} for i in range(n) if keep(cols, i)]


def measures(t, length):
    """(x_min g_y, r_max rot, r_max div, C_rot/C_div far) of one table."""
    g = rows(t["corr"], lambda c, i: c["pairs"][i] > 0)
    w = rows(t["windows"], lambda c, i: c["windows"][i] > 0)
    return [x_min_gy(g, length), first_peak(w, "c_rot", smooth=1), first_peak(w, "c_div"),
            far_ratio(w, length)]


def block_errors(d):
    """Jackknife errors of (x_min g_y, r_max rot, r_max div, C_rot/C_div far)
    over the leave-one-block-out tables of blocks.json (jam.jackknife_tables:
    jam-corr's accumulators; jam.jackknife_error)."""
    path = os.path.join(d, "blocks.json")
    if not os.path.exists(path):
        return [None] * 4
    jam = jam_package()
    t = jam.jackknife_tables(path)
    c = t["pooled"]["corr"]
    length = c["n"] * c["h"]
    est = [measures(loo, length) for loo in t["leave_one_out"]]
    return [jam.jackknife_error([e[j] for e in est]) for j in range(4)]


def main(argv):
    base = argv[1]
    out_csv = argv[argv.index("--csv") + 1] if "--csv" in argv else None
    runs = {}
    for name in sorted(os.listdir(base)):
        d = os.path.join(base, name)
        if os.path.exists(os.path.join(d, "summary.json")):
            r = one_run(d)
            cfg = config(d)
            r["name"] = name
            r["cost"] = EVALS[cfg["integrator"]] / (abs(cfg["rate"]) * cfg["dt"])
            r["strain_sampled"] = cfg["strain"] - cfg["transient"]
            r["x_min_err"], r["r_rot_err"], r["r_div_err"], r["far_err"] = block_errors(d)
            runs[name] = r
    ref = runs["heun-0.2"]
    print("| run | force evaluations per strain (rel.) | strain sampled | xi | xi - xi(Heun 0.2) | x_min g_y | r_max rot | r_max div | C_rot/C_div (far) | p/gammadot |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    table = []
    for name, r in sorted(runs.items(), key=lambda kv: kv[1]["cost"]):
        d = r["xi"] - ref["xi"]
        e = math.hypot(r["xi_err"], ref["xi_err"])
        dp = r["p_over_rate"] - ref["p_over_rate"]
        ep = math.hypot(r["p_over_rate_err"], ref["p_over_rate_err"])
        row = {
            "run": name, "cost_rel": r["cost"] / ref["cost"], "strain_sampled": r["strain_sampled"],
            "model": r["model"], "xi": r["xi"], "xi_err": r["xi_err"],
            "xi_diff_rel": d / ref["xi"], "xi_diff_sigma": d / e if e > 0 else None,
            "x_min_gy": r["x_min_gy"], "x_min_gy_err": r["x_min_err"],
            "r_max_rot": r["r_max_rot"], "r_max_rot_err": r["r_rot_err"],
            "r_max_div": r["r_max_div"], "r_max_div_err": r["r_div_err"],
            "rot_over_div_far": r["rot_over_div_far"], "rot_over_div_far_err": r["far_err"],
            "p_over_rate": r["p_over_rate"], "p_over_rate_err": r["p_over_rate_err"],
            "p_diff_sigma": dp / ep if ep > 0 else None,
        }
        table.append(row)
        diff = "reference" if name == "heun-0.2" else f"{100 * d / ref['xi']:+.1f} % ({d / e:+.1f} σ)"
        pd = "" if name == "heun-0.2" else f" ({dp / ep:+.1f} σ)"
        pm = lambda v, e, f="{:.2f}": f.format(v) + ("" if e is None else " ± " + f.format(e))
        print(f"| {name} | {row['cost_rel']:.3f} | {row['strain_sampled']:g} | "
              f"{r['xi']:.3f}({1000 * r['xi_err']:.0f}) {r['model']} | {diff} | "
              f"{pm(r['x_min_gy'], r['x_min_err'])} | {pm(r['r_max_rot'], r['r_rot_err'], '{:.1f}')} | "
              f"{pm(r['r_max_div'], r['r_div_err'], '{:.1f}')} | "
              f"{pm(r['rot_over_div_far'], r['far_err'], '{:.3f}')} | "
              f"{r['p_over_rate']:.3f}({1000 * r['p_over_rate_err']:.0f}){pd} |")
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
            w.writeheader()
            w.writerows(table)


if __name__ == "__main__":
    main(sys.argv)
