#!/usr/bin/env python3
"""How a pooled measurement grows with its runs: the fit of the first k runs
of a pooled blocks file (docs/pool_runs.sh's blocks.json), for k = 1 … all,
as a markdown table (docs/reproduction.md, "What limits ell"):

    cargo build --release --example refit_run
    python3 docs/pool_growth.py target/release/examples/refit_run docs/data/chain-65536/rate-5e-5-pooled/blocks.json

The runs are taken in the file's order (its `sources`, one line per run,
each naming how many blocks it gave); each prefix is written to a temporary
blocks file and refitted by refit_run with the current protocol (jackknife
errors over its blocks, the ±50 % start systematic).
"""
import json
import os
import re
import subprocess
import sys
import tempfile


def fmt(v, e, s, digits):
    if v is None:
        return "—"
    err = lambda x: "—" if x is None else f"{x:.{digits}f}"
    return f"{v:.{digits}f} ({err(e)}) ({err(s)})"


def main(argv):
    if len(argv) != 3:
        raise SystemExit(__doc__)
    refit, path = argv[1], argv[2]
    pool = json.load(open(path))
    counts = [int(re.search(r": (\d+) of \d+ blocks", s).group(1)) for s in pool["sources"]]
    if sum(counts) != len(pool["line_blocks"]):
        raise SystemExit(f"{path}: its sources name {sum(counts)} blocks, it holds {len(pool['line_blocks'])}")
    every = pool["state_point"]["corr_every"]
    print("| runs | sampled strain | blocks | model (start) | xi (stat) (sys) | ell (stat) (sys) | ell, relative (quadrature) |")
    print("|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(1, len(counts) + 1):
            n = sum(counts[:k])
            part = dict(pool, sources=pool["sources"][:k], line_blocks=pool["line_blocks"][:n],
                        window_blocks=pool["window_blocks"][:n] if pool["window_blocks"] else [])
            f = os.path.join(tmp, f"blocks-{k}.json")
            json.dump(part, open(f, "w"))
            r = subprocess.run([refit, f], capture_output=True, text=True, check=True)
            fit = json.loads(r.stdout)
            frames = sum(b["frames"] for b in part["line_blocks"])
            names = ", ".join(s.split(":")[0] for s in pool["sources"][:k])
            start = f" from {fit['range'][0]:.2f}" if fit.get("range") and fit.get("model") == "exp2" else ""
            ell, e, s = fit.get("ell"), fit.get("ell_error"), fit.get("ell_systematic")
            rel = "—"
            if ell is not None and e is not None:
                rel = f"{100 * (e ** 2 + (s or 0) ** 2) ** 0.5 / ell:.0f} %"
            print(f"| {names} | {frames * every:.4g} | {n} | {fit.get('model')}{start} | "
                  f"{fmt(fit.get('xi'), fit.get('xi_error'), fit.get('xi_systematic'), 2)} | "
                  f"{fmt(ell, e, s, 1)} | {rel} |")


if __name__ == "__main__":
    main(sys.argv)
