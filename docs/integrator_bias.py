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
r and p/gammadot (the measures of docs/reproduction.py). Standard library only.
"""

import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from reproduction import one_run  # noqa: E402
from sweep_runs import config  # noqa: E402

EVALS = {"euler": 1, "heun": 2}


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
            "x_min_gy": r["x_min_gy"], "r_max_rot": r["r_max_rot"], "r_max_div": r["r_max_div"],
            "rot_over_div_far": r["rot_over_div_far"],
            "p_over_rate": r["p_over_rate"], "p_over_rate_err": r["p_over_rate_err"],
            "p_diff_sigma": dp / ep if ep > 0 else None,
        }
        table.append(row)
        diff = "reference" if name == "heun-0.2" else f"{100 * d / ref['xi']:+.1f} % ({d / e:+.1f} σ)"
        pd = "" if name == "heun-0.2" else f" ({dp / ep:+.1f} σ)"
        print(f"| {name} | {row['cost_rel']:.3f} | {row['strain_sampled']:g} | "
              f"{r['xi']:.3f}({1000 * r['xi_err']:.0f}) {r['model']} | {diff} | {r['x_min_gy']:.2f} | "
              f"{r['r_max_rot']:g} | {r['r_max_div']:g} | {r['rot_over_div_far']:.3f} | "
              f"{r['p_over_rate']:.3f}({1000 * r['p_over_rate_err']:.0f}){pd} |")
    if out_csv:
        with open(out_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(table[0].keys()))
            w.writeheader()
            w.writerows(table)


if __name__ == "__main__":
    main(sys.argv)
