#!/usr/bin/env python3
"""Summarise the JSON lines of measure-performance.sh (stdin) as markdown:
jam Euler's ratio to the mean of the two LAMMPS runs around it (median over
the repeats, and the range); the ratio of each code's best run (interference
from outside the VM only ever slows a run down, so a code's best run is the
closest to its speed on a quiet machine); Heun per force evaluation against
LAMMPS's mean; then each code's two-thread speed-up, best run over best run."""
import json, statistics, sys

print("| N | threads | LAMMPS Euler (runs) | jam Euler (runs) | ratio, median (range) | ratio, best / best | jam Heun | Heun per evaluation / LAMMPS | peak RSS B/particle (Euler / Heun) | rebuilds per 1000 steps (jam / LAMMPS) |")
print("|---|---|---|---|---|---|---|---|---|---|")
best = {}
for line in sys.stdin:
    d = json.loads(line)
    lam = [x["particle_steps_per_s"] for x in d["lammps"]]
    eul = [x["particle_steps_per_s"] for x in d["jam_euler"]]
    ratios = [e / ((lam[k] + lam[k + 1]) / 2) for k, e in enumerate(eul)]
    h = d["jam_heun"]
    lmean = statistics.mean(lam)
    # LAMMPS prints the builds of each run command: these are the timed steps.
    lreb = 1000 * d["lammps"][0]["neighbour_builds_total"] / d["lammps"][0]["steps"]
    best[(d["n"], d["threads"])] = (max(eul), max(lam))
    print(f"| {d['n']} | {d['threads']} | {' / '.join(f'{x:.3g}' for x in lam)} | "
          f"{' / '.join(f'{x:.3g}' for x in eul)} | **{statistics.median(ratios):.2f}** "
          f"({min(ratios):.2f}–{max(ratios):.2f}) | **{max(eul) / max(lam):.2f}** | "
          f"{h['particle_steps_per_s']:.3g} | "
          f"{2 * h['particle_steps_per_s'] / lmean:.2f} | "
          f"{d['jam_euler'][0]['peak_rss_bytes_per_particle']:.0f} / {h['peak_rss_bytes_per_particle']:.0f} | "
          f"{d['jam_euler'][0]['rebuilds_per_1000_steps']:.1f} / {lreb:.0f} |")
pairs = [(n, best[(n, 1)], best[(n, 2)]) for (n, t) in sorted(best) if t == 1 and (n, 2) in best]
if pairs:
    print()
    print("| N | jam speed-up, 2 threads (best / best) | LAMMPS speed-up, 2 ranks (best / best) |")
    print("|---|---|---|")
    for n, one, two in pairs:
        print(f"| {n} | **{two[0] / one[0]:.2f}** | {two[1] / one[1]:.2f} |")
