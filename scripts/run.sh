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
# The paper's configuration (c = 50) is not yet solvable in the time budget (README, issue 4):
# the whole generate pipeline runs on the reduced crane of the generated-C tests.
echo "== empcc generate tests/data/crane_c5_vel10.json -o build/controller_c5_vel10"
build/empcc generate tests/data/crane_c5_vel10.json -o build/controller_c5_vel10 -q
echo "== empcc plot tests/data/crane_c5_vel10.json -o build/slice_c5_vel10.png"
build/empcc plot tests/data/crane_c5_vel10.json -o build/slice_c5_vel10.png
