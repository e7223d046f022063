#!/usr/bin/env python3
"""The cost of a campaign file, from `jam bench` figures (docs/cluster.md for
the format; docs/reproduction.md, "The long runs: a campaign", quotes it):

    python3 docs/campaign_budget.py < docs/campaigns/ell-65536.toml

Per rate of each chain: the strain and transient of one replica, the
strain sampled over all replicas, the Heun steps of one replica
(strain / (rate dt)), its hours at the campaign's thread count, and the
core-hours of all replicas (hours x threads x replicas). The speed is the
median `particle_steps_per_s` of `jam bench --integrator heun` at the
campaign's N and threads in run 12 (docs/performance-run12.jsonl; AMD EPYC
Zen 3, docs/performance.md), divided by N. Window frames (about 85 Heun
steps each, analysis.md) and line-correlation frames (about 3) are added
at the campaign's intervals. The standard library only (Python >= 3.11).
"""
import json
import os
import statistics
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
WINDOW_STEPS, LINE_STEPS = 85.0, 3.0


def steps_per_s(n, threads):
    speeds = []
    for line in open(os.path.join(HERE, "performance-run12.jsonl")):
        d = json.loads(line)
        if d["n"] == n and d["threads"] == threads:
            runs = d["jam_heun"]
            speeds += [r["particle_steps_per_s"] for r in (runs if isinstance(runs, list) else [runs])]
    if not speeds:
        sys.exit(f"no run-12 Heun figure at N = {n} on {threads} threads")
    return statistics.median(speeds) / n


def rate_name(rate):
    """1e-4 for 0.0001, 2.5e-5 for 0.000025: the names of the run directories."""
    m, e = f"{rate:e}".split("e")
    return f"{float(m):g}e{int(e)}"


def main():
    c = tomllib.loads(sys.stdin.read())
    run, replicas = c["run"], c.get("replicas", 1)
    n, threads, dt = run["n"], run.get("threads", 1), run.get("dt", 0.2)
    speed = steps_per_s(n, threads)
    print(f"N = {n}, {replicas} replicas, {threads} thread{'s' if threads > 1 else ''} per task: "
          f"{speed:.0f} Heun steps/s (run 12)")
    print()
    print("| rate | strain (transient) per replica | sampled, all replicas "
          "| steps per replica | hours per replica | core-hours, all replicas |")
    print("|---|---|---|---|---|---|")
    total_h = 0.0
    for chain in c["chains"]:
        for r in sorted(chain["rates"], key=lambda r: -abs(r["rate"])):
            steps = r["strain"] / (abs(r["rate"]) * dt)
            # RunConfig's defaults where the file leaves an interval out.
            frames = (r["strain"] / run.get("window_every", 0.1) * WINDOW_STEPS
                      + r["strain"] / run.get("corr_every", 0.01) * LINE_STEPS)
            hours = (steps + frames) / speed / 3600
            total_h += hours
            sampled = replicas * (r["strain"] - r["transient"])
            print(f"| {rate_name(r['rate'])} | {r['strain']:g} ({r['transient']:g}) | {sampled:g} "
                  f"| {steps:.3g} | {hours:.2f} | {hours * threads * replicas:.1f} |")
    print(f"| all | | | | {total_h:.1f} | {total_h * threads * replicas:.0f} |")


if __name__ == "__main__":
    main()
