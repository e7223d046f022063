#!/usr/bin/env python3
"""Where jam's lead over LAMMPS comes from (docs/performance.md, "Where the
lead comes from"): split each code's step into its neighbour-list builds and
the rest, both timed in the same run of measure-performance.sh:

- jam: every Euler run's `rebuild_seconds` (the time inside its builds) and
  `seconds`; medians over the runs of the build time per step and the rest
  per step;
- LAMMPS: the Neigh section of its own timing breakdown (the point's
  `lammps_breakdown` run, lammps-breakdown.sh) as a share of its loop time,
  applied to the median step time of the alternated runs.

    python3 docs/performance_split.py < docs/performance-run12.jsonl"""
import json, statistics, sys

print("| N | threads | LAMMPS builds / 1000 steps | LAMMPS Neigh share | jam builds / 1000 steps | "
      "jam build share | jam ms per build | ratio of the non-build work per step | "
      "ratio if LAMMPS built as rarely as jam | ratio of the median step times | factor from the build rate |")
print("|---|---|---|---|---|---|---|---|---|---|---|")
for line in sys.stdin:
    d = json.loads(line)
    n, b = d["n"], d["lammps_breakdown"]
    share_l = b["section_seconds"]["Neigh"] / b["seconds"]
    r_l = b["neighbour_builds_total"] / b["steps"]
    t_l = n / statistics.median(x["particle_steps_per_s"] for x in d["lammps"])
    runs = d["jam_euler"]
    t_j_build = statistics.median(x["rebuild_seconds"] / x["steps"] for x in runs)
    t_j_rest = statistics.median((x["seconds"] - x["rebuild_seconds"]) / x["steps"] for x in runs)
    t_j = n / statistics.median(x["particle_steps_per_s"] for x in runs)
    builds_j = sum(x["neighbour_rebuilds"] for x in runs)
    r_j = builds_j / sum(x["steps"] for x in runs)
    per_build = sum(x["rebuild_seconds"] for x in runs) / builds_j
    t_l_build = share_l * t_l
    t_l_rest = t_l - t_l_build
    # LAMMPS with jam's build rate, each of its builds costing what it does now.
    rare = (t_l_rest + r_j / r_l * t_l_build) / t_j
    print(f"| {n} | {d['threads']} | {1000 * r_l:.0f} | {100 * share_l:.1f} % | {1000 * r_j:.1f} | "
          f"{100 * t_j_build / (t_j_build + t_j_rest):.1f} % | {1000 * per_build:.1f} | "
          f"{t_l_rest / t_j_rest:.2f} | {rare:.2f} | {t_l / t_j:.2f} | {t_l / t_j / rare:.2f} |")
