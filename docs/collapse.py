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

from sweep_runs import config, finished_runs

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


COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"]


def svg_plot(path, title, xlabel, ylabel, series, logx, logy=True):
    """A scatter plot, one series per (label, [(x, y)]) in `series`."""
    w, h, ml, mr, mt, mb = 560, 400, 70, 150, 30, 50
    pts = [p for _, s in series for p in s if (p[0] > 0 or not logx) and p[1] > 0]
    tx = (lambda v: math.log10(v)) if logx else (lambda v: v)
    ty = (lambda v: math.log10(v)) if logy else (lambda v: v)
    xs, ys = [tx(p[0]) for p in pts], [ty(p[1]) for p in pts]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    padx, pady = 0.05 * (x1 - x0 or 1), 0.05 * (y1 - y0 or 1)
    x0, x1, y0, y1 = x0 - padx, x1 + padx, y0 - pady, y1 + pady
    px = lambda v: ml + (tx(v) - x0) / (x1 - x0) * (w - ml - mr)
    py = lambda v: h - mb - (ty(v) - y0) / (y1 - y0) * (h - mt - mb)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{ml}" y="18" font-size="14">{title}</text>',
           f'<rect x="{ml}" y="{mt}" width="{w - ml - mr}" height="{h - mt - mb}" '
           'fill="none" stroke="black"/>']

    def ticks(lo, hi, log):
        if log:
            return [10.0**k for k in range(math.floor(lo), math.ceil(hi) + 1)
                    if lo <= k <= hi] or [10.0 ** round((lo + hi) / 2)]
        raw = (hi - lo) / 6 or 1
        base = 10 ** math.floor(math.log10(raw))
        step = next(m * base for m in (1, 2, 5, 10) if m * base >= raw)
        k = math.ceil(lo / step)
        return [round((k + i) * step, 10) for i in range(int((hi - lo) / step) + 2)
                if lo <= (k + i) * step <= hi]

    for v in ticks(x0, x1, logx):
        out.append(f'<line x1="{px(v):.1f}" y1="{h - mb}" x2="{px(v):.1f}" y2="{h - mb + 5}" stroke="black"/>'
                   f'<text x="{px(v):.1f}" y="{h - mb + 18}" text-anchor="middle">{v:g}</text>')
    for v in ticks(y0, y1, logy):
        out.append(f'<line x1="{ml - 5}" y1="{py(v):.1f}" x2="{ml}" y2="{py(v):.1f}" stroke="black"/>'
                   f'<text x="{ml - 8}" y="{py(v) + 4:.1f}" text-anchor="end">{v:g}</text>')
    out.append(f'<text x="{(ml + w - mr) / 2}" y="{h - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text transform="translate(16,{(mt + h - mb) / 2}) rotate(-90)" '
               f'text-anchor="middle">{ylabel}</text>')
    for k, (label, s) in enumerate(series):
        col = COLOURS[k % len(COLOURS)]
        for x, y in s:
            if (x > 0 or not logx) and y > 0:
                out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="4" fill="{col}"/>')
        ly = mt + 16 + 18 * k
        out.append(f'<circle cx="{w - mr + 14}" cy="{ly - 4}" r="4" fill="{col}"/>'
                   f'<text x="{w - mr + 24}" y="{ly}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")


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
