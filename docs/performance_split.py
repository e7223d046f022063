#!/usr/bin/env python3
"""Where jam's lead over LAMMPS comes from (docs/performance.md, "Where the
lead comes from"): split each code's step into its neighbour-list builds and
the rest, from LAMMPS's own timing breakdown (docs/data/lammps-breakdown/,
the timed run: the last breakdown of each log) and jam's build cost (the
rebuild-alone harness: 42 ms at N = 262144 on one thread, scaled by N),
with run 11's one-thread medians for the step times.

    python3 docs/performance_split.py"""
import json, os, re, statistics

HERE = os.path.dirname(os.path.abspath(__file__))
JAM_BUILD_S_262144 = 0.042  # one build, one thread (performance.md, 2026-12-14)

runs = [json.loads(l) for l in open(os.path.join(HERE, "performance-run11.jsonl"))]
print("| N | LAMMPS builds / 1000 steps | LAMMPS Neigh share | jam builds / 1000 steps | "
      "ratio of the non-build work per step | ratio if LAMMPS built as rarely as jam | "
      "ratio of the median step times | factor from the build rate |")
print("|---|---|---|---|---|---|---|---|")
for d in runs:
    if d["threads"] != 1:
        continue
    n = d["n"]
    log = open(os.path.join(HERE, "data", "lammps-breakdown", f"lammps-{n}.log")).read()
    share = float(re.findall(r"^Neigh\s*\|.*\|\s*([\d.]+)\s*$", log, re.M)[-1]) / 100
    builds_l = int(re.findall(r"^Neighbor list builds = (\d+)", log, re.M)[-1])
    steps_l = d["lammps"][0]["steps"]
    t_l = n / statistics.median(x["particle_steps_per_s"] for x in d["lammps"])
    t_j = n / statistics.median(x["particle_steps_per_s"] for x in d["jam_euler"])
    r_l = builds_l / steps_l
    r_j = d["jam_euler"][0]["rebuilds_per_1000_steps"] / 1000
    t_l_build = share * t_l
    t_j_build = r_j * JAM_BUILD_S_262144 * n / 262144
    t_l_rest, t_j_rest = t_l - t_l_build, t_j - t_j_build
    rare = (t_l_rest + r_j / r_l * t_l_build) / t_j
    print(f"| {n} | {1000 * r_l:.0f} | {100 * share:.1f} % | {1000 * r_j:.1f} | "
          f"{t_l_rest / t_j_rest:.2f} | {rare:.2f} | {t_l / t_j:.2f} | {t_l / t_j / rare:.2f} |")
