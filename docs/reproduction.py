#!/usr/bin/env python3
"""The comparison numbers of docs/reproduction.md, from a `jam sweep` directory
or from the table it wrote:

    python3 docs/reproduction.py runs/chain-65536 [--csv docs/reproduction-65536.csv] \
        [--svg docs/figures/repro-65536]
    python3 docs/reproduction.py --from-csv docs/reproduction-65536.csv [--rates LO:HI] [--svg PREFIX]

For every finished rate (a `summary.json`) of every phi it prints one
markdown row: the fitted xi (and ell, B/A when exp2 held), r_max of C_rot
and of C_div (annulus midpoints; the first local maximum that is the
largest within +-3 bins, of C_rot itself and of a 3-bin running mean of C_div), the large-r ratio C_rot/C_div (mean over
r >= 0.6 L/2), x_min of g_y(x) (grid points), the largest difference of the
two diagonal correlations relative to max |g|, and p/gammadot; then the
effective exponents (power laws of each quantity against gammadot, and of
p/gammadot against xi, by jam.power_law with equal weights: the error is
the scatter about the line), xi's local slopes between consecutive rates, and the slope of
p/gammadot against xi over the rates with xi > 6 (errors of both, as
sweep_runs.power_law propagates them). --from-csv recomputes all of it
from the CSV that --csv wrote (the sweep directories are not kept);
--rates LO:HI keeps the rates in [LO, HI]. With
--svg PREFIX (one phi) it also writes PREFIX-lengths.svg (xi, r_max of
C_rot and C_div, x_min of g_y against gammadot) and PREFIX-ratios.svg
(C_rot/C_div at large r and the diagonal difference against gammadot).
Needs the jam package and, for --svg, matplotlib (docs/python.md).
"""

import csv
import json
import os
import sys

from sweep_runs import box_length, config, finished_runs, power_law, read_table, scatter_plot


def rows(path):
    with open(path, newline="") as f:
        return [{k: float(v) for k, v in r.items()} for r in csv.DictReader(f)]


def first_peak(w, key, half=3, smooth=3):
    """r of the first local maximum of w[key] (with smooth = 3: of its 3-bin
    running mean) that is the largest within +-half bins (the global maximum is not robust:
    at large rates C_div creeps up again at r ~ L/3, within its noise)."""
    v = [r[key] for r in w]
    m = v if smooth == 1 else [
        sum(v[max(0, k - 1):k + 2]) / len(v[max(0, k - 1):k + 2]) for k in range(len(v))
    ]
    for k in range(len(m)):
        lo, hi = max(0, k - half), min(len(m), k + half + 1)
        if m[k] == max(m[lo:hi]) and hi - k > half:
            return w[k]["r"]
    return w[max(range(len(v)), key=lambda k: v[k])]["r"]


def x_min_gy(g, length):
    """x of the smallest g_y over 0 < x < L/2 (rows with "x" and "g_y")."""
    return min((r for r in g if 0 < r["x"] < length / 2), key=lambda r: r["g_y"])["x"]


def far_ratio(w, length):
    """Mean of C_rot/C_div (windows.csv's c_rot_over_c_div) over the annuli at
    r >= 0.6 L/2 (None without any)."""
    far = [r["c_rot_over_c_div"] for r in w if r["r"] >= 0.6 * length / 2]
    return sum(far) / len(far) if far else None


def one_run(d):
    s = json.load(open(os.path.join(d, "summary.json")))
    cfg = config(d)
    length = box_length(cfg)
    w = rows(os.path.join(d, "windows.csv"))
    g = rows(os.path.join(d, "corr.csv"))
    fit = s.get("fit", {})
    r_rot = first_peak(w, "c_rot", smooth=1)
    r_div = first_peak(w, "c_div")
    inner = [r for r in g if 0 < r["x"] < length / 2]
    x_min = x_min_gy(g, length)
    gmax = max(abs(r["g"]) for r in inner)
    diag = max(abs(r["c_ne_se"] - r["c_se_ne"]) for r in inner) / gmax
    return {
        "phi": cfg["phi"],
        "rate": cfg["rate"],
        "n": cfg["n"],
        "L": length,
        "frames": s.get("corr_frames"),
        "model": fit.get("model", "none"),
        "xi": fit.get("xi"),
        "xi_err": fit.get("xi_error"),
        "ell": fit.get("ell"),
        "ell_err": fit.get("ell_error"),
        "B_over_A": fit.get("B_over_A"),
        "exp2_status": fit.get("exp2_status", ""),
        "r_max_rot": r_rot,
        "r_max_div": r_div,
        "rot_over_div_far": far_ratio(w, length),
        "x_min_gy": x_min,
        "diag_diff": diag,
        "p_over_rate": s["p_over_rate"]["mean"],
        "p_over_rate_err": s["p_over_rate"]["error"],
        "E": s["E"]["mean"],
    }


def fmt(v, f="{:.3g}"):
    return "" if v is None else f.format(v)


def pm(fit, spec="{:.3f}", sign=1.0):
    """`a +- err` of a sweep_runs.power_law result, with chi^2/dof when known."""
    a, err, chi2, n = fit
    if a is None:
        return f"-- ({n} points)"
    out = spec.format(sign * a) + ("" if err is None else " +- " + spec.format(err))
    return out + (f" (chi^2/dof {chi2:.2f}, {n} points)" if chi2 is not None else f" ({n} points)")


def exponents(sel):
    """The effective exponents over the runs `sel` of one phi, printed."""
    rates = [abs(r["rate"]) for r in sel]
    print(f"\nphi = {sel[0]['phi']}, gammadot {min(rates):g} .. {max(rates):g}, effective exponents "
          "(-d log q / d log gammadot; equal weights, errors from the scatter):")
    for q in ["xi", "r_max_rot", "r_max_div", "x_min_gy", "p_over_rate"]:
        print(f"  {q}: {pm(power_law(rates, [r[q] for r in sel]), sign=-1.0)}")
    print("  d log(p/gammadot) / d log xi: "
          f"{pm(power_law([r['xi'] for r in sel], [r['p_over_rate'] for r in sel]))}")
    print("  local slopes of xi (-d log xi / d log gammadot): " + "; ".join(
        f"{a['rate']:g} -> {b['rate']:g}: "
        + pm(power_law([a["rate"], b["rate"]], [a["xi"], b["xi"]],
                       [a["xi_err"], b["xi_err"]]), sign=-1.0).replace(" (2 points)", "")
        for a, b in zip(sel, sel[1:])))
    if len([r for r in sel if r["xi"] and r["xi"] > BIG_XI]) < 2:
        return
    print(f"  d log(p/gammadot) / d log xi over the rates with xi > {BIG_XI:g} (errors of both): "
          + pm(beta_over_nu(sel)))


BIG_XI = 6.0
"""beta/nu is the slope of p/gammadot against xi over the rates with xi > BIG_XI
(the paper's range)."""


def beta_over_nu(sel):
    """d log(p/gammadot) / d log xi over the runs of `sel` with xi > BIG_XI,
    with the errors of both: sweep_runs.power_law's (a, error, chi^2/dof,
    points)."""
    big = [r for r in sel if r["xi"] and r["xi"] > BIG_XI]
    return power_law([r["xi"] for r in big], [r["p_over_rate"] for r in big],
                     [r["p_over_rate_err"] for r in big], [r["xi_err"] for r in big])


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    out_csv = argv[argv.index("--csv") + 1] if "--csv" in argv else None
    if "--from-csv" in argv:
        runs = read_table(argv[argv.index("--from-csv") + 1])
        for r in runs:
            r["frames"] = int(r["frames"])
    else:
        runs = [one_run(d) for d in finished_runs(argv[1])]
    if "--rates" in argv:
        lo, hi = (float(v) for v in argv[argv.index("--rates") + 1].split(":"))
        runs = [r for r in runs if lo <= abs(r["rate"]) <= hi]
    runs.sort(key=lambda r: (r["phi"], -abs(r["rate"])))
    print("| phi | gammadot | frames | model | xi | r_max rot | r_max div | "
          "C_rot/C_div (far) | x_min g_y | diag diff | p/gammadot |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in runs:
        xi = f"{r['xi']:.3f}({r['xi_err']:.3f})" if r["xi"] else ""
        print(f"| {r['phi']} | {r['rate']:g} | {r['frames']} | {r['model']} | {xi} | "
              f"{r['r_max_rot']:g} | {r['r_max_div']:g} | {fmt(r['rot_over_div_far'])} | "
              f"{r['x_min_gy']:.2f} | {r['diag_diff']:.3f} | {r['p_over_rate']:.4g} |")
    for phi in sorted({r["phi"] for r in runs}):
        exponents([r for r in runs if r["phi"] == phi])
    if "--svg" in argv:
        prefix = argv[argv.index("--svg") + 1]
        series = lambda keys: [(label, [(abs(r["rate"]), r[k]) for r in runs if r[k]])
                               for label, k in keys]
        scatter_plot(f"{prefix}-lengths.svg", "Lengths against the shear rate",
                     "gammadot", "length (small diameters)",
                     series([("xi (exp1 fit of g)", "xi"), ("r_max of C_rot", "r_max_rot"),
                             ("r_max of C_div", "r_max_div"), ("x_min of g_y", "x_min_gy")]),
                     logx=True)
        scatter_plot(f"{prefix}-ratios.svg", "C_rot/C_div at large r; diagonal difference",
                     "gammadot", "ratio",
                     series([("C_rot/C_div, r > 0.6 L/2", "rot_over_div_far"),
                             ("|g_ne,se - g_se,ne| / max|g|", "diag_diff")]),
                     logx=True)
    if out_csv and "--from-csv" not in argv:
        keys = list(runs[0].keys())
        with open(out_csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(runs)


if __name__ == "__main__":
    main(sys.argv)
