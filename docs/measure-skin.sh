#!/bin/bash
# Skin scans of both codes (docs/performance.md, "Skin"): at N (default 65536),
# one thread, LAMMPS (the peer's measure --skin) at skins 0.4 0.8 1.2 and jam
# Euler at 0.2 0.3 0.4, the skins alternated REPEATS times; one JSON line per
# run, tagged with its code. Summarise with docs/measure-skin.py.
# State as in measure-performance.sh: /tmp/sN.xyz. LAMMPS from $LAMMPS_VENV.
J=${JAM:-target/release/jam}
REPEATS=${REPEATS:-3}
n=${N:-65536}
for r in $(seq $REPEATS); do
  for s in ${LAMMPS_SKINS:-0.4 0.8 1.2}; do
    echo "{\"code\":\"lammps\",\"skin\":$s,\"run\":$(../shared/peers/lammps/measure --n $n --threads 1 --steps 2000 --skin $s 2>/dev/null)}"
  done
  for s in ${JAM_SKINS:-0.2 0.3 0.4}; do
    echo "{\"code\":\"jam\",\"skin\":$s,\"run\":$($J bench --n $n --from /tmp/s$n.xyz --threads 1 --steps 2000 --integrator euler --skin $s)}"
  done
done
