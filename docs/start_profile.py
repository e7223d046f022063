#!/usr/bin/env python3
"""ell against a fixed fit start, with the errors of the changes: does exp2
have a plateau in its start? docs/reproduction.md, "Is the start systematic
resolved?", from the committed blocks files:

    cargo build --release --example shift_jackknife
    python3 docs/start_profile.py target/release/examples/shift_jackknife docs/data/start-profile-65536.csv

Per rate of docs/reproduction.json's exponents (reproduction_json.rows: the
run with the most sampled strain, exp2 only), exp2 is fitted on [x, L/2]
for every grid point x from 1.5 xi to 5 xi (xi the rule's), and the changes
of ell, xi and B/A from the rule's start x_s come with their jackknife
errors over the blocks (examples/shift_jackknife.rs --starts: the changes
are formed in every leave-one-block-out table, so they are far better
determined than the values). Writes every start to the CSV and prints a
markdown table of ell's change at the grid points nearest 1.5, 2, ... 4.5
xi (`start: change (error)`; "not Ok": a fit the protocol would not
count, its verdict not Ok).
"""
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from reproduction_json import rows  # noqa: E402
from shift_significance import close, fmt  # noqa: E402

FACTORS = [1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5]
FIRST, LAST = 1.5, 5.0  # the starts of the CSV, in units of xi
COLUMNS = ["run", "rate", "strain_sampled", "start", "start_over_xi", "counts"] + [
    f"{q}{s}" for q in ["ell", "xi", "b_over_a"] for s in ["", "_change", "_change_error"]]


def grid_spacing(run_dir):
    """The x spacing of the run's corr.csv (its second row's x)."""
    with open(os.path.join(run_dir, "corr.csv")) as f:
        data = list(csv.DictReader(f))
    return float(data[1]["x"]) - float(data[0]["x"])


def profile(binary, r):
    """The CSV rows of one rate: every grid start from FIRST xi to LAST xi."""
    run_dir = os.path.join(HERE, "data", "chain-65536", r["run"])
    h = grid_spacing(run_dir)
    ks = range(round(FIRST * r["xi"] / h), round(LAST * r["xi"] / h) + 1)
    # Just below each grid point, so that the point is in the range.
    starts = [(k - 1e-6) * h for k in ks]
    out = subprocess.run([binary, run_dir, "--starts", ",".join(f"{s:.9f}" for s in starts)],
                         capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(f"{binary} {run_dir}: {out.stderr.strip()}")
    rep = json.loads(out.stdout)
    q = rep["quantities"]
    if not close(q["ell"]["value"], r["ell"]):
        raise SystemExit(f"{r['run']}: ell {q['ell']['value']} is not fit-current.json's "
                         f"{r['ell']}: refresh the pool (docs/refresh_pools.sh)")
    found = []
    for i, (k, s) in enumerate(zip(ks, starts)):
        row = {"run": r["run"], "rate": r["rate"], "strain_sampled": r["strain_sampled"],
               "start": round(k * h, 6), "start_over_xi": round(k * h / r["xi"], 4),
               "counts": q["ell"]["changes"][i]["counts"]}
        for key, name in [("ell", "ell"), ("xi", "xi"), ("b_over_a", "B_over_A")]:
            c = q[name]["changes"][i]
            row[key] = None if c["change"] is None else q[name]["value"] + c["change"]
            row[key + "_change"] = c["change"]
            row[key + "_change_error"] = c["change_error"]
        found.append(row)
    return rep["range"][0], h, found


def cell(row):
    """`start: change (error)` of ell."""
    if row is None or row["ell_change"] is None:
        return "–"
    s = fmt(row["ell_change"], row["ell_change_error"]) if row["ell_change_error"] else "0"
    return f"{row['start']:.2f}: " + s + ("" if row["counts"] else " (not Ok)")


def main():
    if len(sys.argv) != 3:
        raise SystemExit("usage: start_profile.py SHIFT_JACKKNIFE CSV")
    binary, path = sys.argv[1:]
    pts = [r for r in rows() if r["model"] == "exp2"]
    table, every = [], []
    for r in pts:
        x_s, h, found = profile(binary, r)
        every += found
        nearest = []
        for c in FACTORS:
            # The grid point nearest c xi (the rule's start in its column).
            target = x_s if c == 3.0 else c * r["xi"]
            best = min(found, key=lambda row: abs(row["start"] - target))
            nearest.append(best if abs(best["start"] - target) <= 0.5 * h + 1e-9 else None)
        cells = [cell(n) if c != 3.0 else f"{x_s:.2f}: ell {fmt(r['ell'], r['ell_error'])}"
                 for c, n in zip(FACTORS, nearest)]
        table.append(f"| {r['rate']:g} | {r['run']} ({r['strain_sampled']:g}) | {r['xi']:.2f} | "
                     + " | ".join(cells) + " |")
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=COLUMNS, lineterminator="\n")
        w.writeheader()
        for row in every:
            w.writerow({k: ("" if v is None else v) for k, v in row.items()})
    heads = " | ".join(f"{c:g} xi" if c != 3.0 else "the rule's start x_s (3 xi <= x_s)"
                       for c in FACTORS)
    print(f"| rate | run (sampled strain) | xi | {heads} |")
    print("|---" * (3 + len(FACTORS)) + "|")
    print("\n".join(table))


if __name__ == "__main__":
    main()
