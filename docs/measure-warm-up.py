#!/usr/bin/env python3
"""Summarise docs/measure-warm-up.sh (stdin) as markdown: per N and thread
count, each warm-up's runs (particle-steps/s, best first), median, and the
rebuilds per 1000 timed steps.

    python3 docs/measure-warm-up.py < docs/data/performance-warm-up.jsonl"""
import json, statistics, sys

print("| N | threads | warm-up | runs (particle-steps/s, best first) | median | rebuilds per 1000 steps |")
print("|---|---|---|---|---|---|")
for line in sys.stdin:
    d = json.loads(line)
    for key in ("warm_up_200", "warm_up_2000"):
        runs = d[key]
        speeds = sorted((x["particle_steps_per_s"] for x in runs), reverse=True)
        rebuilds = statistics.median(x["rebuilds_per_1000_steps"] for x in runs)
        print(f"| {d['n']} | {d['threads']} | {runs[0]['warm_up_steps']} | "
              f"{' / '.join(f'{x:.3g}' for x in speeds)} | **{statistics.median(speeds):.3g}** | {rebuilds:.1f} |")
