#!/bin/bash
# Same-run comparison: LAMMPS before, jam Euler, jam Heun, LAMMPS after.
J=${JAM:-target/release/jam}
for n in 16384 65536 262144; do
  for t in 1 2; do
    L1=$(../shared/peers/lammps/measure --n $n --threads $t --steps 2000 2>/dev/null)
    JE=$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 2000 --integrator euler)
    JH=$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 1000 --integrator heun)
    L2=$(../shared/peers/lammps/measure --n $n --threads $t --steps 2000 2>/dev/null)
    echo "{\"n\":$n,\"threads\":$t,\"lammps_before\":$L1,\"jam_euler\":$JE,\"jam_heun\":$JH,\"lammps_after\":$L2}"
  done
done
