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
          libglpk-dev libboost-dev catch2 nlohmann-json3-dev libcli11-dev
          clang gnuplot-nox gcc-arm-none-eabi qemu-system-arm)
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

echo "== building"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)"

if [ "$mode" = test ]; then
  cd build && ctest --output-on-failure -j"$(nproc)"
  exit
fi

echo "== empcc check examples/paper_crane.json"
build/empcc check examples/paper_crane.json
echo "== empcc qp examples/paper_crane.json --theta 0.3,0.05,-0.1,0.985"
build/empcc qp examples/paper_crane.json --theta 0.3,0.05,-0.1,0.985
echo "== empcc alpha examples/paper_crane.json --study"
build/empcc alpha examples/paper_crane.json --study
# The paper's configuration (c = 50, ~1e6 critical regions) is not solvable in the time budget
# (README, issue 4): the controller is generated for the same crane with the 50 moves in 5
# blocks and the velocity limit on steps 1-10 (examples/paper_crane_blocked.json, 493 regions).
blocked=examples/paper_crane_blocked.json
echo "== empcc generate $blocked -o build/paper_crane_blocked"
build/empcc generate $blocked -o build/paper_crane_blocked -q
echo "== empcc verify $blocked build/paper_crane_blocked"
build/empcc verify $blocked build/paper_crane_blocked -q
echo "== empcc simulate $blocked --explicit build/paper_crane_blocked -o build/sim_exact"
build/empcc simulate $blocked --explicit build/paper_crane_blocked -o build/sim_exact
echo "== empcc simulate $blocked --plant examples/paper_crane_errors.json --explicit build/paper_crane_blocked -o build/sim_errors"
build/empcc simulate $blocked --plant examples/paper_crane_errors.json --explicit build/paper_crane_blocked -o build/sim_errors
echo "== empcc plot $blocked -o build/slice_paper_crane_blocked.png"
build/empcc plot $blocked -o build/slice_paper_crane_blocked.png
