#!/usr/bin/env python3
"""Exponents of the two-exponential fits against the rate, per fit start.

    python3 docs/exp2_range.py runs/chain-65536 --csv docs/exp2-range-65536.csv
    python3 docs/ell_power.py docs/exp2-range-65536.csv [--phi 0.8433] [--max-rate R]

For each start x_lo of the exp2 fit range (the rows of the CSV that
`docs/exp2_range.py` writes), it takes the rates (at most R) whose fit is
well determined by the verdicts of docs/analysis.md, "Fit models" (ell <= 0.4 L, B/A >= 0.01,
xi/ell <= 0.8, relative error of ell at most 50%, no singular Jacobian)
and fits, with jam.power_law (jam_fit::fit_power, the fit of
`jam fit --model power`; through sweep_runs.power_law):

- ell against gammadot (weighted by ell's covariance error): 1/z' = -a;
- xi (of the exp2 fit) against gammadot: 1/z = -a;
- B/A against gammadot (no errors in the table: equal weights in logs,
  errors scaled by chi^2/dof); the exponent is a in B/A ~ gammadot^a.

Where a fit weighted by the quoted errors has chi^2/dof > 1, its exponent
error is multiplied by sqrt(chi^2/dof) (the quoted errors are too small,
`docs/reproduction.md`). One markdown row per start; rates used listed.
Needs the jam package (docs/python.md).
"""

import csv
import math
import sys

from sweep_runs import box_length, power_law


def arg(argv, name, default):
    return argv[argv.index(name) + 1] if name in argv else default


def usable(r, phi):
    """docs/analysis.md, "Fit models": the exp2 fit is not ill-determined."""
    try:
        xi, ell, ba = float(r["xi"]), float(r["ell"]), float(r["B_over_A"])
        xe, ee = float(r["xi_err"]), float(r["ell_err"])
    except (ValueError, KeyError):
        return False
    length = box_length({"n": int(r["n"]), "phi": phi, "ratio": 1.4})
    return (not r.get("error") and "SingularJacobian" not in r.get("status", "")
            and ell <= 0.4 * length and ba >= 0.01 and xi / ell <= 0.8
            and all(math.isfinite(v) and v > 0 for v in (xe, ee)) and ee / ell <= 0.5)


def power(rows, column, err):
    """The power law of `column` against the rate (weighted by `err`, or
    equal weights in logs without it): (a, da, chi2/dof), the error of a
    weighted fit scaled by sqrt(chi^2/dof) where that exceeds 1."""
    a, da, chi2, _ = power_law([float(r["rate"]) for r in rows], [float(r[column]) for r in rows],
                               [float(r[err]) for r in rows] if err else None)
    return None if a is None else (a, da, chi2)


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    phi = float(arg(argv, "--phi", "0.8433"))
    max_rate = float(arg(argv, "--max-rate", "inf"))
    rows = [r for r in csv.DictReader(open(argv[1]))
            if abs(float(r["phi"]) - phi) < 1e-9 and float(r["rate"]) <= max_rate]
    print("| fit from x = | rates used | 1/z' (ell) | chi^2/dof | 1/z (exp2 xi) | B/A exponent |")
    print("|---|---|---|---|---|---|")
    for lo in sorted({float(r["from"]) for r in rows}):
        ok = [r for r in rows if float(r["from"]) == lo and usable(r, phi)]
        ok.sort(key=lambda r: -float(r["rate"]))
        rates = ", ".join(f"{float(r['rate']):g}" for r in ok)
        if len(ok) < 3:
            print(f"| {lo:g} | {rates or '-'} | fewer than 3 usable rates | | | |")
            continue
        ell = power(ok, "ell", "ell_err")
        xi = power(ok, "xi", "xi_err")
        ba = power(ok, "B_over_A", None)
        fmt = lambda f, sign: "--" if f is None else f"{sign * f[0]:.3f} +- {f[1]:.3f}"
        chi = "--" if ell is None else f"{ell[2]:.2f}"
        print(f"| {lo:g} | {rates} | {fmt(ell, -1)} | {chi} | {fmt(xi, -1)} | {fmt(ba, 1)} |")


if __name__ == "__main__":
    main(sys.argv)
