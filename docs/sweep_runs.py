"""Shared by the docs/*.py scripts: the finished runs of a `jam sweep`
directory, a committed CSV table read back, the box side of a run, power
laws with errors, and scatter plots. The numbers come from the jam package
(`pip install ./crates/jam-py`, docs/python.md: the box side and the
power-law fit live once, in jam-core and jam-fit), the plots from
matplotlib (`pip install matplotlib`)."""

import csv
import json
import math
import os


def finished_runs(top):
    """Every `top/phi-*/rate-*` directory with a `summary.json` (a finished
    rate), phi directories in name order; or `top` itself when it is one
    finished `jam run` directory."""
    if os.path.exists(os.path.join(top, "summary.json")):
        yield top
        return
    for phi_dir in sorted(os.listdir(top)):
        p = os.path.join(top, phi_dir)
        if not (phi_dir.startswith("phi-") and os.path.isdir(p)):
            continue
        for rate_dir in sorted(os.listdir(p)):
            d = os.path.join(p, rate_dir)
            if os.path.exists(os.path.join(d, "summary.json")):
                yield d


def config(d):
    """The run's configuration (run.json's "config")."""
    return json.load(open(os.path.join(d, "run.json")))["config"]


def read_table(path):
    """The rows of a CSV table the docs scripts wrote (`--csv`), as dicts:
    numbers as floats, empty cells as None, other cells as strings."""
    def value(v):
        if v == "":
            return None
        try:
            return float(v)
        except ValueError:
            return v
    with open(path, newline="") as f:
        return [{k: value(v) for k, v in r.items()} for r in csv.DictReader(f)]


def jam_package():
    """The jam package, or an exit naming how to install it."""
    try:
        import jam
    except ImportError as e:
        raise SystemExit(f"this script needs the jam package ({e}): "
                         "pip install ./crates/jam-py (docs/python.md)")
    return jam


def box_length(cfg):
    """Box side L of the bidisperse packing (ceil(n/2) disks of diameter 1,
    the rest `ratio`) of `n` disks at packing fraction `phi`, as jam run
    builds it (jam.box_length; docs/model.md, "Particles and box")."""
    return jam_package().box_length(int(cfg["n"]), float(cfg["phi"]), float(cfg["ratio"]))


def power_law(x, y, dy=None, dx=None):
    """The exponent `a` of `y = c x^a` over the points with x, y > 0, as
    (a, standard error, chi^2/dof (None without errors), points);
    (None, None, None, points) with fewer than two points.

    Three points or more: jam.power_law (jam_fit::fit_power, weighted least
    squares of ln y on ln x). Without errors the points weigh equally and
    the error is scaled by chi^2/dof (jam-fit's rule). With errors (`dy` of
    y, `dx` of x, either may be None) the weights are the effective
    variances sigma(ln y)^2 = (dy/y)^2 + a^2 (dx/x)^2, refitted until `a`
    settles, and the error is multiplied by sqrt(chi^2/dof) where that
    exceeds 1 (a scatter about the line larger than the errors, e.g. the
    curvature of a crossover).

    Two points (a local slope): the line through them, with the same
    effective variances giving the error (first-order propagation of the
    four errors; no error without errors, chi^2/dof None). jam-fit's power
    fit needs three points (its error without weights comes from chi^2/dof)
    and jam has no two-point slope to call, so this one is here."""
    n = len(x)
    dy = dy if dy is not None else [None] * n
    dx = dx if dx is not None else [None] * n
    pts = [(xi, dxi or 0.0, yi, dyi or 0.0) for xi, dxi, yi, dyi in zip(x, dx, y, dy)
           if xi is not None and yi is not None and xi > 0 and yi > 0]
    if len(pts) < 2:
        return None, None, None, len(pts)
    weighted = any(dxi > 0 or dyi > 0 for _, dxi, _, dyi in pts)

    def log_sigma(a):
        return [math.hypot(dyi / yi, a * dxi / xi) for xi, dxi, yi, dyi in pts]

    if len(pts) == 2:
        (x0, _, y0, _), (x1, _, y1, _) = pts
        a = math.log(y1 / y0) / math.log(x1 / x0)
        err = (math.hypot(*log_sigma(a)) / abs(math.log(x1 / x0))) if weighted else None
        return a, err, None, 2
    jam = jam_package()
    xs, ys = [p[0] for p in pts], [p[2] for p in pts]
    r = jam.power_law(xs, ys)
    if not weighted or not all(s > 0 for s in log_sigma(r["params"]["a"])):
        return r["params"]["a"], r["stderr"]["a"], None, len(pts)
    a = r["params"]["a"]
    for _ in range(100):
        r = jam.power_law(xs, ys, [y * s for y, s in zip(ys, log_sigma(a))])
        settled = abs(r["params"]["a"] - a) <= 1e-12 * max(1.0, abs(a))
        a = r["params"]["a"]
        if settled:
            break
    chi2 = r["chi2_per_dof"]
    return a, r["stderr"]["a"] * math.sqrt(max(1.0, chi2)), chi2, len(pts)


def pyplot():
    """matplotlib's pyplot (the Agg backend, SVGs with text as text and no
    date, so that a figure is small and the same bytes on every run), or
    an exit naming how to install it."""
    try:
        import matplotlib
    except ImportError as e:
        raise SystemExit(f"this script needs matplotlib for its figures ({e}): "
                         "pip install matplotlib (docs/python.md)")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    plt.rcParams["svg.fonttype"] = "none"
    plt.rcParams["svg.hashsalt"] = "jam"
    plt.rcParams["font.size"] = 9
    return plt


def scatter_plot(path, title, xlabel, ylabel, series, logx, logy=True):
    """A scatter plot as an SVG, one series per (label, [(x, y)]) in
    `series`; points that a log axis cannot show (<= 0) or without a value
    are left out."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.0))
    for label, pts in series:
        ok = [(x, y) for x, y in pts if x is not None and y is not None
              and (x > 0 or not logx) and (y > 0 or not logy)]
        ax.plot([p[0] for p in ok], [p[1] for p in ok], "o", markersize=4, label=label)
    from matplotlib.ticker import FormatStrFormatter, LogLocator, NullFormatter
    for axis, log in ((ax.xaxis, logx), (ax.yaxis, logy)):
        if not log:
            continue
        (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
        lo, hi = (ax.get_xlim() if axis is ax.xaxis else ax.get_ylim())
        # Labels at 1, 2, 5 x 10^k on an axis of under two decades, at the
        # decades otherwise; plain numbers, no labels on the minor ticks.
        subs = (1.0, 2.0, 5.0) if hi / lo < 100 else (1.0,)
        axis.set_major_locator(LogLocator(base=10, subs=subs))
        axis.set_major_formatter(FormatStrFormatter("%g"))
        axis.set_minor_formatter(NullFormatter())
    ax.set_title(title)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.legend(loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    fig.savefig(path, format="svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
