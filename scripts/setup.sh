#!/usr/bin/env bash
# Installs quadcage's dependencies (Debian 12 packages, the npm glTF validator for the tests),
# then configures and builds a Release tree in build/. Safe to re-run.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
PKGS="cmake ninja-build g++ libopenmesh-dev libeigen3-dev libosd-dev libtinygltf-dev libgtest-dev \
nlohmann-json3-dev libstb-dev libbenchmark-dev ccache pybind11-dev python3-dev python3-numpy \
python3-pip python3-setuptools python3-wheel"
missing=""
for p in $PKGS; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
updated=0
if [ -n "$missing" ]; then
  echo "setup: installing$missing"
  $SUDO apt-get update -qq; updated=1
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi
# Node.js + npm are only needed for the offline glTF validator. Many machines ship a Node.js
# (e.g. nodesource's) that bundles npm and conflicts with Debian's separate `npm` package, so
# install them from Debian only when no npm is on PATH, and never fail the build over them.
if ! command -v npm >/dev/null 2>&1; then
  echo "setup: installing nodejs npm (for the glTF validator tests)"
  [ "$updated" = 1 ] || $SUDO apt-get update -qq || true
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq nodejs npm >/dev/null ||
    echo "setup: warning: could not install nodejs/npm; glTF validator tests will be skipped"
fi

# Blender (Debian's 3.4) runs the add-on tests (tests/blender, label blender) and the glTF import
# test, xvfb the windowed one; about 150 packages, 1.5 min. QC_NO_BLENDER=1 skips them; never fail
# the build over them.
if [ "${QC_NO_BLENDER:-0}" != 1 ] && { ! command -v blender >/dev/null 2>&1 || ! command -v xvfb-run >/dev/null 2>&1; }; then
  echo "setup: installing blender xvfb (for the Blender add-on tests)"
  [ "$updated" = 1 ] || { $SUDO apt-get update -qq || true; updated=1; }
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq blender xvfb >/dev/null ||
    echo "setup: warning: could not install blender/xvfb; Blender tests will be skipped"
fi

# Khronos glTF-Validator (offline use by the tests, see docs/stack notes in README).
if [ ! -d .tools/node/node_modules/gltf-validator ] && command -v npm >/dev/null 2>&1; then
  mkdir -p .tools/node
  (cd .tools/node && { [ -f package.json ] || npm init -y >/dev/null; } &&
     npm install --silent --no-audit --no-fund gltf-validator >/dev/null 2>&1) ||
    echo "setup: warning: could not install gltf-validator (npm); validator tests will be skipped"
fi

cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release ${QC_CMAKE_ARGS:-}
cmake --build build -j"$(nproc)"
echo "setup: built build/bin/quadcage"
