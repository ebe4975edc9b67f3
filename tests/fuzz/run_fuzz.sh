#!/usr/bin/env bash
# Builds the fuzz targets with clang (ASan + UBSan + libFuzzer) and runs each for a bounded
# time from its seed corpus (tests/fuzz/corpus/<target>); a crash, leak, sanitizer report or
# an exception other than InputError fails the test and leaves the input in the work dir.
# usage: run_fuzz.sh SOURCE_DIR WORK_DIR CONTROLLER_DIR Q31_CONTROLLER_DIR LATTICE_DIR LATTICE_Q31_DIR [SECONDS]
# (the tests' tf, tq, lf and lq controllers: the controller targets fuzz a tree and a lattice)
set -euo pipefail
src=$1; work=$2; controller=$3; q31=$4; lattice=$5; lattice_q31=$6; seconds=${7:-8}  # ctest passes 8
mkdir -p "$work"
echo "== building the fuzz targets (clang, ASan + UBSan) in $work/build"
cmake -S "$src/tests/fuzz" -B "$work/build" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DEMPCC_SOURCE_DIR="$src" -DEMPCC_CONTROLLER_DIR="$controller" -DEMPCC_Q31_DIR="$q31" \
  -DEMPCC_LATTICE_DIR="$lattice" -DEMPCC_LATTICE_Q31_DIR="$lattice_q31" > "$work/cmake.log"
cmake --build "$work/build" -j"$(nproc)" > "$work/build.log" 2>&1 || { tail -30 "$work/build.log"; exit 1; }
# Seeds of the controller-directory checks, made from the tf controller: its manifest and
# config header (first byte 0) and its compiled object (first byte 1),
seeds="$work/seeds_controller_dir"; rm -rf "$seeds"; mkdir -p "$seeds"
{ printf '\000'; cat "$controller/empcc_manifest.txt"; } > "$seeds/manifest"
{ printf '\000'; cat "$controller/tf_mpc_config.h"; } > "$seeds/config"
cc -std=c99 -O2 -c "$controller/tf_mpc.c" -I "$controller" -o "$work/tf_mpc.o"
{ printf '\001'; cat "$work/tf_mpc.o"; } > "$seeds/object"
# and the console's module of the same controller (first byte 3)
if clang --target=wasm32 -std=c99 -O2 -ffreestanding -nostdlib -Wl,--no-entry -Wl,--export=tf_mpc_eval \
     -I "$controller" "$controller/tf_mpc.c" -o "$work/tf_mpc.wasm" 2> "$work/wasm.log"; then
  { printf '\003'; cat "$work/tf_mpc.wasm"; } > "$seeds/wasm"
else
  echo "FAIL: no WebAssembly seed (log $work/wasm.log)"; exit 1
fi
status=0
for t in config partition controller controller_q31 controller_dir; do
  corpus="$work/corpus_$t"
  rm -rf "$corpus"; mkdir -p "$corpus" "$work/crashes_$t"
  seed_dir="$src/tests/fuzz/corpus/$t"; [ "$t" = controller_dir ] && seed_dir=$seeds
  echo "== fuzz_$t: $seconds s from $(ls "$seed_dir" | wc -l) seeds"
  # -rss_limit_mb: a reader must refuse a huge count before allocating (the old .bin reader
  # allocated 13 GB); -timeout: no input may take seconds.
  if ! "$work/build/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
       -artifact_prefix="$work/crashes_$t/" "$corpus" "$seed_dir" > "$work/fuzz_$t.log" 2>&1; then
    echo "FAIL: fuzz_$t (log $work/fuzz_$t.log, input in $work/crashes_$t)"; tail -40 "$work/fuzz_$t.log"; status=1
  else
    grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "$work/fuzz_$t.log" | tr '\n' ' '; echo
  fi
done
exit $status
