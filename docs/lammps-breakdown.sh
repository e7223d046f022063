#!/bin/bash
# LAMMPS's own timing breakdown of its timed run, one JSON line: the peer's
# input (../shared/peers/lammps/in.shear), run as its `measure` script runs it
# (MPI ranks, 2000 untimed steps, then the timed ones), but with the log kept
# so the "Section | min time | avg time ..." table of the timed run (the last
# one in the log) can be read: seconds in Pair, Neigh, Comm, Output, Modify,
# Other, the neighbour builds and the loop time. measure-performance.sh runs it
# once per point beside the alternated runs, so the split of LAMMPS's step into
# builds and the rest is measured in the same run as jam's.
#
#   lammps-breakdown.sh N THREADS STEPS
# LAMMPS comes from $LAMMPS_VENV (the peer script's variable and default).
set -euo pipefail
n=$1 threads=$2 steps=$3
peer=$(cd "$(dirname "$0")/../../shared/peers/lammps" && pwd)
venv=${LAMMPS_VENV:-$HOME/.cache/jam-peers/lammps-venv}
export LD_LIBRARY_PATH="$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
log=$(mktemp); trap 'rm -f "$log"' EXIT
OMP_NUM_THREADS=1 "$venv/bin/mpiexec" -n "$threads" "$venv/bin/lmp" -in "$peer/in.shear" -log none \
  -var N "$n" -var rate 1e-4 -var steps "$steps" -var warm 2000 -var skin 0.4 >"$log" 2>&1 \
  || { tail -20 "$log" >&2; exit 1; }
python3 - "$n" "$threads" "$steps" "$log" <<'PY'
import json, re, sys
n, threads, steps, path = sys.argv[1:]
log = open(path).read()
timed = log[log.rindex("Loop time"):]  # the timed run: the log's last section table
sections = {m[0]: float(m[1]) for m in re.findall(r"^(\w+)\s*\|[^|]*\|\s*([\d.eE+-]+)\s*\|", timed, re.M)
            if m[0] in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")}
print(json.dumps({"peer": "lammps", "n": int(n), "threads": int(threads), "steps": int(steps),
                  "seconds": float(re.search(r"^Loop time of ([\d.eE+-]+)", timed, re.M)[1]),
                  "neighbour_builds_total": int(re.search(r"^Neighbor list builds = (\d+)", timed, re.M)[1]),
                  "section_seconds": sections}))
PY
