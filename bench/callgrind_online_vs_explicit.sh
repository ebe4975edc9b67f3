#!/usr/bin/env bash
# Host instructions per control step (valgrind --tool=callgrind, Ir counted only inside
# bench_calls): the explicit controller, the dual active-set QP and the exact reference QP at
# the theta of the paper's jog (bench_online_vs_explicit.cpp).
# usage: callgrind_online_vs_explicit.sh BENCH FILE [DIR]
#   BENCH  the bench_online_vs_explicit binary; FILE a crane file; DIR its generated controller
# Calls per kind: EXPLICIT_CALLS (3000), DUAL_CALLS (300), REFERENCE_CALLS (10); the points:
# SET=jog (default, the paper's jog) or SET=box (uniform in the box).
set -eu
bench=$1; file=$2; dir=${3:-}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
explicit_opt=()
[ -n "$dir" ] && explicit_opt=(--explicit "$dir")

"$bench" "$file" --save-points "$tmp/points.txt" --set "${SET:-jog}"
kinds="dual:${DUAL_CALLS:-300} reference:${REFERENCE_CALLS:-10}"
[ -n "$dir" ] && kinds="explicit:${EXPLICIT_CALLS:-3000} $kinds"
budget=1680000  # cycles per 10 ms step of a 168 MHz Cortex-M4F
printf '%-10s %7s %14s %12s %10s %s\n' kind calls "Ir total" "Ir per call" "ratio" "Ir per call / 1.68 M"
base=""
for kc in $kinds; do
  kind=${kc%%:*}; calls=${kc##*:}
  # The explicit controller runs in its sandbox process (tools/native.hpp): counted there, in
  # its adapter's calls, with seccomp left off for valgrind (EMPCC_SANDBOX=off) and the
  # compiler's processes not traced.
  toggle=('--toggle-collect=*bench_calls*')
  [ "$kind" = explicit ] && toggle=('--toggle-collect=empcc_host_eval' --trace-children=yes
    '--trace-children-skip=*/sh,*/cc,*/gcc*,*/clang*,*/as,*/ld*,*/collect2,*cc1*')
  EMPCC_SANDBOX=off valgrind --tool=callgrind "${toggle[@]}" --callgrind-out-file="$tmp/cg.$kind.%p" \
    "$bench" "$file" "${explicit_opt[@]}" --load-points "$tmp/points.txt" --mode "$kind" --calls "$calls" \
    > "$tmp/out.$kind" 2>&1 || { cat "$tmp/out.$kind"; exit 1; }
  total=$(cat "$tmp"/cg."$kind".* | sed -n 's/^totals: *\([0-9]*\).*/\1/p' | awk '{ s += $1 } END { print s }')
  per=$((total / calls))
  [ -z "$base" ] && base=$per  # ratios to the first kind (explicit when DIR is given)
  printf '%-10s %7d %14d %12d ' "$kind" "$calls" "$total" "$per"  # bash: 64-bit integers
  awk -v p="$per" -v b="$base" -v B="$budget" 'BEGIN { printf "%9.3gx %.3g%%\n", p / b, 100 * p / B }'
done
echo "(x86-64 instructions, not Cortex-M cycles; the explicit calls include the host adapter's double -> float conversion)"
