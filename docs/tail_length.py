#!/usr/bin/env python3
"""The decay length of g(x)'s negative tail alone, against where the tail
starts: a second estimator of ell beside exp2's, for docs/reproduction.md
("Is the start systematic resolved?", the tail paragraph):

    python3 docs/tail_length.py

exp2's ell at the low rates depends on the fit start (start_profile.py): g(x)
is not two exponentials on [x_s, L/2] there. If the long-distance decay
were one exponential, its length would not depend on where the fit
starts once the short term has died out. This fits, from a tail start
x_t to L/2, the one-term form with the periodic image (docs/analysis.md,
"Fitting g(x)"),

    g(x) = -b [exp(-x/ell_t) + exp(-(L - x)/ell_t)],

by least squares (b is linear, so the residual is minimised over ell_t
alone: a grid in log ell_t, then a golden-section search about its best point),
from x_t = x_min + c ell for c in FACTORS: x_min is where g is smallest on
[2, L/2] (the bottom of the negative lobe, at 1.3-1.7 ell here: a one-term
decay cannot follow g before it), ell the rate's exp2 value
(fit-current.json), on every rate reproduction.json fits its exponents
over. The errors are jackknife errors over the pooled blocks
(jam.jackknife_tables), x_t held fixed; the change from the first start to
the second is formed per leave-one-block-out table, so its error is the
change's own (the later starts reach the noise of g, about 2e-4, and
their errors grow fast). A second table fits the first start's length
against the rate (exponent_table), beside exp2's 1/z' over the same rates.
"""
import json
import math
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from reproduction_json import chain_rows, exponent, rows  # noqa: E402
from shift_significance import fmt  # noqa: E402
from sweep_runs import box_length, jam_package  # noqa: E402

# Tail starts past g's minimum, x_t = x_min + c ell, in units of the rate's exp2 ell.
FACTORS = [0.5, 1.0, 1.5, 2.0]
# The search range of ell_t (small diameters) and its grid.
ELL_GRID = np.exp(np.linspace(math.log(1.0), math.log(300.0), 600))


def tail_fit(x, g, L, x_t):
    """(ell_t, b) of g(x) = -b [exp(-x/ell_t) + exp(-(L - x)/ell_t)] fitted by
    least squares on x_t <= x <= L/2; ell_t is None when the best fit is at
    the grid's edge (no decay length in range)."""
    x, g = np.asarray(x, float), np.asarray(g, float)
    m = (x >= x_t) & (x <= L / 2 + 1e-9)
    X, Y = x[m], g[m]
    if len(X) < 3:
        raise ValueError(f"fewer than 3 points from x_t = {x_t} to L/2")

    def residual(ells):
        M = np.exp(-X[None, :] / ells[:, None]) + np.exp(-(L - X[None, :]) / ells[:, None])
        my, mm = M @ Y, np.einsum("ij,ij->i", M, M)
        return Y @ Y - my * my / mm, -my / mm

    r, b = residual(ELL_GRID)
    k = int(np.argmin(r))
    if k == 0 or k == len(ELL_GRID) - 1:
        return None, float(b[k])
    # Golden-section search in log ell between the best grid point's
    # neighbours (the residual is unimodal there).
    lo, hi = math.log(ELL_GRID[k - 1]), math.log(ELL_GRID[k + 1])
    f = lambda u: float(residual(np.array([math.exp(u)]))[0][0])  # noqa: E731
    w = (math.sqrt(5) - 1) / 2
    a, b_ = hi - w * (hi - lo), lo + w * (hi - lo)
    fa, fb = f(a), f(b_)
    while hi - lo > 1e-10:
        if fa < fb:
            hi, b_, fb = b_, a, fa
            a = hi - w * (hi - lo)
            fa = f(a)
        else:
            lo, a, fa = a, b_, fb
            b_ = lo + w * (hi - lo)
            fb = f(b_)
    ell = math.exp((lo + hi) / 2)
    return ell, float(residual(np.array([ell]))[1][0])


def tail_report(path, L, ell):
    """The x of g's minimum in [2, L/2]; per factor, (x_t, ell_t pooled, its
    jackknife error); and the change from the first factor's ell_t to the
    second's with its jackknife error."""
    jam = jam_package()
    t = jam.jackknife_tables(path)
    x, g = t["pooled"]["corr"]["x"], t["pooled"]["corr"]["g"]
    inside = (x >= 2) & (x <= L / 2 + 1e-9)  # past the contact shells
    x_min = float(x[inside][np.argmin(g[inside])])
    out, per_table = [], []
    for c in FACTORS:
        x_t = x_min + c * ell
        pooled = tail_fit(x, g, L, x_t)[0]
        loo = [tail_fit(s["corr"]["x"], s["corr"]["g"], L, x_t)[0] for s in t["leave_one_out"]]
        err = None if pooled is None or None in loo else jam.jackknife_error(loo)
        out.append((x_t, pooled, err))
        per_table.append(loo)
    first, second = per_table[0], per_table[1]
    if out[0][1] is None or out[1][1] is None or None in first or None in second:
        return x_min, out, None
    change = out[1][1] - out[0][1]
    return x_min, out, (change, jam.jackknife_error([b - a for a, b in zip(first, second)]))


def main():
    pts = [r for r in chain_rows(rows()) if r["model"] == "exp2"]
    first = []
    heads = " | ".join(f"from x_min + {c:g} ell" for c in FACTORS)
    print(f"| rate | run (sampled strain) | exp2 ell (stat) | minimum of g at | {heads} | "
          f"change from x_min + {FACTORS[0]:g} ell to + {FACTORS[1]:g} ell (jackknife), significance |")
    print("|---|---|---|---|" + "---|" * len(FACTORS) + "---|")
    for r in pts:
        path = os.path.join(HERE, "data", "chain-65536", r["run"])
        L = box_length(json.load(open(os.path.join(path, "run.json")))["config"])
        x_min, cells, change = tail_report(path, L, r["ell"])
        shown = " | ".join(f"{x_t:.1f}: {fmt(v, e)}" for x_t, v, e in cells)
        ch = "–" if change is None else (
            f"{fmt(change[0], change[1])}, {abs(change[0]) / change[1]:.1f} sd")
        print(f"| {r['rate']:g} | {r['run']} ({r['strain_sampled']:g}) | "
              f"{fmt(r['ell'], r['ell_error'])} | {x_min:.1f} ({x_min / r['ell']:.2f} ell) | {shown} | {ch} |")
        first.append((r["rate"], cells[0][1], cells[0][2]))
    print()
    print(exponent_table(first, pts))


def exponent_table(first, pts):
    """The tail length from the first start against the rate: its power-law
    exponent (weighted least squares in logs, the error times
    sqrt(chi²/dof) where that exceeds 1, as reproduction_json.exponent does
    for exp2's ell), beside exp2's 1/z' over the same rates: a second
    estimate of 1/z' with its own statistical error."""
    # The tail's lengths as rows of exp2 ells without shifted fits, so
    # that the one exponent fit (and its chi² scaling) serves both.
    tail = [{"rate": g, "n": None, "model": "exp2", "ell": v, "ell_error": e, "_shifted": {"ell": []}}
            for g, v, e in first if v is not None and e]
    out = ["| ell estimator | rates | exponent of ell against the rate (stat) | chi²/dof |",
           "|---|---|---|---|"]
    if len(tail) >= 3:
        t = exponent(tail, "ell", "1/z'", -1)
        out.append(f"| tail from x_min + {FACTORS[0]:g} ell | {', '.join(f'{g:g}' for g in t['rates'])} | "
                   f"{fmt(t['value'], t['error'])} | {t['chi2_per_dof']:.2f} |")
    q = exponent(pts, "ell", "1/z'", -1)
    out.append(f"| exp2 (1/z' of reproduction.json, its statistical error) | "
               f"{', '.join(f'{g:g}' for g in q['rates'])} | {fmt(q['value'], q['error'])} | "
               f"{q['chi2_per_dof']:.2f} |")
    return "\n".join(out)


if __name__ == "__main__":
    main()
