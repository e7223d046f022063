#!/usr/bin/env python3
"""C_rot/C_div at large r block by block, to see a slow relaxation after a
rate change (docs/reproduction.md, "C_rot/C_div at large r"):

    python3 docs/block_trend.py [--refit REFIT] docs/data/chain-65536/rate-1e-3-long60 ...

First, for every pool (a directory of docs/pool_runs.sh's blocks files, or
one blocks file), one markdown row: its rate, its blocks, the measure over all of them with
its jackknife error, and the measure with the first block left out. Then,
for every run in every pool (its `sources`, in order), one row: the first block's
value, the mean and standard deviation of the run's other blocks, and the
first block's distance from that mean in those standard deviations. A
block's value is its jackknife pseudo-value `n q - (n - 1) q_(i)` (q the
pooled measure, q_(i) the one without block i: for a smooth measure the
block's own value to first order), of docs/reproduction.py's measure: the
mean of C_rot/C_div over the annuli at r >= 0.6 L/2, and beside it the
same distance for the mean of g(x) over three ranges of x (G_BANDS). With --refit REFIT
(the refit_run example: cargo build --release --example refit_run) a third
table: every pool's fit by the current protocol with all its blocks and
with the first left out (xi, ell and B/A, and ell's shift in its
statistical errors). Needs the jam package (jam.jackknife_tables;
docs/python.md).
"""
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from pool_growth import read_pool, refit_blocks, run_counts  # noqa: E402
from reproduction import far_ratio  # noqa: E402
from sweep_runs import jam_package  # noqa: E402


def window_rows(w):
    """jam.jackknife_tables' windows columns as the rows far_ratio reads."""
    return [{"r": r, "c_rot_over_c_div": c} for r, c in zip(w["r"], w["c_rot_over_c_div"])]


def measures(path):
    """(the blocks file, the pooled C_rot/C_div at large r, its
    leave-one-block-out values)."""
    return far_measures(*tables(path))


def far_measures(b, t):
    """measures() of a blocks file `b` and its jackknife tables `t`."""
    far = lambda tab: far_ratio(window_rows(tab["windows"]), b["length"])  # noqa: E731
    return b, far(t["pooled"]), [far(x) for x in t["leave_one_out"]]


def tables(path):
    """(the pool's blocks as one dict, jam.jackknife_tables of it)."""
    return read_pool(path), jam_package().jackknife_tables(path)


G_BANDS = [(2, 4), (6, 12), (12, 30)]
"""The x ranges of g(x) (small diameters) whose means are followed block by
block beside C_rot/C_div: the first shells, the xi decay, the negative tail."""


def g_band(corr, lo, hi):
    """The mean of g(x) over lo <= x <= hi of a corr table (its columns)."""
    v = [g for x, g in zip(corr["x"], corr["g"]) if lo <= x <= hi]
    return sum(v) / len(v)


def pseudo_values(q, loo):
    """The blocks' jackknife pseudo-values n q - (n - 1) q_(i)."""
    n = len(loo)
    return [n * q - (n - 1) * x for x in loo]


def first_offset(values):
    """(first, mean of the others, their sd, (first - mean) / sd)."""
    rest = values[1:]
    mean, sd = statistics.mean(rest), statistics.stdev(rest)
    return values[0], mean, sd, (values[0] - mean) / sd


def name(path):
    """A pool's name: its directory's."""
    path = os.path.abspath(path)
    return os.path.basename(path if os.path.isdir(path) else os.path.dirname(path))


def fit_cells(fit):
    if fit.get("model") != "exp2":
        return f"{fit.get('model')} | xi {fit['xi']:.3f}"
    return (f"exp2 | xi {fit['xi']:.2f} ({fit['xi_error']:.2f}), ell {fit['ell']:.2f} "
            f"({fit['ell_error']:.2f}), B/A {fit['B_over_A']:.4f}")


def main(argv):
    refit_run = None
    if "--refit" in argv:
        i = argv.index("--refit")
        refit_run = argv[i + 1]
        argv = argv[:i] + argv[i + 2:]
    paths = argv
    if not paths:
        sys.exit(__doc__)
    loaded = [(path, tables(path)) for path in paths]
    files = [(path, *far_measures(b, t)) for path, (b, t) in loaded]
    print("| pool | rate | blocks | C_rot/C_div at large r (jackknife) | first block left out |")
    print("|---|---|---|---|---|")
    for path, b, q, loo in files:
        err = jam_package().jackknife_error(loo)
        print(f"| {name(path)} | {b['state_point']['rate']:g} | {len(loo)} | {q:.3f} ({err * 1000:.0f}) "
              f"| {loo[0]:.3f} |")
    print()
    bands = ", ".join(f"{lo}-{hi}" for lo, hi in G_BANDS)
    print("| pool | run | blocks | first block | the others, mean (sd) | first - mean, in sd "
          f"| g(x) on x = {bands}: first - mean, in sd |")
    print("|---|---|---|---|---|---|---|")
    for (path, b, q, loo), (_, (_, t)) in zip(files, loaded):
        values = pseudo_values(q, loo)
        g_values = [pseudo_values(g_band(t["pooled"]["corr"], lo, hi),
                                  [g_band(x["corr"], lo, hi) for x in t["leave_one_out"]])
                    for lo, hi in G_BANDS]
        start = 0
        for run, k in run_counts(b) or [(name(path), len(values))]:
            mine = slice(start, start + k)
            start += k
            if k < 3:
                continue
            first, mean, sd, off = first_offset(values[mine])
            g_off = ", ".join(f"{first_offset(g[mine])[3]:+.1f}" for g in g_values)
            print(f"| {name(path)} | {run} | {k} | {first:.3f} | {mean:.3f} ({sd:.3f}) | {off:+.1f} "
                  f"| {g_off} |")
    if refit_run is None:
        return
    print()
    print("| pool | all blocks: model, fit | the first left out: model, fit "
          "| ell's shift, in its errors |")
    print("|---|---|---|---|")
    for path, pool, _, loo in files:
        n = len(loo)
        a = refit_blocks(refit_run, pool, 0, n, pool["sources"])
        b = refit_blocks(refit_run, pool, 1, n, ["the first block left out"] + pool["sources"])
        shift = ""
        if a.get("ell") and b.get("ell"):
            shift = f"{(b['ell'] - a['ell']) / a['ell_error']:+.2f}"
        print(f"| {name(path)} | {fit_cells(a)} | {fit_cells(b)} | {shift} |")


if __name__ == "__main__":
    main(sys.argv[1:])
