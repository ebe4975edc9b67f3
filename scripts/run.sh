#!/usr/bin/env bash
# One entry point for people and CI: installs missing Debian packages, builds, then
#   scripts/run.sh main   runs the main job on examples/paper_crane.json
#   scripts/run.sh test   runs the whole test suite (ctest)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-main}
case "$mode" in main|test) ;; *) echo "usage: $0 main|test" >&2; exit 1 ;; esac

packages=(cmake make g++ pkg-config
          libeigen3-dev coinor-libipopt-dev libcgal-dev libgmp-dev libmpfr-dev
          libglpk-dev libboost-dev catch2 nlohmann-json3-dev libcli11-dev libjemalloc-dev
          clang libclang-rt-14-dev gnuplot-nox gcc-arm-none-eabi qemu-system-arm
          lld wasi-libc libc++-14-dev-wasm32 libc++abi-14-dev-wasm32 libclang-rt-14-dev-wasm32
          nodejs chromium)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "== installing: ${missing[*]}"
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

# npm comes with NodeSource's nodejs, apart from Debian's (package npm)
if ! command -v npm > /dev/null; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -q && DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -q --no-install-recommends npm
fi

echo "== building"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"

if [ "$mode" = test ]; then
  # the browser test's driver (playwright-core, pinned by package-lock.json; Debian's chromium)
  (cd tests/browser && npm ci --no-audit --no-fund --loglevel=error)
  cd build && ctest --output-on-failure -j"$(nproc)"
  exit
fi

echo "== empcc check examples/paper_crane.json"
build/empcc check examples/paper_crane.json
echo "== empcc qp examples/paper_crane.json --theta 0.3,0.05,-0.1,0.985"
build/empcc qp examples/paper_crane.json --theta 0.3,0.05,-0.1,0.985
echo "== empcc alpha examples/paper_crane.json --study"
build/empcc alpha examples/paper_crane.json --study
# The paper's own formulation (c = 50, velocity limit on all 100 steps, ~1e6 critical regions)
# is not explicit-sized: generate finds the formulation closest to its MPC within 32 KiB of
# tables (empcc explore: exploration table in build/paper_crane/explore), writes it next to the
# controller (crane_formulation.json), and states what differs in the header. verify checks the
# controller against that formulation and its closed loop against the full MPC; simulate runs the
# full MPC, the reduced one online, the explicit controller and ZV.
echo "== empcc generate examples/paper_crane.json -o build/paper_crane --flash-budget 32768"
build/empcc generate examples/paper_crane.json -o build/paper_crane --flash-budget 32768
echo "== empcc verify examples/paper_crane.json build/paper_crane"
build/empcc verify examples/paper_crane.json build/paper_crane -q
echo "== empcc simulate examples/paper_crane.json --explicit build/paper_crane -o build/sim_exact"
build/empcc simulate examples/paper_crane.json --explicit build/paper_crane -o build/sim_exact
# The operator's seat: the same controller in a browser page next to the figures (open
# build/sim_exact/console/index.html; the arrow keys jog).
echo "== empcc console build/paper_crane -o build/sim_exact/console --crane examples/paper_crane.json"
build/empcc console build/paper_crane -o build/sim_exact/console --crane examples/paper_crane.json
echo "== empcc simulate examples/paper_crane.json --plant examples/paper_crane_errors.json --explicit build/paper_crane -o build/sim_errors"
build/empcc simulate examples/paper_crane.json --plant examples/paper_crane_errors.json --explicit build/paper_crane -o build/sim_errors
echo "== empcc plot build/paper_crane/crane_formulation.json -o build/slice_paper_crane.png"
build/empcc plot build/paper_crane/crane_formulation.json -o build/slice_paper_crane.png
# The paper crane with a hoist (rope 0.5 to 3 m): one controller for the whole range, a family of
# explicit controllers scheduled on the measured rope length, verified at each member's length
# and between them, and simulated while the load is lowered and raised during the jog.
echo "== empcc generate examples/paper_crane_hoist.json -o build/paper_crane_hoist"
build/empcc generate examples/paper_crane_hoist.json -o build/paper_crane_hoist
echo "== empcc verify examples/paper_crane_hoist.json build/paper_crane_hoist"
build/empcc verify examples/paper_crane_hoist.json build/paper_crane_hoist -q
echo "== empcc simulate examples/paper_crane_hoist.json --events examples/jog_lowering.json --explicit build/paper_crane_hoist -o build/sim_lowering"
build/empcc simulate examples/paper_crane_hoist.json --events examples/jog_lowering.json --explicit build/paper_crane_hoist -o build/sim_lowering
echo "== empcc simulate examples/paper_crane_hoist.json --events examples/jog_raising.json --explicit build/paper_crane_hoist -o build/sim_raising"
build/empcc simulate examples/paper_crane_hoist.json --events examples/jog_raising.json --explicit build/paper_crane_hoist -o build/sim_raising
