#!/bin/bash
# The complete jackknife blocks of runs of one state point, pooled into one
# measurement under docs/data/chain-65536/NAME (docs/cluster.md, "Blocks
# files"; docs/reproduction.md, "The paper's protocol: first points"):
#
#     cargo build --release --example refit_run
#     cd RUNS && bash REPO/docs/pool_runs.sh NAME INPUT...
#
# An INPUT is a run directory (finished or still going: its complete blocks)
# or a blocks file written before (a committed blocks-NN-RUN.json, or a
# blocks.json), so that runs of later sessions pool with those whose
# checkpoints are gone. Each INPUT's blocks go to their own file,
# blocks-NN-RUN.json (NN its place among the INPUTs, RUN its name): adding a
# run to a pool adds a file, and the files of the runs given before come out
# byte for byte as they were. The pool is those files in name order
# (jam_run::blocks::BlockSet::load of the directory); from them the script
# writes corr.csv, windows.csv, fit-current.json (the fit by the current
# protocol, errors from the jackknife over every block), run.json (the first
# run directory's, for N and the rate; kept when the first INPUT is a file)
# and, with several inputs, run-DIR.json and (for a finished run)
# summary-DIR.json for every run directory. REFIT overrides the refit_run
# binary.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
REFIT=${REFIT:-$REPO/target/release/examples/refit_run}
if [ $# -lt 2 ]; then echo "usage: pool_runs.sh NAME INPUT..." >&2; exit 2; fi
name=$1; shift
out=$REPO/docs/data/chain-65536/$name
mkdir -p "$out"
# The blocks files are made apart first: an INPUT may be one of the files
# this replaces.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
i=0
for input in "$@"; do
    i=$((i + 1))
    if [ -d "$input" ]; then
        run=$(basename "$input")
    elif [ "$(basename "$input")" = blocks.json ]; then
        run=$(basename "$(dirname "$input")")
    else
        run=$(basename "$input" .json)
        run=${run#blocks-[0-9][0-9]-}
    fi
    "$REFIT" "$input" --full-blocks --save-blocks "$tmp/$(printf 'blocks-%02d-%s.json' "$i" "$run")" \
        > /dev/null 2> "$tmp/log" || { cat "$tmp/log" >&2; exit 1; }
done
# The pool and its tables, made apart too: runs that do not pool (another
# state point, unequal blocks) leave the committed pool as it was.
"$REFIT" "$tmp" --corr "$tmp/corr.csv" --windows "$tmp/windows.csv" > "$tmp/fit-current.json" \
    2> "$tmp/log" || { cat "$tmp/log" >&2; exit 1; }
rm -f "$out"/blocks.json "$out"/blocks-[0-9][0-9]-*.json
mv "$tmp"/blocks-*.json "$tmp/corr.csv" "$tmp/windows.csv" "$tmp/fit-current.json" "$out"/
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
# run.json is the first run directory's; but a pool grown from its own
# committed blocks files (the first INPUT a file) keeps the run.json it has,
# its first run's, rather than take that of the first new run.
if [ -n "$first" ] && { [ -d "$1" ] || [ ! -f "$out/run.json" ]; }; then
    cp "$first/run.json" "$out/run.json"
fi
[ -f "$out/run.json" ] || { echo "pool_runs.sh: $out has no run.json: give a run directory" >&2; exit 1; }
