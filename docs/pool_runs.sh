#!/bin/bash
# The complete jackknife blocks of runs of one state point, pooled into one
# measurement under docs/data/chain-65536/NAME (docs/cluster.md, "Blocks
# files"; docs/reproduction.md, "The paper's protocol: first points"):
#
#     cargo build --release --example refit_run
#     cd RUNS && bash REPO/docs/pool_runs.sh NAME INPUT...
#
# An INPUT is a run directory (finished or still going: its complete blocks)
# or a blocks file written before (docs/data/chain-65536/*/blocks.json), so
# that runs of later sessions pool with those whose checkpoints are gone.
# Writes corr.csv, windows.csv, blocks.json (the blocks used, with their
# state point and sources), fit-current.json (the fit by the current
# protocol, errors from the jackknife over every block), run.json (the first
# run directory's, for N and the rate) and, with several inputs,
# run-DIR.json and (for a finished run) summary-DIR.json for every run
# directory. REFIT overrides the refit_run binary.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
REFIT=${REFIT:-$REPO/target/release/examples/refit_run}
if [ $# -lt 2 ]; then echo "usage: pool_runs.sh NAME INPUT..." >&2; exit 2; fi
name=$1; shift
out=$REPO/docs/data/chain-65536/$name
mkdir -p "$out"
"$REFIT" "$@" --full-blocks --corr "$out/corr.csv" --windows "$out/windows.csv" \
    --save-blocks "$out/blocks.json" > "$out/fit-current.json"
first=""
for input in "$@"; do
    if [ -d "$input" ]; then
        if [ $# -gt 1 ]; then
            cp "$input/run.json" "$out/run-$(basename "$input").json"
            # A finished run's statics (an unfinished one has no summary yet).
            if [ -f "$input/summary.json" ]; then
                cp "$input/summary.json" "$out/summary-$(basename "$input").json"
            fi
        fi
        [ -n "$first" ] || first=$input
    fi
done
if [ -n "$first" ]; then cp "$first/run.json" "$out/run.json"; fi
[ -f "$out/run.json" ] || { echo "pool_runs.sh: $out has no run.json: give a run directory" >&2; exit 1; }
