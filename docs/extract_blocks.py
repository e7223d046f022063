#!/usr/bin/env python3
"""Copy from a finished `jam run` directory the small files that
docs/integrator_bias.py and refits need, into DEST (for docs/data/):

    python3 docs/extract_blocks.py RUN_DIR DEST

run.json, summary.json, corr.csv, windows.csv, and blocks.json: the
jackknife blocks of the checkpoint (`line_blocks`, `window_blocks`: the
sums of jam-corr's accumulators, which jam.jackknife_tables turns into the
pooled and leave-one-block-out tables), without the configuration (the
checkpoint itself is megabytes).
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


# The jackknife blocks of the checkpoint as they are (jam-corr's
# accumulators, read back by jam.jackknife_tables), without the
# configuration.
blocks = {"line_blocks": ck["line_blocks"], "window_blocks": ck["window_blocks"]}
json.dump(rounded(blocks), open(os.path.join(dest, "blocks.json"), "w"), separators=(",", ":"))
