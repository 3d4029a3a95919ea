#!/usr/bin/env bash
# Builds the libFuzzer targets with clang + ASan/UBSan (build-fuzz/) and runs each reader for
# SECONDS (default 60), the corpus seeded from the first 64 KiB of every ../shared mesh of that
# format (QC_TEST_DATA overrides) plus tiny hand-written seeds. Fails on any crash or report.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
data=${QC_TEST_DATA:-$(pwd)/../shared}
# clang with its sanitizer/libFuzzer runtime (Debian: clang, libclang-rt-14-dev).
if ! command -v clang++ >/dev/null 2>&1 || ! dpkg -s libclang-rt-14-dev >/dev/null 2>&1; then
  SUDO=""; if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "fuzz: installing clang libclang-rt-14-dev"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq clang libclang-rt-14-dev >/dev/null
fi
CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DQC_FUZZ=ON -DQC_BUILD_TESTS=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo >/dev/null
cmake --build build-fuzz --target fuzz_read_obj fuzz_read_off fuzz_read_ply fuzz_read_stl
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
for fmt in obj off ply stl; do
  corpus="$work/corpus-$fmt"
  mkdir -p "$corpus"
  if [ -d "$data/meshes" ]; then
    for f in "$data"/meshes/*."$fmt"; do [ -e "$f" ] && head -c 65536 "$f" > "$corpus/$(basename "$f")"; done
  fi
  case $fmt in
    obj) printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$corpus/tri.obj" ;;
    off) printf 'OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$corpus/tri.off" ;;
    ply) printf 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$corpus/tri.ply" ;;
    stl) printf 'solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid t\n' > "$corpus/tri.stl" ;;
  esac
  echo "fuzz: $fmt for ${seconds}s"
  (cd "$work" && "$OLDPWD/build-fuzz/bin/fuzz_read_$fmt" -max_total_time="$seconds" -max_len=65536 \
     -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 "$corpus" 2>&1 | tail -n 12)
done
echo "fuzz: no crashes"
