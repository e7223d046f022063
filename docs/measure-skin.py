#!/usr/bin/env python3
"""Summarise docs/measure-skin.sh (stdin) as markdown: per code and skin,
the runs' particle-steps/s (best first), their median, and the neighbour
builds per 1000 timed steps.

    python3 docs/measure-skin.py < docs/performance-run12-skin.jsonl"""
import json, statistics, sys
from collections import defaultdict

runs = defaultdict(list)
for line in sys.stdin:
    d = json.loads(line)
    runs[(d["code"], d["skin"])].append(d["run"])
print("| code | skin | runs (particle-steps/s, best first) | median | builds per 1000 steps |")
print("|---|---|---|---|---|")
for (code, skin), rs in sorted(runs.items()):
    speeds = sorted((r["particle_steps_per_s"] for r in rs), reverse=True)
    builds = statistics.median(1000 * r.get("neighbour_builds_total", r.get("neighbour_rebuilds", 0)) / r["steps"] for r in rs)
    print(f"| {code} | {skin} | {' / '.join(f'{x:.3g}' for x in speeds)} | **{statistics.median(speeds):.3g}** | {builds:.1f} |")
