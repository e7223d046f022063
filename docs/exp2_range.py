#!/usr/bin/env python3
"""How the two-exponential fit of g(x) depends on where its range starts.

    python3 docs/exp2_range.py runs/chain-65536 [--from 2,3,4,5] [--csv docs/exp2-range-65536.csv]
    python3 docs/exp2_range.py --from-csv docs/exp2-range-65536.csv

For every finished rate (a `summary.json`) of every phi it runs
`jam fit CORR --model exp2 --L L --range LO:L/2 --json` (the binary from
$JAM, default target/release/jam) for each start LO, and prints one
markdown row per rate: xi, ell (covariance errors, inflated as `jam fit`
does) and B/A for each start, with `*` where the fit carries a verdict
(NonQuadraticChi2, a parameter at its bound, ...), `--` where it failed.
--from-csv prints the table again from the CSV that --csv wrote (the sweep
directories are not kept). Needs the jam package (docs/python.md) for the
box side.
"""

import csv
import json
import os
import subprocess
import sys

from sweep_runs import box_length, config, finished_runs, read_table


def starts(argv):
    if "--from" in argv:
        return [float(v) for v in argv[argv.index("--from") + 1].split(",")]
    return [2.0, 3.0, 4.0, 5.0]


def fit(jam, corr, length, lo):
    out = subprocess.run(
        [jam, "fit", corr, "--model", "exp2", "--L", f"{length}",
         "--range", f"{lo}:{length / 2}", "--json"],
        capture_output=True, text=True)
    if out.returncode != 0:
        return {"error": out.stderr.strip().splitlines()[-1] if out.stderr else "failed"}
    d = json.loads(out.stdout)
    p, e = d.get("params", {}), d.get("stderr", {})
    if not p:
        return {"error": d.get("status", "no parameters")}
    return {
        "xi": p["xi"], "xi_err": e.get("xi"),
        "ell": p["ell"], "ell_err": e.get("ell"),
        "B_over_A": p["B"] / p["A"] if p.get("A") else None,
        "flagged": bool(d.get("status")) and d.get("status") != "Ok",
        "status": d.get("status", ""),
    }


def cell(f):
    if "error" in f:
        return "--"
    star = "*" if f["flagged"] else ""
    num = lambda v, spec: "?" if v is None else format(v, spec)
    return (f"xi {num(f['xi'], '.2f')}({num(f['xi_err'], '.2f')}), "
            f"ell {num(f['ell'], '.1f')}({num(f['ell_err'], '.1f')}), "
            f"B/A {num(f['B_over_A'], '.3f')}{star}")


def from_csv(path):
    """The rows of a CSV that --csv wrote, as `fit` returns them."""
    rows = []
    for r in read_table(path):
        r["flagged"] = r["flagged"] == "True"
        r["status"] = r["status"] or ""
        if r.get("error") is None:
            r.pop("error", None)
        rows.append(r)
    return rows


def main(argv):
    if len(argv) < 2:
        sys.exit(__doc__)
    if "--from-csv" in argv:
        rows = from_csv(argv[argv.index("--from-csv") + 1])
        los = sorted({r["from"] for r in rows})
    else:
        rows, los = fits(argv[1], starts(argv)), starts(argv)
    table(rows, los)
    if "--csv" in argv and "--from-csv" not in argv:
        fields = ["phi", "rate", "n", "from", "xi", "xi_err", "ell", "ell_err", "B_over_A",
                  "flagged", "status", "error"]
        with open(argv[argv.index("--csv") + 1], "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=fields)
            w.writeheader()
            for r in rows:
                w.writerow({k: r.get(k, "") for k in fields})


def fits(top, los):
    """`jam fit` from every start of `los` on every finished rate under `top`."""
    jam = os.environ.get("JAM", "target/release/jam")
    rows = []
    for d in finished_runs(top):
        cfg = config(d)
        length = box_length(cfg)
        for lo in los:
            f = fit(jam, os.path.join(d, "corr.csv"), length, lo)
            rows.append({"phi": cfg["phi"], "rate": abs(cfg["rate"]), "n": cfg["n"],
                         "from": lo, **f})
    return rows


def table(rows, los):
    """The markdown table, one row per (phi, rate), one cell per start."""
    rows.sort(key=lambda r: (r["phi"], -r["rate"], r["from"]))
    print("| phi | gammadot | " + " | ".join(f"from x = {lo:g}" for lo in los) + " |")
    print("|---|---|" + "---|" * len(los))
    keys = sorted({(r["phi"], r["rate"]) for r in rows}, key=lambda k: (k[0], -k[1]))
    for phi, rate in keys:
        cells = [cell(r) for lo in los for r in rows
                 if r["phi"] == phi and r["rate"] == rate and r["from"] == lo]
        print(f"| {phi} | {rate:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main(sys.argv)
