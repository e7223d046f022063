#!/usr/bin/env python3
"""Scaling collapse (paper Sec. V) and effective density (Sec. VI) from
`jam sweep` directories at several phi, or from the table it wrote.

    python3 docs/collapse.py runs/phis-16384 runs/chain-16384 \
        [--csv docs/collapse-16384.csv] [--svg docs/figures/collapse-16384]
    python3 docs/collapse.py --from-csv docs/collapse-16384.csv [--svg PREFIX]

For every finished rate (a `summary.json`) it prints one markdown row with
the exp1 xi, the collapse variables `xi gammadot^(1/z)` and
`(phi - phi_J) / gammadot^(1/(z nu))` with the paper's 1/z = 0.27 and
1/(z nu) = 0.26, the energy per particle E, `phi_J - phi_eff` with
`phi_eff = phi - c E^(1/(2y))` (c = 1.54, y = 1.09) and p/gammadot; then
the power laws of p/gammadot and xi against phi_J - phi_eff over the
points with `phi_J - phi_eff <= 0.005` (the paper's window), <= 0.02, and
over all points, and the local slopes between consecutive rates of each
phi. Each is sweep_runs.power_law with the errors of the points (E's
blocking error, which sets that of phi_J - phi_eff, and those of
p/gammadot and xi) as effective variances: jam.power_law over three
points or more (the error scaled by sqrt(chi^2/dof) where that exceeds 1),
the line through two points with the propagated error. --from-csv
recomputes all of it from the CSV that --csv wrote (the sweep directories
are not kept). With --svg PREFIX it writes PREFIX-xi.svg (the collapse)
and PREFIX-eff.svg (p/gammadot and xi against phi_J - phi_eff). Needs the
jam package and, for --svg, matplotlib (docs/python.md).
"""

import csv
import json
import os
import sys

from sweep_runs import config, finished_runs, power_law, read_table, scatter_plot

PHI_J, INV_Z, INV_ZNU, C, Y = 0.8433, 0.27, 0.26, 1.54, 1.09


def one_run(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    cfg = config(d)
    fit = s.get("fit", {})
    phi, rate, e = cfg["phi"], abs(cfg["rate"]), s["E"]["mean"]
    xi = fit.get("xi")
    phi_eff = phi - C * e ** (1 / (2 * Y))
    # d(phi_eff)/dE = -C/(2Y) E^(1/(2Y) - 1)
    e_err = s["E"].get("error") or 0.0
    return {
        "phi": phi,
        "rate": rate,
        "n": cfg["n"],
        "xi": xi,
        "xi_err": fit.get("xi_error"),
        "xi_scaled": xi * rate**INV_Z if xi else None,
        "x_scaled": (phi - PHI_J) / rate**INV_ZNU,
        "E": e,
        "E_err": e_err,
        "dphi_eff": PHI_J - phi_eff,
        "dphi_eff_err": C / (2 * Y) * e ** (1 / (2 * Y) - 1) * e_err,
        "p_over_rate": s["p_over_rate"]["mean"],
        "p_over_rate_err": s["p_over_rate"]["error"],
    }


WINDOW = 0.005
"""The paper's effective-density window: points with `phi_J - phi_eff <= WINDOW`."""


def law(sel, key):
    """The power law of `key` (p_over_rate for beta, xi for nu) against
    phi_J - phi_eff over runs `sel`: sweep_runs.power_law's (a, error,
    chi^2/dof, points), the exponent being -a."""
    pts = [r for r in sel if r[key]]
    return power_law([r["dphi_eff"] for r in pts], [r[key] for r in pts],
                     [r[key + "_err"] for r in pts], [r["dphi_eff_err"] for r in pts])


def exponents(sel):
    """beta and nu (with errors, and the number of points) over runs `sel`."""
    fmt = lambda b, e, _, n: "" if b is None else f"{-b:.2f} +- {e:.2f} ({n} points)"
    return fmt(*law(sel, "p_over_rate")), fmt(*law(sel, "xi"))


def main(argv):
    dirs = [a for a in argv[1:] if not a.startswith("--")
            and argv[argv.index(a) - 1] not in ("--csv", "--svg", "--from-csv")]
    if "--from-csv" in argv:
        runs = read_table(argv[argv.index("--from-csv") + 1])
    elif dirs:
        runs = [one_run(d) for top in dirs for d in finished_runs(top)]
    else:
        sys.exit(__doc__)
    runs.sort(key=lambda r: (r["phi"], -r["rate"]))
    print("| phi | gammadot | xi (exp1) | xi gammadot^0.27 | (phi - phi_J)/gammadot^0.26 "
          "| E | phi_J - phi_eff | p/gammadot |")
    print("|---|---|---|---|---|---|---|---|")
    for r in runs:
        xi = f"{r['xi']:.2f}({r['xi_err'] * 100:.0f})" if r["xi"] else ""
        xs = f"{r['xi_scaled']:.3f}" if r["xi_scaled"] else ""
        print(f"| {r['phi']} | {r['rate']:g} | {xi} | {xs} | {r['x_scaled']:.3f} | "
              f"{r['E']:.3g} | {r['dphi_eff']:.4f} | {r['p_over_rate']:.3g} |")
    for name, sel in [(f"phi_J - phi_eff <= {WINDOW}", [r for r in runs if r["dphi_eff"] <= WINDOW]),
                      ("phi_J - phi_eff <= 0.02", [r for r in runs if r["dphi_eff"] <= 0.02]),
                      ("all points", runs)]:
        fb, fv = exponents(sel)
        print(f"\n{name}: p/gammadot ~ (phi_J - phi_eff)^-beta, beta = {fb}; "
              f"xi ~ (phi_J - phi_eff)^-nu, nu = {fv}")
    print("\nLocal slopes between consecutive rates (beta; nu):")
    for phi in sorted({r["phi"] for r in runs}):
        chain = [r for r in runs if r["phi"] == phi]
        for a, b in zip(chain, chain[1:]):
            fb, fv = exponents([a, b])
            print(f"  phi = {phi}, {a['rate']:g} -> {b['rate']:g} "
                  f"(phi_J - phi_eff {a['dphi_eff']:.4f} -> {b['dphi_eff']:.4f}): {fb}; {fv}")
    if "--csv" in argv and "--from-csv" not in argv:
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
        scatter_plot(f"{prefix}-xi.svg", "Scaling collapse of xi (1/z = 0.27, 1/(z nu) = 0.26)",
                     "(phi - phi_J) / gammadot^0.26", "xi gammadot^0.27",
                     by_phi("x_scaled", "xi_scaled"), logx=False, logy=False)
        scatter_plot(f"{prefix}-eff.svg", "p/gammadot and xi against phi_J - phi_eff",
                     "phi_J - phi_eff", "p/gammadot and xi",
                     [(f"p/rate, phi = {phi}", [(r["dphi_eff"], r["p_over_rate"])
                                               for r in runs if r["phi"] == phi]) for phi in phis]
                     + [(f"xi, phi = {phi}", [(r["dphi_eff"], r["xi"])
                                              for r in runs if r["phi"] == phi and r["xi"]])
                        for phi in phis],
                     logx=True)


if __name__ == "__main__":
    main(sys.argv)
