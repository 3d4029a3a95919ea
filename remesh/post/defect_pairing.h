// Defect pairing (ours; the paper's §5: "Such polygons may be further improved by some heuristic
// rules that try to split or merge them appropriately"): removes leftover non-quad faces of a
// quad-dominant cage by re-quadrangulating small face paths that start at one of them. Algorithm,
// choices and measurements: docs/smoothing.md.
//
// pair_defects(cage, M, options) -> DefectPairingStats
//   cage   quad-dominant PolyMesh whose vertices lie on M (post-processing input, postprocess.h);
//          changed in place and garbage-collected. Vertices never move and none are created, so
//          positions, features and vertex properties are kept; re-created edges keep their tags.
//   M      SurfaceIndex of the input surface: tangent-plane normals for the corner angles.
//
// Terms: a T-vertex corner is the corner of an interior vertex of valence 3 within
// 180° − kStraightCornerDeg of 180° (core/constants.h; the rule `quadcage stats` counts T-quads
// by, metrics.h); a face's other corners are geometric, and a *defect* is a face whose geometric
// corner count is not 4 (T-quads are not defects). A region is a path of at most max_region_faces
// faces across non-feature edges starting at a defect; its union, a simple polygon, is split by
// chords between its vertices into faces of four geometric corners each, chosen by dynamic
// programming (the polygon-triangulation recurrence with quads) minimising Σ(θ − 90°)² over the
// new corners plus (10°)² per flat vertex left on a side. A region is re-quadrangulated only when
// every new corner is within max_corner_dev_deg of 90° and each face's corner sum within 30° of
// 360°, no chord duplicates an edge, no interior vertex drops below valence 3, no feature edge is
// removed, each new face's corner centroid lies within max_surface_distance_rel_diag of M (or
// max_surface_distance_rel_edge of the cage's mean edge, the larger), and no new face is flipped
// against M (flipped_against, the test `quadcage stats` counts).
// Candidates are applied best first (most defects, then smallest mean squared corner deviation,
// then fewest faces), disjoint within a pass; passes repeat until nothing changes. The regions
// of a pass are planned on options.threads threads, the plans applied serially.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/t_vertices.h"

namespace qc {

struct DefectPairingOptions {
  int max_region_faces = 4;         // a defect and up to this many - 1 faces around it
  double max_corner_dev_deg = 60.0; // new faces: every corner within this of 90°
  /// New faces: corner centroid at most this fraction of M's bounding-box diagonal from M (0 = no
  /// test); the same bound as for merges (postprocess.h) ...
  double max_surface_distance_rel_diag = 0.0025;
  /// ... or this fraction of the cage's mean edge length where that is larger (0 = the diagonal
  /// term alone): a coarse cage's faces sag more, and so may the faces that replace its defects
  /// (docs/smoothing.md "Defect pairing").
  double max_surface_distance_rel_edge = 0.25;
  int max_loop_vertices = 24;       // regions whose boundary has more vertices are skipped
  int max_passes = 4;
  /// Worker threads for the regions' programmes (0 = hardware); the result is the same for any
  /// count (the regions are planned independently and applied in the serial order).
  int threads = 1;
};

struct DefectPairingStats {
  int defects_before = 0, defects_after = 0;  // faces with g != 4
  int regions = 0;                            // regions re-quadrangulated
  int faces_before = 0, faces_after = 0;
  int passes = 0;
};

/// Re-quadrangulates regions holding two defects (see the header comment). Never moves a vertex.
DefectPairingStats pair_defects(PolyMesh& cage, const SurfaceIndex& M, const DefectPairingOptions& options = {});

/// Number of faces whose geometric corner count is not 4 (T-vertex corners as in the header comment).
int count_defects(const PolyMesh& cage, const SurfaceIndex& M);

}  // namespace qc
