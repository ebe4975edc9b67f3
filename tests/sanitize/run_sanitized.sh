#!/usr/bin/env bash
# The engine tests (exact QP, double QP, mpQP exploration, certificate, partition files) built
# with clang, AddressSanitizer and UndefinedBehaviorSanitizer, and run; any report fails.
# Left out, as the same code at sizes that take minutes under ASan: crane c = 5 (22,525
# regions), c = 3 certified and c = 3 on one and two threads, two tests of CGAL's exact QP at
# many points, and the dual QP against it on the crane QP (105 s; the dual QP's degenerate test
# runs). c = 3's thin region runs the 50-digit KKT path, the textbook and degenerate
# problems the certificate's holes, repair and overlaps.
# usage: run_sanitized.sh SOURCE_DIR WORK_DIR
set -euo pipefail
src=$1; work=$2
mkdir -p "$work"
flags="-O1 -g -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer"
echo "== building empcc_engine_tests (clang, ASan + UBSan) in $work"
cmake -S "$src" -B "$work" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_C_FLAGS="$flags" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" > "$work/cmake.log"
cmake --build "$work" --target empcc_engine_tests -j"$(nproc)" > "$work/build.log" 2>&1 || { tail -30 "$work/build.log"; exit 1; }
export ASAN_OPTIONS=detect_leaks=1:halt_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
cd "$work"
tests/empcc_engine_tests --durations yes \
  '~"crane c = 5*" ~"same input*" ~"crane c = 3: certified*" ~"reference QP is optimal where*" ~"steady state:*" ~"dual active-set QP matches the exact reference on the crane QP"'
