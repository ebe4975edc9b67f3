#!/bin/sh
# The on-target figures of every firmware test's controller as one table: tree or lattice, flash,
# instructions per call (worst over the vectors, median of the random ones, and the chain whose
# every plane test falls back to the near-plane test), stack and soft double linked. Runs
# `ctest -R firmware -V` in a built tree and reads the tests' own output and the generated headers.
#   sh bench/firmware_table.sh [BUILD_DIR]      (default: build)
set -e
build=${1:-build}
[ -d "$build/targets" ] || { echo "firmware_table.sh: $build/targets not found (build the project first)" >&2; exit 2; }
out=$(cd "$build" && ctest -R '^firmware_(m4f|m0plus)_' -V 2>&1) || { echo "$out" >&2; echo "firmware_table.sh: a firmware test failed" >&2; exit 1; }

echo "| controller | target | tables: tree nodes, depth / lattice terms, entries, facets | flash (.text + .rodata) [B] | worst case [instr] | median, random [instr] | every test near a plane [instr] | stack [B] | soft double linked |"
echo "|---|---|---|---|---|---|---|---|---|"
echo "$out" | awk -v build="$build" '
  # ctest -V prefixes every line of test N with "N: " and names it in "Start N: name".
  /Start +[0-9]+: firmware_/ { name[$2 + 0] = $3 }
  {
    if (!match($0, /^[0-9]+: /)) next
    n = substr($0, 1, RLENGTH - 2); line = substr($0, RLENGTH + 1)
    if (line ~ /^\.text /) { split(line, f, " +"); text[n] = f[2] }
    if (line ~ /^\.rodata /) { split(line, f, " +"); rodata[n] = f[2] }
    if (line ~ /^  random: /) { split(line, f, "median "); split(f[2], g, ","); median[n] = g[1] }
    if (line ~ /^worst case: /) { split(line, f, " "); worst[n] = f[3] }
    if (line ~ /^every test redone exactly/) { split(line, f, "): "); split(f[2], g, " "); chain[n] = g[1] }
    if (line ~ /^stack, worst case: /) { split(line, f, " "); stack[n] = f[4] }
    if (line ~ /^soft double routines linked/) { sd[n] = (line ~ /: none$/) ? "no" : "yes" }
    seen[n] = 1
  }
  END {
    for (n in seen) order[++k] = n
    for (i = 1; i <= k; ++i) for (j = i + 1; j <= k; ++j) if (order[j] + 0 < order[i] + 0) { t = order[i]; order[i] = order[j]; order[j] = t }
    for (i = 1; i <= k; ++i) {
      n = order[i]; t = name[n]
      target = t ~ /^firmware_m4f_/ ? "Cortex-M4F" : "Cortex-M0+"
      ctrl = t; sub(/^firmware_(m4f|m0plus)_/, "", ctrl)
      header = build "/targets/" ctrl "/controller/fw_mpc.h"; tree = "?"; nodes = "?"; terms = ""; entries = ""
      while ((getline h < header) > 0)
      {
        if (h ~ /a tree of [0-9]+ nodes/) { split(h, f, "a tree of "); split(f[2], g, " "); nodes = g[1] }
        if (h ~ /at most [0-9]+ plane tests/) { split(h, f, "at most "); split(f[2], g, " "); tree = "tree " nodes ", " g[1] }
        if (h ~ /max over [0-9]+ terms/) { split(h, f, "max over "); split(f[2], g, " "); terms = g[1] }
        if (h ~ /\([0-9]+ law/) { split(h, f, "("); split(f[2], g, " "); entries = g[1] }
        if (h ~ /which its [0-9]+ facets/) { split(h, f, "which its "); split(f[2], g, " "); tree = "lattice " terms ", " entries ", " g[1] }
      }
      close(header)
      printf "| %s | %s | %s | %d | %s | %s | %s | %s | %s |\n", ctrl, target, tree, text[n] + rodata[n], worst[n], median[n], chain[n], stack[n], sd[n]
    }
  }'
