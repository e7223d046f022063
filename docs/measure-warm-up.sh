#!/bin/bash
# What a short warm-up does to `jam bench` (docs/performance.md, Traps, "Warm
# both codes alike"): the same binary and state, warm-ups of 200 and 2000
# untimed steps alternated REPEATS times; one JSON line per N and thread count
# with every run. Summarise with docs/measure-warm-up.py.
# States as in measure-performance.sh: /tmp/sN.xyz.
J=${JAM:-target/release/jam}
REPEATS=${REPEATS:-5}
for n in ${NS:-16384}; do
  for t in ${THREADS:-1 2}; do
    S="[" ; T="["
    for r in $(seq $REPEATS); do
      S="$S$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 2000 --integrator euler --warm-up 200),"
      T="$T$($J bench --n $n --from /tmp/s$n.xyz --threads $t --steps 2000 --integrator euler --warm-up 2000),"
    done
    echo "{\"n\":$n,\"threads\":$t,\"warm_up_200\":${S%,}],\"warm_up_2000\":${T%,}]}"
  done
done
