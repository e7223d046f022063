#!/usr/bin/env python3
"""Table of docs/analysis.md, "Correlation frames: how often", from the CSV
written by `cargo run --release --example corr_decorrelation` (the command is
in analysis.md). Reads docs/data/decorrelation-4096.csv, prints markdown.

For each rate and series: the strain per independent frame 2 tau_int d_gamma
at the finest interval (the decorrelation strain), and the independent frames
per strain at the intervals 0.01, 0.02 and 0.1 (from the thinned series; an
entry is left out when the thinned series has fewer than 100 frames, where
Sokal's estimate is not to be trusted).
"""
import csv
import sys
from collections import defaultdict

path = sys.argv[1] if len(sys.argv) > 1 else "docs/data/decorrelation-4096.csv"
rows = list(csv.DictReader(open(path)))
by = defaultdict(list)
for r in rows:
    by[(r["rate"], r["series"])].append(r)

def at(rs, interval):
    """Independent frames per strain, 1 / (interval max(1, 2 tau)): a tau below
    1/2 at a coarse interval is the estimate's noise, not anti-correlation."""
    for r in rs:
        if abs(float(r["interval"]) - interval) < 1e-9 * interval and int(r["frames"]) >= 100:
            return f'{1 / (interval * max(1.0, 2 * float(r["tau_int_frames"]))):.1f}'
    return "–"

print("| rate | series | finest interval | strain per independent frame | independent frames per strain at 0.01 / 0.02 / 0.1 |")
print("|---|---|---|---|---|")
for (rate, series), rs in by.items():
    fine = min(rs, key=lambda r: float(r["interval"]))
    tau, err = float(fine["tau_int_frames"]), float(fine["tau_int_error"])
    d = float(fine["interval"])
    print(f'| {rate} | {series} | {d:g} ({fine["frames"]} frames) | '
          f'{2 * tau * d:.3f} ± {2 * err * d:.3f} | {at(rs, 0.01)} / {at(rs, 0.02)} / {at(rs, 0.1)} |')
