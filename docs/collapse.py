#!/usr/bin/env python3
"""Scaling collapse (paper Sec. V) and effective density (Sec. VI) from
`jam sweep` directories at several phi.

    python3 docs/collapse.py runs/phis-16384 runs/chain-16384 \
        [--csv docs/collapse-16384.csv] [--svg docs/figures/collapse-16384]

For every finished rate (a `summary.json`) it prints one markdown row with
the exp1 xi, the collapse variables `xi gammadot^(1/z)` and
`(phi - phi_J) / gammadot^(1/(z nu))` with the paper's 1/z = 0.27 and
1/(z nu) = 0.26, the energy per particle E, `phi_J - phi_eff` with
`phi_eff = phi - c E^(1/(2y))` (c = 1.54, y = 1.09) and p/gammadot; then
the least-squares slopes of log(p/gammadot) and log xi against
log(phi_J - phi_eff) over the points with `phi_J - phi_eff <= 0.005` (the
paper's window), <= 0.02, and over all points. With --svg PREFIX it writes
PREFIX-xi.svg (the collapse) and PREFIX-eff.svg (p/gammadot and xi against
phi_J - phi_eff). Standard library only.
"""

import csv
import json
import math
import os
import sys

from sweep_runs import config, finished_runs, svg_plot

PHI_J, INV_Z, INV_ZNU, C, Y = 0.8433, 0.27, 0.26, 1.54, 1.09


def one_run(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    cfg = config(d)
    fit = s.get("fit", {})
    phi, rate, e = cfg["phi"], abs(cfg["rate"]), s["E"]["mean"]
    xi = fit.get("xi")
    phi_eff = phi - C * e ** (1 / (2 * Y))
    return {
        "phi": phi,
        "rate": rate,
        "n": cfg["n"],
        "xi": xi,
        "xi_err": fit.get("xi_error"),
        "xi_scaled": xi * rate**INV_Z if xi else None,
        "x_scaled": (phi - PHI_J) / rate**INV_ZNU,
        "E": e,
        "dphi_eff": PHI_J - phi_eff,
        "p_over_rate": s["p_over_rate"]["mean"],
        "p_over_rate_err": s["p_over_rate"]["error"],
    }


def slope(pts):
    pts = [(math.log(x), math.log(y)) for x, y in pts if x > 0 and y and y > 0]
    if len(pts) < 2:
        return None, len(pts)
    mx = sum(p[0] for p in pts) / len(pts)
    my = sum(p[1] for p in pts) / len(pts)
    sxx = sum((p[0] - mx) ** 2 for p in pts)
    return sum((p[0] - mx) * (p[1] - my) for p in pts) / sxx, len(pts)


def main(argv):
    dirs = [a for a in argv[1:] if not a.startswith("--")
            and argv[argv.index(a) - 1] not in ("--csv", "--svg")]
    if not dirs:
        sys.exit(__doc__)
    runs = sorted((one_run(d) for top in dirs for d in finished_runs(top)),
                  key=lambda r: (r["phi"], -r["rate"]))
    print("| phi | gammadot | xi (exp1) | xi gammadot^0.27 | (phi - phi_J)/gammadot^0.26 "
          "| E | phi_J - phi_eff | p/gammadot |")
    print("|---|---|---|---|---|---|---|---|")
    for r in runs:
        xi = f"{r['xi']:.2f}({r['xi_err'] * 100:.0f})" if r["xi"] else ""
        xs = f"{r['xi_scaled']:.3f}" if r["xi_scaled"] else ""
        print(f"| {r['phi']} | {r['rate']:g} | {xi} | {xs} | {r['x_scaled']:.3f} | "
              f"{r['E']:.3g} | {r['dphi_eff']:.4f} | {r['p_over_rate']:.3g} |")
    for name, sel in [("phi_J - phi_eff <= 0.005", [r for r in runs if r["dphi_eff"] <= 0.005]),
                      ("phi_J - phi_eff <= 0.02", [r for r in runs if r["dphi_eff"] <= 0.02]),
                      ("all points", runs)]:
        b, nb = slope([(r["dphi_eff"], r["p_over_rate"]) for r in sel])
        v, nv = slope([(r["dphi_eff"], r["xi"]) for r in sel])
        fb = "" if b is None else f"{-b:.2f}"
        fv = "" if v is None else f"{-v:.2f}"
        print(f"\n{name}: p/gammadot ~ (phi_J - phi_eff)^-beta, beta = {fb} ({nb} points); "
              f"xi ~ (phi_J - phi_eff)^-nu, nu = {fv} ({nv} points)")
    if "--csv" in argv:
        with open(argv[argv.index("--csv") + 1], "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=list(runs[0].keys()))
            w.writeheader()
            w.writerows(runs)
    if "--svg" in argv:
        prefix = argv[argv.index("--svg") + 1]
        phis = sorted({r["phi"] for r in runs})
        by_phi = lambda key_x, key_y: [
            (f"phi = {phi}", [(r[key_x], r[key_y]) for r in runs if r["phi"] == phi and r[key_y]])
            for phi in phis]
        svg_plot(f"{prefix}-xi.svg", "Scaling collapse of xi (1/z = 0.27, 1/(z nu) = 0.26)",
                 "(phi - phi_J) / gammadot^0.26", "xi gammadot^0.27",
                 by_phi("x_scaled", "xi_scaled"), logx=False, logy=False)
        svg_plot(f"{prefix}-eff.svg", "p/gammadot and xi against phi_J - phi_eff",
                 "phi_J - phi_eff", "p/gammadot and xi",
                 [(f"p/rate, phi = {phi}", [(r["dphi_eff"], r["p_over_rate"])
                                           for r in runs if r["phi"] == phi]) for phi in phis]
                 + [(f"xi, phi = {phi}", [(r["dphi_eff"], r["xi"])
                                          for r in runs if r["phi"] == phi and r["xi"]])
                    for phi in phis],
                 logx=True)


if __name__ == "__main__":
    main(sys.argv)
