#!/usr/bin/env bash
# ctest driver: install the build tree into a temporary prefix, configure and build the downstream
# project against it with find_package(quadcage), run it.
set -euo pipefail
build_dir=$1; src_dir=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# docs/api.md's example and tests/downstream/api_example.cpp (after its first comment line) must be
# the same program, so that the example the docs show is the one built and run here.
awk '/^## Example/{s=1} s&&/^```cpp/{c=1; next} c&&/^```/{exit} c' "$src_dir/docs/api.md" > "$work/doc_example.cpp"
tail -n +2 "$src_dir/tests/downstream/api_example.cpp" | diff -u "$work/doc_example.cpp" - ||
  { echo "downstream: docs/api.md example differs from tests/downstream/api_example.cpp"; exit 1; }
cmake --install "$build_dir" --prefix "$work/prefix" >/dev/null
cmake -S "$src_dir/tests/downstream" -B "$work/build" -G Ninja -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/build" >/dev/null
"$work/build/downstream"
# docs/api.md's example, on the bundled example mesh, in the scratch folder (it writes there).
(cd "$work" && "$work/build/api_example" "$src_dir/examples/rounded_box.off")
test -s "$work/cage.obj" && test -s "$work/limit.glb"
echo "downstream all ok: find_package, remesh() and the docs/api.md example"
