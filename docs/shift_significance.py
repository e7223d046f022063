#!/usr/bin/env python3
"""Is the start systematic resolved? Markdown tables for docs/reproduction.md
("Is the start systematic resolved?") from the committed blocks files:

    cargo build --release --example shift_jackknife
    python3 docs/shift_significance.py target/release/examples/shift_jackknife \
        [--json docs/data/start-significance.json]

The start systematic of a quantity (docs/analysis.md, "The fit range and its
systematic error") is the largest change when the exp2 fit start moves by
-50 % or +50 %. The change is measured on the same data as the central fit,
so it carries noise of its own: a shifted fit from a later start sees fewer
points of the short term, one from an earlier start more of the misfit. Its
jackknife error over the blocks (examples/shift_jackknife.rs: every
leave-one-block-out table fitted on the three ranges, the change formed per
table) says whether it is resolved.

Per rate: the rates docs/reproduction.json fits its exponents over
(reproduction_json.chain_rows: per rate at or below 1e-3 the run with the
most sampled strain, exp2 only). Per exponent: the change of the exponent when every rate's start
moves together (reproduction_json.exponent's systematic, its stand-ins
included), with a jackknife error from all the rates' blocks: the rates are
independent, so the variance is the sum over rates of the jackknife variance
with that rate's tables in place of its pooled values. Every pooled value is
checked against fit-current.json and reproduction_json's systematic, so a
stale table is an error, not a silently different number.
"""
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from reproduction_json import chain_rows, exponent, power_law, rows  # noqa: E402
from sweep_runs import jam_package  # noqa: E402

# (key in reproduction_json.rows, key in shift_jackknife's output, exponent, sign)
QUANTITIES = [
    ("xi", "xi", "1/z", -1.0),
    ("ell", "ell", "1/z'", -1.0),
    ("b_over_a", "B_over_A", "B/A exponent", 1.0),
]


def shifts(binary, run):
    """shift_jackknife's report, with its tables, for a committed run directory."""
    path = os.path.join(HERE, "data", "chain-65536", run)
    out = subprocess.run([binary, path, "--tables"], capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{binary} {path}: {out.stderr.strip()}")
    return json.loads(out.stdout)


def close(a, b):
    return a is not None and b is not None and abs(a - b) <= 1e-9 * max(1.0, abs(a), abs(b))


def jackknife_variance(values):
    """The jackknife variance of leave-one-out estimates (jam.jackknife_error squared)."""
    return jam_package().jackknife_error(values) ** 2


def fmt(v, e):
    """`v (e)` with the error's first two digits."""
    if v is None:
        return "–"
    if abs(v) > 1e4:  # a runaway fit (not counted): its size is enough
        return f"{v:.2g}" + (f" ({e:.2g})" if e else "")
    if e is None or e <= 0 or not math.isfinite(e):
        return f"{v:.3g}"
    d = max(0, 1 - math.floor(math.log10(e)))
    return f"{v:.{d}f} ({e:.{d}f})"


def per_rate_rows(pts, reports):
    """One row per rate and quantity: the changes, their errors, their significance."""
    out = []
    for r in pts:
        rep = reports[r["run"]]
        for key, name, _, _ in QUANTITIES:
            q = rep["quantities"][name]
            if not close(q["value"], r[key]):
                raise SystemExit(f"{r['run']}: {name} {q['value']} is not fit-current.json's "
                                 f"{r[key]}: refresh the pool (docs/refresh_pools.sh)")
            # The fixed shifted ranges must give the protocol's own shifted
            # fits (jam_fit::fit_protocol_with, in fit-current.json).
            for k, c in enumerate(q["changes"]):
                theirs = (r["_shifted"][key] + [None, None])[k]
                if c["counts"] and not close(q["value"] + c["change"], theirs):
                    raise SystemExit(f"{r['run']}: the {c['shift']} {name} {q['value'] + c['change']} "
                                     f"is not fit-current.json's {theirs}")
            cells = []
            for c in q["changes"]:
                s = fmt(c["change"], c["change_error"])
                if c["significance"] is not None:
                    s += f", {c['significance']:.1f} sd"
                if not c["counts"]:
                    s += " (not counted)"
                cells.append(s)
            shown = "B/A" if key == "b_over_a" else key
            out.append(f"| {r['rate']:g} | {r['run']} ({r['strain_sampled']:g}) | {shown} | "
                       f"{fmt(q['value'], q['error'])} | {cells[0]} | {cells[1]} |")
    return out


def side_values(r, rep, name, side):
    """A rate's pooled value and per-table values for one shift side, the
    other side standing in where this one does not count (as
    reproduction_json.exponent does); `None` where neither counts."""
    q = rep["quantities"][name]
    counts = [c["counts"] for c in q["changes"]]
    k = side if counts[side] else (1 - side if counts[1 - side] else None)
    if k is None:
        return None
    pooled = q["value"] + q["changes"][k]["change"]
    return pooled, [t[1 + k] for t in q["tables"]]


def exponent_change(x, errs, central, shifted, tables):
    """The change of the power-law exponent of `central` against the rates
    `x` when every value moves to `shifted` (the weights `errs` kept), and
    its jackknife error: `tables[i]` is rate i's list of (central, shifted)
    pairs, one per leave-one-block-out table (`None` values: no error). The
    rates are independent, so the variances of the per-rate jackknifes add."""
    slope = lambda ys: power_law(x, ys, errs)[0]  # noqa: E731
    # Signed changes for the jackknife (an absolute value would fold the
    # tables' changes about zero).
    change = slope(shifted) - slope(central)
    variance = 0.0
    for i, pairs in enumerate(tables):
        if any(c is None or s is None for c, s in pairs):
            return change, None
        deltas = []
        for c_i, s_i in pairs:
            c, y = central[:], shifted[:]
            c[i], y[i] = c_i, s_i
            deltas.append(slope(y) - slope(c))
        variance += jackknife_variance(deltas)
    return change, math.sqrt(variance)


def exponent_changes(pts, reports, rs):
    """Per exponent: its label, the start systematic (checked against
    reproduction_json's) and, per side (-50 %, +50 %), the signed change
    of the exponent and its jackknife error (`None` for a side with no fit)."""
    out = []
    x = [r["rate"] for r in pts]
    for key, name, label, sign in QUANTITIES:
        pts_q = [r for r in pts if r[key] and r[key + "_error"]]
        if len(pts_q) < 3 or len(pts_q) != len(pts):
            raise SystemExit(f"{label}: {len(pts_q)} of {len(pts)} rates with {key}")
        errs = [r[key + "_error"] for r in pts]
        central = [r[key] for r in pts]
        expected = exponent(rs, key, label, sign)["systematic"]
        changes = []
        for side in (0, 1):
            got = [side_values(r, reports[r["run"]], name, side) for r in pts]
            if any(g is None for g in got):
                changes.append(None)
                continue
            tables = [list(zip((t[0] for t in reports[r["run"]]["quantities"][name]["tables"]), g[1]))
                      for r, g in zip(pts, got)]
            changes.append(exponent_change(x, errs, central, [g[0] for g in got], tables))
        worst = max(abs(c[0]) for c in changes if c)
        if not close(worst, expected):
            raise SystemExit(f"{label}: systematic {worst} is not reproduction_json's {expected}")
        out.append({"name": label, "systematic": worst,
                    "changes": [None if c is None else {"shift": shift, "change": c[0], "error": c[1]}
                                for shift, c in zip((-0.5, 0.5), changes)]})
    return out


def exponent_rows(changes):
    """One row per exponent: the change of the exponent at each side and its error."""
    out = []
    for q in changes:
        cells = []
        for c in q["changes"]:
            if c is None:
                cells.append("–")
            else:
                e = c["error"]
                cells.append(fmt(abs(c["change"]), e) + (f", {abs(c['change']) / e:.1f} sd" if e else ""))
        out.append(f"| {q['name']} | {q['systematic']:.3f} | {cells[0]} | {cells[1]} |")
    return out


def main():
    args = sys.argv[1:]
    out_json = None
    if len(args) == 3 and args[1] == "--json":
        out_json = args[2]
        args = args[:1]
    if len(args) != 1:
        raise SystemExit("usage: shift_significance.py SHIFT_JACKKNIFE [--json PATH]")
    binary = args[0]
    rs = chain_rows(rows())
    pts = [r for r in rs if r["model"] == "exp2"]
    reports = {r["run"]: shifts(binary, r["run"]) for r in pts}
    changes = exponent_changes(pts, reports, rs)
    print("| rate | run (sampled strain) | quantity | value (stat) | change at -50 % (jackknife), significance | change at +50 % (jackknife), significance |")
    print("|---|---|---|---|---|---|")
    print("\n".join(per_rate_rows(pts, reports)))
    print()
    print("| exponent | start systematic (reproduction.json) | change with every start at -50 % (jackknife), significance | change with every start at +50 % (jackknife), significance |")
    print("|---|---|---|---|")
    print("\n".join(exponent_rows(changes)))
    if out_json:
        # The exponents' changes with their errors, for status_tables.py's
        # significance column (it checks the systematics against
        # reproduction.json, so a stale file is an error there).
        with open(out_json, "w") as f:
            json.dump({"source": "python3 docs/shift_significance.py SHIFT_JACKKNIFE --json PATH",
                       "exponents": changes}, f, indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
