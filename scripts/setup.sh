#!/usr/bin/env bash
# Installs quadcage's dependencies (Debian 12 packages, the npm glTF validator for the tests),
# then configures and builds a Release tree in build/. Safe to re-run.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PKGS="cmake ninja-build g++ libopenmesh-dev libeigen3-dev libosd-dev libtinygltf-dev libgtest-dev \
nlohmann-json3-dev libstb-dev libbenchmark-dev ccache nodejs npm pybind11-dev python3-dev python3-numpy"
missing=""
for p in $PKGS; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

# Khronos glTF-Validator (offline use by the tests, see docs/stack notes in README).
if [ ! -d .tools/node/node_modules/gltf-validator ]; then
  mkdir -p .tools/node
  (cd .tools/node && { [ -f package.json ] || npm init -y >/dev/null; } &&
     npm install --silent --no-audit --no-fund gltf-validator >/dev/null 2>&1) ||
    echo "setup: warning: could not install gltf-validator (npm); validator tests will be skipped"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${QC_CMAKE_ARGS:-}
cmake --build build -j"$(nproc)"
echo "setup: built build/bin/quadcage"
