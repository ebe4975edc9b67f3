#!/usr/bin/env bash
# The layers of generator/ include only the layers below them (generator/CMakeLists.txt has
# the picture; the link lists enforce it for functions, this check for headers too).
# usage: layering.sh SOURCE_DIR
set -u
cd "$1/generator"
declare -A allowed=(
  [core]=""
  [numerics]="core"
  [reference]="core numerics"
  [engine]="core numerics"
  [lookup]="core numerics engine"
  [emit]="core numerics engine lookup"
  [crane]="core numerics reference"
  [pipeline]="core numerics reference engine lookup emit crane"
  [explore]="core numerics reference engine lookup emit crane pipeline"
  [family]="core numerics reference engine lookup emit crane pipeline explore"
  [tools]="core numerics reference engine lookup emit crane pipeline family"
  [cli]="core numerics reference engine lookup emit crane pipeline explore family tools"
)
pass=0; fail=0
for layer in "${!allowed[@]}"; do
  for f in "$layer"/*.cpp "$layer"/*.hpp; do
    [ -e "$f" ] || continue
    while read -r inc; do
      dep=${inc%%/*}
      if [ "$dep" = "$layer" ] || [[ " ${allowed[$layer]} " == *" $dep "* ]]; then
        pass=$((pass + 1))
      else
        fail=$((fail + 1)); echo "FAIL: $f includes $inc ($layer may not use $dep)"
      fi
    done < <(sed -n 's/^#include "\([a-z]*\/[^"]*\)".*/\1/p' "$f")
  done
done
# core and emit hold the generic mpQP and its controller: no crane concept in their code (comments
# may cite the crane as the case a tolerance was measured on).
crane_words='[Cc]rane|pendulum|sway|dx_max|\<jog|\<alpha\>|payload|rope'
for f in core/*.cpp core/*.hpp emit/*.cpp emit/*.hpp; do
  while IFS= read -r hit; do
    fail=$((fail + 1)); echo "FAIL: $f: $hit (a crane concept in a generic layer)"
  done < <(sed 's://.*$::' "$f" | grep -nE "$crane_words")
done
# Every folder is a layer of the table above.
for d in */; do
  d=${d%/}
  [ -n "${allowed[$d]+x}" ] || { fail=$((fail + 1)); echo "FAIL: generator/$d is not a known layer"; }
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
