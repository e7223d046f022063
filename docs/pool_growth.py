#!/usr/bin/env python3
"""How a pooled measurement grows with its runs: the fit of the first k runs
of a pool (docs/pool_runs.sh's directory of blocks files, or one blocks
file), for k = 1 … all, as a markdown table (docs/reproduction.md, "What
limits ell"):

    cargo build --release --example refit_run
    python3 docs/pool_growth.py target/release/examples/refit_run docs/data/chain-65536/rate-5e-5-pooled

The runs are taken in the pool's order (its files' `sources`, one line per
run, each naming how many blocks it gave); each prefix is written to a
temporary blocks file and refitted by refit_run with the current protocol
(jackknife errors over its blocks, the ±50 % start systematic, and the
xi and ell of the two shifted refits it comes from).
"""
import glob
import json
import os
import re
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from sweep_runs import jam_package  # noqa: E402


def fmt(v, e, s, digits):
    if v is None:
        return "—"
    err = lambda x: "—" if x is None else f"{x:.{digits}f}"
    return f"{v:.{digits}f} ({err(e)}) ({err(s)})"


def pool_files(path):
    """The blocks files of `path` in the order jam_run's BlockSet::load
    pools them: a file itself; a directory's blocks.json, or else its
    blocks-*.json in name order (docs/cluster.md, "Blocks files")."""
    if os.path.isfile(path):
        return [path]
    if os.path.isfile(os.path.join(path, "blocks.json")):
        return [os.path.join(path, "blocks.json")]
    files = sorted(glob.glob(os.path.join(path, "blocks-*.json")))
    if not files:
        raise SystemExit(f"{path}: no blocks.json or blocks-*.json")
    return files


def is_pool(path):
    """Whether directory `path` holds blocks files (a pool of docs/pool_runs.sh)."""
    return os.path.isfile(os.path.join(path, "blocks.json")) or bool(
        glob.glob(os.path.join(path, "blocks-*.json")))


def frame_strain(sp):
    """The strain between two line frames of a state point (or run config):
    `corr_every` in whole steps, as the run took it (jam.steps_for_interval
    and jam.strain_per_step, the Rust functions BlockSet::strain_sampled
    uses): at 3e-4 and dt = 0.2 a frame every 0.01 is every 167 steps,
    0.01002 strain."""
    jam = jam_package()
    steps = jam.steps_for_interval(sp["corr_every"], sp["rate"], sp["dt"])
    return steps * jam.strain_per_step(sp["rate"], sp["dt"])


def pool_dirs(root):
    """The pools (is_pool) among the directories under `root`, by name."""
    return sorted(d for d in glob.glob(os.path.join(root, "*")) if os.path.isdir(d) and is_pool(d))


def read_pool(path):
    """The blocks of `path` (a blocks file or a pool directory) as one
    blocks file's dict: its files' sources and blocks in order, as
    BlockSet::pool joins them (window blocks only where every file has
    them). The state point is the first file's; refit_run checks that the
    others share it whenever it refits the pool."""
    parts = [json.load(open(f)) for f in pool_files(path)]
    pool = dict(parts[0])
    pool["sources"] = [s for p in parts for s in p.get("sources", [])]
    pool["line_blocks"] = [b for p in parts for b in p["line_blocks"]]
    pool["window_blocks"] = ([b for p in parts for b in p["window_blocks"]]
                             if all(p.get("window_blocks") for p in parts) else [])
    return pool


def run_counts(pool):
    """(run, blocks it gave) for every source line of a blocks file
    (BlockSet's "RUN: K of M blocks, frames [...]"), in the file's order;
    None where the lines do not name every block the file holds."""
    found = [re.match(r"(\S+): (\d+) of \d+ blocks", s) for s in pool.get("sources", [])]
    counts = [(m.group(1), int(m.group(2))) for m in found if m]
    return counts if sum(k for _, k in counts) == len(pool["line_blocks"]) else None


def refit_blocks(refit, pool, lo, hi, sources):
    """refit_run's fit (a dict) of blocks lo..hi of the blocks file `pool`
    (a dict), written with `sources` to a temporary blocks file."""
    part = dict(pool, sources=sources, line_blocks=pool["line_blocks"][lo:hi],
                window_blocks=pool["window_blocks"][lo:hi] if pool["window_blocks"] else [])
    with tempfile.TemporaryDirectory() as tmp:
        f = os.path.join(tmp, "blocks.json")
        json.dump(part, open(f, "w"))
        r = subprocess.run([refit, f], capture_output=True, text=True, check=True)
    return json.loads(r.stdout)


def shifted_refits(fit):
    """`xi, ell` of the refits from the -50 % and +50 % starts (the start
    systematic is the larger change of the two; "none" where a shifted fit
    does not count, "—" without exp2)."""
    xs, ls = fit.get("xi_shifted") or [], fit.get("ell_shifted") or []
    if fit.get("model") != "exp2" or len(xs) != 2 or len(ls) != 2:
        return "—"
    return " / ".join("none" if x is None or l is None else f"{x:.2f}, {l:.1f}"
                      for x, l in zip(xs, ls))


def main(argv):
    if len(argv) != 3:
        raise SystemExit(__doc__)
    refit, path = argv[1], argv[2]
    pool = read_pool(path)
    runs = run_counts(pool)
    if runs is None:
        raise SystemExit(f"{path}: its sources do not name the {len(pool['line_blocks'])} blocks it holds")
    counts = [k for _, k in runs]
    every = frame_strain(pool["state_point"])
    print(f"| runs of {os.path.basename(os.path.abspath(path))} | sampled strain | blocks | model (start) | xi (stat) (sys) | ell (stat) (sys) | ell, relative (quadrature) | refits from the -50 % and +50 % starts: xi, ell |")
    print("|---|---|---|---|---|---|---|---|")
    for k in range(1, len(counts) + 1):
        n = sum(counts[:k])
        fit = refit_blocks(refit, pool, 0, n, pool["sources"][:k])
        frames = sum(b["frames"] for b in pool["line_blocks"][:n])
        names = ", ".join(run for run, _ in runs[:k])
        start = f" from {fit['range'][0]:.2f}" if fit.get("range") and fit.get("model") == "exp2" else ""
        ell, e, s = fit.get("ell"), fit.get("ell_error"), fit.get("ell_systematic")
        rel = "—"
        if ell is not None and e is not None:
            rel = f"{100 * (e ** 2 + (s or 0) ** 2) ** 0.5 / ell:.0f} %"
        print(f"| {names} | {frames * every:.4g} | {n} | {fit.get('model')}{start} | "
              f"{fmt(fit.get('xi'), fit.get('xi_error'), fit.get('xi_systematic'), 2)} | "
              f"{fmt(ell, e, s, 1)} | {rel} | {shifted_refits(fit)} |")


if __name__ == "__main__":
    main(sys.argv)
