#!/usr/bin/env python3
"""Copy from a finished `jam run` directory the small files that
docs/integrator_bias.py and refits need, into DEST (for docs/data/):

    python3 docs/extract_blocks.py RUN_DIR DEST

run.json, summary.json, corr.csv, windows.csv, and blocks.json: per
jackknife block of the checkpoint, the window sums (sum_rot, sum_div,
windows) and the line sums s_yy, pairs (for x_min of g_y), without the
configuration (the checkpoint itself is megabytes).
"""
import json
import os
import shutil
import sys

src, dest = sys.argv[1], sys.argv[2]
os.makedirs(dest, exist_ok=True)
for f in ["run.json", "summary.json", "corr.csv", "windows.csv"]:
    shutil.copy(os.path.join(src, f), os.path.join(dest, f))
ck = json.load(open(os.path.join(src, "checkpoint.json")))
def rounded(v):
    """Ten significant digits: the jackknife takes differences of sums of
    10 blocks, so this keeps ~9 digits of every leave-one-out estimate."""
    if isinstance(v, float):
        return float(f"{v:.10g}")
    if isinstance(v, list):
        return [rounded(x) for x in v]
    if isinstance(v, dict):
        return {k: rounded(x) for k, x in v.items()}
    return v


def half(b):
    """The line sums for separations x = k h <= L/2 only (k <= n/2)."""
    n = b["grid"][0]
    return {"frames": b["frames"], "grid": b["grid"],
            "s_yy": b["s_yy"][: n // 2 + 1], "pairs": b["pairs"][: n // 2 + 1]}


blocks = {
    "windows": [{k: b[k] for k in ["frames", "sum_rot", "sum_div", "windows", "params"]}
                for b in ck["window_blocks"]],
    "line": [half(b) for b in ck["line_blocks"]],
}
json.dump(rounded(blocks), open(os.path.join(dest, "blocks.json"), "w"), separators=(",", ":"))
