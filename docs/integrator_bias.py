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
jackknife errors over the block sums of blocks.json (jam.jackknife_error).
Needs the jam package (docs/python.md).
"""

import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reproduction import far_ratio, first_peak, one_run, x_min_gy  # noqa: E402
from sweep_runs import config, jam_package  # noqa: E402

EVALS = {"euler": 1, "heun": 2}


# blocks.json (docs/extract_blocks.py) keeps, per jackknife block, only the
# sums these measures need: the window sums sum_rot, sum_div, windows, and
# the line sums s_yy, pairs up to L/2. jam-corr's accumulators, whose
# leave_one_out and result() a run's own jackknife uses, need every sum of
# the checkpoint (s_xx, s_xy, the counts, sum |dv|^2), which is not
# committed: so the all-but-one-block sums and the ratios g_y = C_yy/C_yy(0),
# C_rot ~ sum_rot/windows, C_div ~ sum_div/windows (the normalisation
# <|dv|^2>/2 cancels in every measure) are formed here; the measures are
# reproduction.py's and the jackknife error is jam's (jam.jackknife_error).


def window_measures(t, length):
    """r_max of C_rot and C_div and C_rot/C_div at large r from window sums."""
    dr = t["params"]["dr"]
    w = [{"r": (k + 0.5) * dr, "c_rot": t["sum_rot"][k] / t["windows"][k],
          "c_div": t["sum_div"][k] / t["windows"][k]}
         for k in range(len(t["sum_rot"])) if t["windows"][k] > 0]
    for row in w:
        row["c_rot_over_c_div"] = row["c_rot"] / row["c_div"]
    return [first_peak(w, "c_rot", smooth=1), first_peak(w, "c_div"), far_ratio(w, length)]


def line_measures(t, length):
    """x_min of g_y from line sums on the grid of t["grid"][0] boxes per side."""
    h = length / t["grid"][0]
    c0 = t["s_yy"][0] / t["pairs"][0]
    g = [{"x": k * h, "g_y": t["s_yy"][k] / t["pairs"][k] / c0}
         for k in range(len(t["s_yy"])) if t["pairs"][k] > 0]
    return [x_min_gy(g, length)]


def jackknife(blocks, measures):
    """Jackknife errors of `measures(sums)` over the leave-one-block-out
    sums of `blocks` (dicts whose list entries are summed)."""
    keys = [k for k in blocks[0] if isinstance(blocks[0][k], list) and k != "grid"]
    total = {k: [sum(b[k][i] for b in blocks) for i in range(len(blocks[0][k]))] for k in keys}
    est = [measures({**b, **{k: [t - v for t, v in zip(total[k], b[k])] for k in keys}})
           for b in blocks]
    jam = jam_package()
    return [jam.jackknife_error([e[j] for e in est]) for j in range(len(est[0]))]


def block_errors(d):
    """Jackknife errors of (x_min g_y, r_max rot, r_max div, C_rot/C_div far)."""
    path = os.path.join(d, "blocks.json")
    if not os.path.exists(path):
        return [None] * 4
    b = json.load(open(path))
    length = b["windows"][0]["params"]["length"]
    return (jackknife(b["line"], lambda t: line_measures(t, length))
            + jackknife(b["windows"], lambda t: window_measures(t, length)))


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
