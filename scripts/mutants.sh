#!/usr/bin/env bash
# Mutation testing of the decisions that guard jam's correctness
# (issue #22; docs/reliability.md, "Mutation testing"; the mutants shown
# equivalent are listed in docs/mutants.md).
#
#   scripts/mutants.sh            # every set below, in order
#   scripts/mutants.sh covers     # one or more sets by name
#   scripts/mutants.sh --list     # the mutants of each set, without running
#
# Each set is one cargo-mutants run on one file (-f) and the functions that
# hold the decision (--re), testing only the mutated package (-p, so its own
# tests must kill the mutant), one job at a time (-j 1) for a 2-core machine.
# Results go to target/mutants-<set>/mutants.out/ (caught.txt, missed.txt,
# unviable.txt, timeout.txt, outcomes.json); nothing is committed.
#
# The mutants are those of the committed tree: HEAD is exported (git
# archive) to target/mutants-src-<pid>, so that uncommitted work in the checkout
# (other people's, half done) can neither break the build nor be mutated.
# cargo-mutants copies that tree to a temporary directory and builds there;
# CARGO_TARGET_DIR=target/mutants-cache keeps the compiled dependencies
# between sets and runs (the workspace crates are rebuilt, as they must be).
# Never pass --in-place: it would mutate files other people are building.
#
# The tests run are the package's unit and integration tests
# (cargo test --lib --tests); its doctests are left out: they compile one
# program each, which took jam-core's suite from about 1 to 4.6 minutes per
# mutant here.
#
# Measured on the 2-core development machine shared with other builds
# (load 4-8), one job, warm dependency cache (docs/reliability.md, "Mutation
# testing"): report 41 mutants in 32 min (with doctests), covers 28 in
# 24 min, protocol 12 in 5 min, plateau 34 in 9 min; per mutant about 15 s (jam-observables),
# 45 s (jam-fit), 50 s (jam-core). Every set run once (2026-12-17/18, the
# sums of the times in docs/reliability.md): about 2.5 hours; the first run
# with an empty cache adds about 25 minutes of dependency builds. Run the
# set of the code you changed.
set -euo pipefail

cd "$(dirname "$0")/.."
root=$(pwd)
# Two runs at once need two caches (cargo locks its target directory):
# MUTANTS_CACHE=target/mutants-cache2 scripts/mutants.sh covers
export CARGO_TARGET_DIR="${MUTANTS_CACHE:-$root/target/mutants-cache}"

# name | package | file | function regex (matched against cargo mutants --list names)
sets=(
  "report|jam-fit|crates/jam-fit/src/report.rs|is_structural|ill_reasons|with_external_errors"
  "protocol|jam-fit|crates/jam-fit/src/protocol.rs|Protocol::accepts|shifted_fit_counts|fit_protocol_with"
  "covers|jam-core|crates/jam-core/src/neighbour.rs|VerletList<P>::covers|nonaffine_moved2|VerletList<P>::max_moved2"
  "prepare|jam-core|crates/jam-core/src/neighbour.rs|ForceField for VerletList<P>>::prepare"
  "geometry|jam-core|crates/jam-core/src/geometry.rs|minimum_image|offset_for_strain|lees_edwards_offset|lattice_vectors|wrap_coordinate"
  "harmonic|jam-core|crates/jam-core/src/pair/harmonic.rs|Harmonic>::(force|force_over_r|energy)"
  "forces|jam-core|crates/jam-core/src/forces.rs|PairSums::add_pair|PairSums::merge|pair_force"
  "xyz|jam-core|crates/jam-core/src/xyz.rs|check_ids|parse_comment|parse_properties|parse_lattice|parse_header|read_count|check_diameters_fit"
  "plateau|jam-observables|crates/jam-observables/src/blocking.rs|find_plateau|constant_estimate|BlockingEstimate::warning"
  "blocking|jam-observables|crates/jam-observables/src/blocking.rs|block_average"
  "jackknife|jam-run|crates/jam-run/src/fitting.rs|Jackknife::(samples|error|exp1_xi_error)"
  "checkpoint|jam-run|crates/jam-run/src/checkpoint.rs|."
)

# Note: cargo-mutants 27.1 keeps the struct-field deletions ("delete field
# x from struct S expression in f") of every function in the file whatever
# --re or --exclude-re say; they are counted with the set.

list=false
want=()
for a in "$@"; do
  case "$a" in
    --list) list=true ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) want+=("$a") ;;
  esac
done

selected() {
  [ ${#want[@]} -eq 0 ] && return 0
  local w
  for w in "${want[@]}"; do [ "$w" = "$1" ] && return 0; done
  return 1
}

src="$root/target/mutants-src-$$"
if ! $list; then
  trap 'rm -rf "$src"' EXIT
  mkdir -p "$src"
  git archive HEAD | tar -x -C "$src"
  echo "mutating HEAD $(git rev-parse --short HEAD), exported to $src"
fi

found=0
for s in "${sets[@]}"; do
  IFS='|' read -r name pkg file re <<<"$s"
  # The regex may itself contain '|': everything after the third field.
  re=${s#*|*|*|}
  selected "$name" || continue
  found=1
  if $list; then
    echo "== $name ($pkg, $file)"
    cargo mutants --list -p "$pkg" -f "$file" --re "$re"
    continue
  fi
  out="$root/target/mutants-$name"
  echo "== $name: $pkg $file --re '$re' -> $out/mutants.out ($(date -u +%H:%M:%S))"
  start=$(date +%s)
  # Exit status 2 means missed mutants, 3 timeouts: report, carry on.
  set +e
  cargo mutants -d "$src" -p "$pkg" -f "$file" --re "$re" -j 1 \
    --timeout 300 --build-timeout 900 -o "$out" \
    --cargo-test-arg=--lib --cargo-test-arg=--tests
  rc=$?
  set -e
  echo "== $name: exit $rc after $(( $(date +%s) - start )) s;" \
    "caught $(wc -l <"$out/mutants.out/caught.txt")," \
    "missed $(wc -l <"$out/mutants.out/missed.txt")," \
    "unviable $(wc -l <"$out/mutants.out/unviable.txt")," \
    "timeout $(wc -l <"$out/mutants.out/timeout.txt")"
done
if [ $found -eq 0 ]; then
  echo "no set named ${want[*]}; sets: $(printf '%s ' "${sets[@]%%|*}")" >&2
  exit 1
fi
