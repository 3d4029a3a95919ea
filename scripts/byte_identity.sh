#!/usr/bin/env bash
# byte_identity.sh BASE_QUADCAGE NEW_QUADCAGE [WORKDIR]
#
# Runs the same set of commands with two quadcage binaries and compares every output byte for
# byte: remesh of fertility 9486, rockerarm 6132, kitten 3916, fandisk 6000, plane_holes 3000 and
# kitten_messy 3000 (1 and 2 threads), rockerarm 6000 --no-post and fertility 9486 --pure-quad
# (1 and 2 threads), kitten 1000, a .glb remesh, field, isotropic, subdivide (--limit), export
# (.glb, .gltf), stats --json and osd-check. For refactors that must not change output.
# Meshes from $QC_TEST_DATA/meshes (default ../shared next to the checkout). Exit status 1 when
# an output differs or a command fails.
set -u
[ $# -ge 2 ] || { echo "usage: $0 BASE_QUADCAGE NEW_QUADCAGE [WORKDIR]" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
M=${QC_TEST_DATA:-$here/../shared}/meshes
[ -d "$M" ] || { echo "error: no meshes at $M (set QC_TEST_DATA)" >&2; exit 2; }
work=${3:-$(mktemp -d)}
run_set() {  # run_set BIN OUT
  local bin=$1 out=$2
  mkdir -p "$out"
  run() { local name=$1; shift; "$bin" "$@" > "$out/$name.log" 2>&1 || echo "FAIL $name rc=$?" >> "$out/failures"; }
  for t in 1 2; do
    run fertility_9486_t$t remesh $M/fertility.off -o $out/fertility_9486_t$t.obj --target-faces 9486 --threads $t --quiet
    run rockerarm_6132_t$t remesh $M/rockerarm.off -o $out/rockerarm_6132_t$t.obj --target-faces 6132 --threads $t --quiet
    run kitten_3916_t$t remesh $M/kitten.obj -o $out/kitten_3916_t$t.obj --target-faces 3916 --threads $t --quiet
    run fandisk_6000_t$t remesh $M/fandisk.off -o $out/fandisk_6000_t$t.obj --target-faces 6000 --threads $t --quiet
    run rockerarm_nopost_t$t remesh $M/rockerarm.off -o $out/rockerarm_nopost_t$t.obj --target-faces 6000 --no-post --threads $t --quiet
    run fertility_pq_t$t remesh $M/fertility.off -o $out/fertility_pq_t$t.obj --target-faces 9486 --pure-quad --threads $t --quiet
    run planeholes_3000_t$t remesh $M/plane_holes.obj -o $out/planeholes_3000_t$t.obj --target-faces 3000 --threads $t --quiet
    run kittenmessy_3000_t$t remesh $M/kitten_messy.off -o $out/kittenmessy_3000_t$t.obj --target-faces 3000 --threads $t --quiet
  done
  run kitten_1000 remesh $M/kitten.obj -o $out/kitten_1000.obj --target-faces 1000 --quiet
  run field_kitten field $M/kitten.obj -o $out/field_kitten.csv
  run iso_rocker isotropic $M/rockerarm.off -o $out/iso_rocker.obj --target-vertices 4000
  run sub_fandisk subdivide $out/fandisk_6000_t1.obj -o $out/sub_fandisk.obj --levels 2 --limit
  run sub_spot subdivide $M/spot_control_mesh.obj -o $out/sub_spot.obj --levels 3
  run exp_fandisk export $out/fandisk_6000_t1.obj -o $out/exp_fandisk.glb
  run exp_spot export $M/spot_control_mesh.obj -o $out/exp_spot.gltf
  run glb_remesh remesh $M/kitten.obj -o $out/glb_remesh.glb --target-faces 2000 --quiet
  (cd "$out" && "$bin" stats fandisk_6000_t1.obj --ref $M/fandisk.off --json > stats_fandisk.json 2>&1)
  "$bin" stats $M/sword_quad.obj --json > $out/stats_sword.json 2>&1
  "$bin" osd-check $M/spot_control_mesh.obj > $out/osd_spot.txt 2>&1
  rm -f "$out"/*.log
}
run_set "$(realpath "$1")" "$work/base"
run_set "$(realpath "$2")" "$work/new"
ok=1
for f in "$work/base"/*; do
  b=$(basename "$f")
  cmp -s "$f" "$work/new/$b" || { echo "differs: $b"; ok=0; }
done
[ -f "$work/new/failures" ] && { cat "$work/new/failures"; ok=0; }
if [ $ok = 1 ]; then echo "byte-identical: $(ls "$work/base" | wc -l) outputs ($work)"; exit 0; fi
exit 1
