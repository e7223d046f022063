"""Shared by the docs/*.py scripts: the finished runs of a `jam sweep`
directory and the box side of a run. Standard library only."""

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


def box_length(cfg):
    """Box side L of a bidisperse packing (equal numbers, diameters 1 and
    `ratio`) of `n` disks at packing fraction `phi` (SPEC section 1)."""
    return math.sqrt(cfg["n"] / 2 * math.pi / 4 * (1 + cfg["ratio"] ** 2) / cfg["phi"])
