#!/bin/bash
# Same-run comparison, jam against LAMMPS (../shared/peers/lammps/measure):
# for each N and thread count, LAMMPS and jam Euler alternate REPEATS times
# (LAMMPS first and last), then jam Heun once; one JSON line per point with
# every figure, so the ratio can be taken against the neighbouring LAMMPS runs.
# States: jam bench --n N --steps 10 --warm-up 0 --save /tmp/sN.xyz (once per N).
# Both codes warm up 2000 untimed steps (jam bench's default, LAMMPS's --warm).
# Per point also one LAMMPS run with its timing breakdown (lammps-breakdown.sh):
# with jam's rebuild_seconds it splits both codes' steps into builds and the
# rest in the same run (performance_split.py).
# LAMMPS comes from $LAMMPS_VENV (the peer script's; default ~/.cache/jam-peers/lammps-venv).
J=${JAM:-target/release/jam}
here=$(dirname "$0")
# The ratio depends on the CPU (performance.md, run 12 against runs 10-11): record it.
cpu=$(lscpu | sed -n 's/^Model name: *//p' | head -1)
REPEATS=${REPEATS:-3}
for n in ${NS:-16384 65536 262144}; do
  for t in ${THREADS:-1 2}; do
    L="[$(../shared/peers/lammps/measure --n $n --threads $t --steps 2000 2>/dev/null)"
    E="["
    for r in $(seq $REPEATS); do
      E="$E$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 2000 --integrator euler),"
      L="$L,$(../shared/peers/lammps/measure --n $n --threads $t --steps 2000 2>/dev/null)"
    done
    H=$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 1000 --integrator heun)
    B=$(bash $here/lammps-breakdown.sh $n $t 2000)
    echo "{\"n\":$n,\"threads\":$t,\"lammps\":$L],\"jam_euler\":${E%,}],\"jam_heun\":$H,\"lammps_breakdown\":$B,\"cpu\":\"$cpu\"}"
  done
done
