// Chords before the all-quad split (`remesh --pure-quad`; docs/pure_quad.md "Chords before the
// split"). The split (pure_quad.h, the Catmull-Clark topology step of §5 as the all-quad output of
// §6's coarse-to-fine scheme) turns a face with n corners into n quads around a centre of
// valence n: a triangle leaves a valence-3 centre, a T-face (five corners, one flat) a valence-5
// centre and a flat corner at its T-vertex, a hexagon a valence-6 centre. An even face can
// instead be cut into quads by chords between its corners, without a centre; two odd faces across
// one edge make an even face together.
//
// cut_by_chords(cage, options):
//   1. pairs of odd faces (3, 5, 7 … corners) across a non-feature edge whose merged polygon is
//      simple, cheapest first (each face once), are merged;
//   2. every even face with more than four corners (a merged pair, a quad with two T-vertices) is
//      cut by the chords whose quads have corners nearest 90° (dynamic programming over the
//      diagonals; corner angles in the tangent plane of the polygon's Newell normal).
//   A cut is made only when every corner of its quads is quasi-perpendicular (within the corner
//   options' perpendicular tolerance of 90°, 25° by default, as a regular quad of §3.4.2; no
//   reflex corner, corners measured in each quad's own plane) and, with M, no quad is farther
//   from M than the faces it replaces (dense samples, fan_distance in cage_geometry.h); else the
//   faces stay as they were. A T-vertex a chord ends at gets its fourth edge (a regular vertex, no
//   flat corner; its prop::kTVertex is cleared). Chords get no feature property.
// Input: a manifold PolyMesh cage; changed in place and garbage-collected (handles change).
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/cage_geometry.h"

namespace qc {

struct ChordQuadOptions {
  /// The quads of a cut must have quasi-perpendicular corners: |θ − 90°| at most
  /// corners.perpendicular_tolerance_deg (the post-processing's regular-quad test).
  CornerOptions corners;
};

struct ChordQuadStats {
  int odd_faces_before = 0;  // faces with an odd number of corners
  int pairs_merged = 0;      // odd pairs merged and cut
  int faces_cut = 0;         // even faces (> 4 corners) cut, merged pairs included
  int chords = 0;            // edges inserted
  int faces_before = 0, faces_after = 0;
  double seconds = 0;
};

/// M: the input surface for the fidelity test (nullptr: none).
ChordQuadStats cut_by_chords(PolyMesh& cage, const SurfaceIndex* M, const ChordQuadOptions& options = {});

}  // namespace qc
