#!/usr/bin/env python3
"""The exponents' history: 1/z, 1/z' and the B/A exponent as each state of
the pools gave them, in docs/data/exponent-history.csv, and its table in
docs/reproduction.md ("First exponents from the exp2 rates of this chain"):

    python3 docs/exponent_history.py                  # print the tables
    python3 docs/exponent_history.py --record LABEL   # add the current state
    python3 docs/exponent_history.py --seed           # rebuild from git (once)

A row is one state: the rates the exponents were fitted over with their
sampled strains, and each exponent's value, statistical error, start
systematic and chi²/dof, as docs/reproduction.json held them. `--record`
(docs/refresh_pools.sh, after it regenerated the JSON) adds the current
JSON as a row named LABEL (the refresh names it `after COMMIT`, the HEAD
it was made on) unless the last row is the same state; `--seed`
reads every committed version of the JSON (`git log -- docs/reproduction.json`)
and kept each change of the exponents, named by its commit. Why a file:
the page's prose once quoted this history by hand and went stale (the lead
quoted values two refreshes old); a table made from a file that the
refresh itself extends cannot. Printed first, the current exponents with
chi²/dof and their local slopes between neighbouring rates, from the JSON.
"""
import csv
import json
import math
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
from status_tables import triple  # noqa: E402

CSV = os.path.join(HERE, "data", "exponent-history.csv")
JSON = os.path.join(HERE, "reproduction.json")
NAMES = ["1/z", "1/z'", "B/A exponent"]
FIELDS = ["label", "strains"] + [f"{n} {k}" for n in NAMES
                                 for k in ("value", "error", "systematic", "chi2/dof")]


def state(doc, label):
    """The row of one reproduction.json: `strains` lists `rate:strain` for
    every rate an exponent was fitted over, highest rate first."""
    q = {x["name"]: x for x in doc["quantities"]}
    fitted = set()
    for n in NAMES:
        fitted.update((q.get(n) or {}).get("rates") or [])
    strain = {r["rate"]: r["strain_sampled"] for r in doc["rates"]}
    row = {"label": label,
           "strains": " ".join(f"{r:g}:{strain[r]:g}" for r in sorted(fitted, reverse=True))}
    for n in NAMES:
        x = q.get(n) or {}
        for k, key in (("value", "value"), ("error", "error"),
                       ("systematic", "systematic"), ("chi2/dof", "chi2_per_dof")):
            v = x.get(key)
            row[f"{n} {k}"] = "" if v is None else repr(float(v))
    return row


def same(a, b):
    """Two rows of one state: the same strains and exponents (labels aside),
    to 1e-9 (a refit on another machine differs in the last digits)."""
    if a["strains"] != b["strains"]:
        return False
    for f in FIELDS[2:]:
        x, y = number(a[f]), number(b[f])
        if (x is None) != (y is None):
            return False
        if x is not None and abs(x - y) > 1e-9 * max(1.0, abs(x), abs(y)):
            return False
    return True


def read(path=CSV):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        if list(r) != FIELDS:
            raise SystemExit(f"{path}: columns {list(r)}, not {FIELDS}")
    return rows


def write(rows, path=CSV):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, FIELDS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)


def record(rows, doc, label):
    """`rows` with the state of `doc` added as LABEL, unless it is the last
    row's; a last row of the same LABEL (an earlier refresh on the same
    commit, not committed) is replaced."""
    new = state(doc, label)
    if rows and same(rows[-1], new):
        return rows, False
    if rows and rows[-1]["label"] == label:
        rows = rows[:-1]
    return rows + [new], True


def seed():
    """One row per committed change of the exponents, oldest first."""
    commits = subprocess.run(["git", "log", "--reverse", "--format=%h", "--", "docs/reproduction.json"],
                             cwd=os.path.dirname(HERE), capture_output=True, text=True,
                             check=True).stdout.split()
    rows = []
    for c in commits:
        text = subprocess.run(["git", "show", f"{c}:docs/reproduction.json"], cwd=os.path.dirname(HERE),
                              capture_output=True, text=True, check=True).stdout
        rows, _ = record(rows, json.loads(text), c)
    return rows


def number(s):
    return None if s == "" else float(s)


def cell(r, n):
    """`value (stat) (sys)` and the combined error of exponent `n` in row `r`."""
    v, e, s = (number(r[f"{n} {k}"]) for k in ("value", "error", "systematic"))
    if v is None:
        return "—", "—"
    if e is None:
        return f"{v:.3f}", "—"
    combined = "—" if s is None else f"{math.hypot(e, s):.3g}"
    return triple(v, e, s, two=True), combined


def table(rows):
    """The markdown table, newest state first."""
    head = ("| recorded | rate: sampled strain (the exponents' rates) | "
            + " | ".join(f"{n} (stat) (start sys) | combined" for n in NAMES)
            + " | chi²/dof (1/z, 1/z', B/A) |")
    out = [head, "|" + "---|" * (3 + 2 * len(NAMES))]
    for r in reversed(rows):
        cells = []
        for n in NAMES:
            cells.extend(cell(r, n))
        chi2 = ", ".join("—" if number(r[f"{n} chi2/dof"]) is None else f"{number(r[f'{n} chi2/dof']):.2f}"
                         for n in NAMES)
        strains = ", ".join(s.replace(":", ": ") for s in r["strains"].split())
        out.append(f"| {r['label']} | {strains} | " + " | ".join(cells) + f" | {chi2} |")
    return "\n".join(out)


def paren(v, e):
    """`v (e)` with the error's first two digits in units of the last digit."""
    if not e or not math.isfinite(e):
        return f"{v:.3f}"
    d = max(0, 1 - math.floor(math.log10(e)))
    return f"{v:.{d}f} ({round(e * 10 ** d):d})"


def current_table(doc):
    """The exponents of `doc` with chi²/dof and the local slopes between
    neighbouring rates (reproduction.json's `local_slopes`)."""
    head = ("| quantity | rates | here (stat) (start sys) | chi²/dof | "
            "local slopes between neighbouring rates | paper |")
    out = [head, "|---|---|---|---|---|---|"]
    for q in (x for x in doc["quantities"] if x["name"] in NAMES):
        if q.get("value") is None:
            continue
        rates = ", ".join(f"{r:g}" for r in q["rates"])
        here = triple(q["value"], q["error"], q["systematic"], two=True)
        slopes = ", ".join(f"{s['rates'][0]:g} → {s['rates'][1]:g}: {paren(s['value'], s['error'])}"
                           for s in q.get("local_slopes") or [])
        chi2 = q.get("chi2_per_dof")
        out.append(f"| {q['name']} | {rates} | {here} | {'—' if chi2 is None else f'{chi2:.2f}'} | "
                   f"{slopes} | {q.get('paper', '—')} |")
    return "\n".join(out)


def main(argv):
    if argv[:1] == ["--seed"]:
        write(seed())
        print(f"{CSV}: rebuilt from git")
    elif argv[:1] == ["--record"] and len(argv) == 2:
        rows, added = record(read(), json.load(open(JSON)), argv[1])
        if added:
            write(rows)
        print(f"{CSV}: " + ("state added as " + argv[1] if added else "the state is the last row's"))
    elif not argv:
        print(current_table(json.load(open(JSON))))
        print()
        print(table(read()))
    else:
        raise SystemExit("usage: exponent_history.py [--record LABEL | --seed]")


if __name__ == "__main__":
    main(sys.argv[1:])
