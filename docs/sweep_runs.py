"""Shared by the docs/*.py scripts: the finished runs of a `jam sweep`
directory, the box side of a run and a small SVG scatter plot. Standard
library, and the jam package for the box side (`pip install ./crates/jam-py`,
docs/python.md), so that its formula lives once, in jam-core."""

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


COLOURS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#17becf", "#8c564b"]


def svg_plot(path, title, xlabel, ylabel, series, logx, logy=True):
    """A scatter plot, one series per (label, [(x, y)]) in `series`."""
    w, h, ml, mr, mt, mb = 560, 400, 70, 150, 30, 50
    pts = [p for _, s in series for p in s if (p[0] > 0 or not logx) and p[1] > 0]
    tx = (lambda v: math.log10(v)) if logx else (lambda v: v)
    ty = (lambda v: math.log10(v)) if logy else (lambda v: v)
    xs, ys = [tx(p[0]) for p in pts], [ty(p[1]) for p in pts]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    padx, pady = 0.05 * (x1 - x0 or 1), 0.05 * (y1 - y0 or 1)
    x0, x1, y0, y1 = x0 - padx, x1 + padx, y0 - pady, y1 + pady
    px = lambda v: ml + (tx(v) - x0) / (x1 - x0) * (w - ml - mr)
    py = lambda v: h - mb - (ty(v) - y0) / (y1 - y0) * (h - mt - mb)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{w}" height="{h}" fill="white"/>',
           f'<text x="{ml}" y="18" font-size="14">{title}</text>',
           f'<rect x="{ml}" y="{mt}" width="{w - ml - mr}" height="{h - mt - mb}" '
           'fill="none" stroke="black"/>']

    def ticks(lo, hi, log):
        if log:
            return [10.0**k for k in range(math.floor(lo), math.ceil(hi) + 1)
                    if lo <= k <= hi] or [10.0 ** round((lo + hi) / 2)]
        raw = (hi - lo) / 6 or 1
        base = 10 ** math.floor(math.log10(raw))
        step = next(m * base for m in (1, 2, 5, 10) if m * base >= raw)
        k = math.ceil(lo / step)
        return [round((k + i) * step, 10) for i in range(int((hi - lo) / step) + 2)
                if lo <= (k + i) * step <= hi]

    for v in ticks(x0, x1, logx):
        out.append(f'<line x1="{px(v):.1f}" y1="{h - mb}" x2="{px(v):.1f}" y2="{h - mb + 5}" stroke="black"/>'
                   f'<text x="{px(v):.1f}" y="{h - mb + 18}" text-anchor="middle">{v:g}</text>')
    for v in ticks(y0, y1, logy):
        out.append(f'<line x1="{ml - 5}" y1="{py(v):.1f}" x2="{ml}" y2="{py(v):.1f}" stroke="black"/>'
                   f'<text x="{ml - 8}" y="{py(v) + 4:.1f}" text-anchor="end">{v:g}</text>')
    out.append(f'<text x="{(ml + w - mr) / 2}" y="{h - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text transform="translate(16,{(mt + h - mb) / 2}) rotate(-90)" '
               f'text-anchor="middle">{ylabel}</text>')
    for k, (label, s) in enumerate(series):
        col = COLOURS[k % len(COLOURS)]
        for x, y in s:
            if (x > 0 or not logx) and y > 0:
                out.append(f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="4" fill="{col}"/>')
        ly = mt + 16 + 18 * k
        out.append(f'<circle cx="{w - mr + 14}" cy="{ly - 4}" r="4" fill="{col}"/>'
                   f'<text x="{w - mr + 24}" y="{ly}">{label}</text>')
    out.append("</svg>")
    with open(path, "w") as f:
        f.write("\n".join(out) + "\n")
