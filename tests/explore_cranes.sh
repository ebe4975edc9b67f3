#!/usr/bin/env bash
# A made-up crane through `empcc generate --flash-budget 32768`: the controller fits, its chosen
# formulation keeps the fit to the full MPC (or generate says it does not), verify passes and reports the
# closed loop against the full MPC, and the same input gives the same candidate and
# byte-identical files. The second run reads the first one's measured candidates from a copy of
# its cache, so it repeats the choice and the generation, not the search. --max-candidates keeps
# ctest short (the cheapest candidates only); bench/bench_explore runs the whole search.
#   explore_cranes.sh EMPCC SOURCE_DIR CRANE MAX_CANDIDATES
set -euo pipefail
empcc=$1 src=$2 crane=$3 n=$4
file="$src/tests/data/$crane.json"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
fail() { echo "FAIL ($crane): $*" >&2; exit 1; }
generate() { "$empcc" generate "$file" -o "$1" --flash-budget 32768 --max-candidates "$n" --time-limit 20 -q > "$1.txt"; }

generate "$work/a" || fail "generate exited with $?: $(cat "$work/a.txt")"
flash=$(sed -n 's/^flash *\([0-9]*\) bytes.*/\1/p' "$work/a.txt")
[ -n "$flash" ] && [ "$flash" -le 32768 ] || fail "flash '$flash' bytes, budget 32768"
grep -q '^#define CRANE_MPC_FORMULATION_FILE "crane_formulation.json"$' "$work/a/crane_mpc_config.h" ||
  fail "the config header does not state the formulation file"
grep -q "^#define CRANE_MPC_INPUT_NAME \"$crane.json\"\$" "$work/a/crane_mpc_config.h" ||
  fail "the config header does not state the input file"
grep -q "Formulation: a reduced one of" "$work/a/crane_mpc.h" || fail "the header does not document the formulation"
[ -s "$work/a/crane_formulation.json" ] || fail "no crane_formulation.json"
# The chosen row of the table keeps every bound of the fit (its deciding ratio at most 1), or
# generate said it does not and verified the controller it wrote.
ratio=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next } $col["chosen"] == 1 { print $col["deciding_ratio"] }' \
  "$work/a/explore/explore.csv")
[ -n "$ratio" ] || fail "no chosen candidate in explore.csv"
if grep -q "(OUTSIDE THE FIT)" "$work/a.txt"; then
  awk -v r="$ratio" 'BEGIN { exit !(r > 1) }' || fail "outside the fit, but its deciding ratio is $ratio"
  grep -q "^result *passed" "$work/a.txt" || fail "outside the fit and not verified"
else
  awk -v r="$ratio" 'BEGIN { exit !(r <= 1) }' || fail "the chosen candidate's deciding ratio is $ratio > 1"
fi
chosen=$(sed -n 's/^formulation *\([^,]*\),.*/\1/p' "$work/a.txt")

mkdir -p "$work/b/explore" && cp -r "$work/a/explore/cache" "$work/b/explore/"
generate "$work/b" || fail "second generate exited with $?"
[ "$(sed -n 's/^formulation *\([^,]*\),.*/\1/p' "$work/b.txt")" = "$chosen" ] || fail "another candidate the second time"
for f in crane_mpc.c crane_mpc.h crane_mpc_config.h crane_formulation.json; do
  cmp -s "$work/a/$f" "$work/b/$f" || fail "$f differs between two runs"
done

"$empcc" verify "$file" "$work/a" --samples 5000 -q > "$work/verify.txt" || fail "verify: $(cat "$work/verify.txt")"
grep -q "^full MPC" "$work/verify.txt" || fail "verify did not report the closed loop against the full MPC"
grep -q "^result *passed" "$work/verify.txt" || fail "verify did not pass"
echo "$crane: $chosen, $flash bytes"
