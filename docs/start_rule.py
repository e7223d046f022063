#!/usr/bin/env python3
"""How the exp2 results of a run depend on the start rule's multiple of xi
(docs/analysis.md, "The fit range and its systematic error").

    python3 docs/start_rule.py REFIT RUN_DIR|POOL_DIR|BLOCKS_FILE... > docs/data/start-rule-65536.csv

REFIT is the refit_run example (`cargo build --release --example refit_run`,
target/release/examples/refit_run). For every run directory (with its
checkpoint.json; a run still going is refitted from its complete blocks,
`--full-blocks`), pool directory (docs/pool_runs.sh's: all the blocks of
its blocks files, the row named after it) or blocks file (all its blocks,
the row named after its directory) and every factor c in C below, it refits g(x) with the
start rule `c xi <= x_s` (jackknife errors, the ±50 % start systematic)
and writes one CSV row.
"""

import csv
import json
import os
import re
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pool_growth import frame_strain  # noqa: E402

C = [1, 1.5, 2, 2.5, 3, 3.5, 4]
FIELDS = ["xi", "xi_error", "xi_systematic", "ell", "ell_error", "ell_systematic",
          "B_over_A", "B_over_A_error", "B_over_A_systematic", "xi_exp1", "xi_exp1_error"]


def main(argv):
    if len(argv) < 3:
        raise SystemExit(__doc__)
    refit, dirs = argv[1], argv[2:]
    out = csv.writer(sys.stdout, lineterminator="\n")
    out.writerow(["run", "rate", "sampled_strain", "blocks", "factor", "model", "start"] + FIELDS)
    for d in dirs:
        if os.path.isfile(d):
            # A blocks file (docs/pool_runs.sh): the row is named after its
            # directory.
            rate = json.load(open(d))["state_point"]["rate"]
            name = os.path.basename(os.path.dirname(os.path.abspath(d)))
        else:
            rate = json.load(open(os.path.join(d, "run.json")))["config"]["rate"]
            name = os.path.basename(d.rstrip("/"))
        blocks = sampled = None
        for c in C:
            r = subprocess.run([refit, d, "--full-blocks", "--xi-multiple", str(c)],
                               capture_output=True, text=True, check=True)
            fit = json.loads(r.stdout)
            if blocks is None:
                blocks, sampled = used(r.stderr, float(fit_interval(d)))
            row = [name, rate, f"{sampled:.3g}", blocks, c,
                   fit.get("model"), f"{fit['range'][0]:.4g}" if fit.get("range") else ""]
            row += ["" if fit.get(k) is None else f"{fit[k]:.5g}" for k in FIELDS]
            out.writerow(row)


def fit_interval(d):
    """The strain between line frames of a run directory or blocks file, in
    whole steps as the run took it (pool_growth.frame_strain)."""
    if os.path.isfile(d):
        return frame_strain(json.load(open(d))["state_point"])
    return frame_strain(json.load(open(os.path.join(d, "run.json")))["config"])


def used(stderr, corr_every):
    """The blocks refit_run used, from its stderr lines `NAME: k of n
    blocks, frames [...]` (jam_run::blocks's sources): their number and
    the strain they sampled (frames times the frame interval)."""
    frames = []
    for line in stderr.splitlines():
        m = re.search(r": \d+ of \d+ blocks, frames \[(.*)\]$", line)
        if m and m.group(1):
            frames += [int(x) for x in m.group(1).split(",")]
    return len(frames), sum(frames) * corr_every


if __name__ == "__main__":
    main(sys.argv)
