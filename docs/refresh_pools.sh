#!/bin/bash
# After docs/pool_runs.sh changed a pool: regenerate everything committed
# that is computed from the pools, so that every number stays the output of
# a script on the committed tables (docs/reproduction.md, "The paper's
# protocol: first points"):
#
#     cargo build --release --example refit_run --example shift_jackknife
#     bash docs/refresh_pools.sh NAME     # e.g. rate-5e-5-pooled
#
# 1. docs/data/start-rule-65536.csv: NAME's rows (docs/start_rule.py on the
#    pool directory) replace its old ones, or are added.
# 2. docs/reproduction.md: NAME's run-by-run growth (docs/pool_growth.py)
#    and the C_rot/C_div tables of every pool (docs/block_trend.py --refit)
#    and the significance of the start systematics (docs/shift_significance.py,
#    which also rewrites docs/data/start-significance.json for the status tables)
#    and ell against a fixed start (docs/start_profile.py, which also
#    rewrites docs/data/start-profile-65536.csv) and the tail's own decay
#    length (docs/tail_length.py) and the status tables at
#    the page's top (docs/status_tables.py, from the new JSON) replace the
#    tables with the same header (docs/replace_tables.py).
# 3. docs/reproduction.json (docs/reproduction_json.py), and its exponents
#    as a new row of docs/data/exponent-history.csv (docs/exponent_history.py,
#    whose table goes into the page with the others).
# The prose around the tables quotes their numbers and is not rewritten:
# read the diff. PY is a Python with the jam package (default: the venv of
# crates/jam-py/run_pytest.sh); REFIT the refit_run binary, SHIFT the
# shift_jackknife one.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
cd "$REPO"
REFIT=${REFIT:-target/release/examples/refit_run}
SHIFT=${SHIFT:-target/release/examples/shift_jackknife}
PY=${PY:-target/tmp/jam-py-venv/bin/python}
if [ $# -ne 1 ]; then echo "usage: refresh_pools.sh NAME" >&2; exit 2; fi
name=$1
pool=docs/data/chain-65536/$name
[ -d "$pool" ] || { echo "refresh_pools.sh: no pool $pool" >&2; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
csv=docs/data/start-rule-65536.csv
"$PY" docs/start_rule.py "$REFIT" "$pool" 2> /dev/null > "$tmp/rows.csv"
"$PY" - "$csv" "$tmp/rows.csv" "$name" <<'PY'
import sys
path, rows, name = sys.argv[1:]
old = open(path).read().splitlines()
new = open(rows).read().splitlines()
if new[0] != old[0]:
    raise SystemExit(f"{rows}: another header than {path}'s")
kept = [r for r in old[1:] if r.split(",")[0] != name]
open(path, "w").write("\n".join([old[0]] + kept + new[1:]) + "\n")
print(f"{path}: {len(old) - 1 - len(kept)} rows of {name} replaced by {len(new) - 1}")
PY
# Every pool, by docs/pool_growth.py's pool_dirs (the one test of what a pool is).
mapfile -t pools < <("$PY" -c 'import sys; sys.path.insert(0, "docs")
from pool_growth import pool_dirs
print("\n".join(pool_dirs("docs/data/chain-65536")))')
{
    "$PY" docs/pool_growth.py "$REFIT" "$pool"
    echo
    "$PY" docs/block_trend.py --refit "$REFIT" "${pools[@]}"
} 2> /dev/null > "$tmp/tables.md"
"$PY" docs/replace_tables.py docs/reproduction.md "$tmp/tables.md"
"$PY" docs/reproduction_json.py > "$tmp/reproduction.json"
mv "$tmp/reproduction.json" docs/reproduction.json
echo "docs/reproduction.json regenerated"
# The exponents' history gains the new state (named by the commit it was made on).
"$PY" docs/exponent_history.py --record "after $(git rev-parse --short HEAD)"
# The start systematics' significance (checked against fit-current.json and
# reproduction_json.py's systematics, so a stale table stops here).
"$PY" docs/shift_significance.py "$SHIFT" --json docs/data/start-significance.json > "$tmp/shift.md"
echo >> "$tmp/shift.md"
"$PY" docs/start_profile.py "$SHIFT" docs/data/start-profile-65536.csv >> "$tmp/shift.md"
echo >> "$tmp/shift.md"
"$PY" docs/tail_length.py >> "$tmp/shift.md"
echo >> "$tmp/shift.md"
"$PY" docs/exponent_history.py >> "$tmp/shift.md"
echo >> "$tmp/shift.md"
"$PY" docs/status_tables.py >> "$tmp/shift.md"
"$PY" docs/replace_tables.py docs/reproduction.md "$tmp/shift.md"
