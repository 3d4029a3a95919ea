// Defect pairing (ours; the paper's §5 "Such polygons may be further improved by some heuristic
// rules that try to split or merge them appropriately"): removes leftover non-quad faces of a
// quad-dominant cage by re-quadrangulating small face paths that start at one of them.
//
// pair_defects(cage, M, options) -> DefectPairingStats
//   cage   quad-dominant PolyMesh whose vertices lie on M (post-processing input, postprocess.h).
//   M      SurfaceIndex of the input surface: tangent-plane normals for the corner angles.
//
// Terms: a T-vertex corner is the corner of an interior vertex of valence 3 whose angle is within
// 180° − t_corner_min_deg of 180° (the rule `quadcage stats` counts T-quads by, metrics.h); a
// face's geometric corners are its other corners, and a *defect* is a face whose geometric corner
// count g is not 4 (triangles g = 3, pentagons g = 5, but also a quad-shaped face whose flat
// corner sits at a vertex of valence 4). T-quads (g = 4 with T-vertex corners) are not defects.
//
// A region is a path of faces D, F1, ..., Fk (k < max_region_faces) joined across non-feature
// edges, starting at a defect D; the Fi may be quads, T-quads or defects. A T-quad's flat corner
// is half a defect: a triangle next to a trapezoid with a T-vertex becomes two rectangles. The
// region's union is a simple polygon; it is split by chords between its
// vertices into faces with exactly four geometric corners each (flat vertices may stay on a
// face's sides as T-vertices, or end a chord and become corners): e.g. triangle + k quads +
// pentagon → k + 2 quads, a hexagon → 2. The chords are chosen by dynamic programming over the
// polygon (the optimal polygon triangulation recurrence with quads, each side either a chord or a
// run of flat boundary vertices), minimising Σ(θ − 90°)² over the new faces' corners measured in
// the tangent plane, plus (10°)² per flat vertex left on a side. A region is re-quadrangulated
// only when
//   - every corner of every new face is within max_corner_dev_deg of 90° and each face's corner
//     sum within 30° of 360° (no folded or twisted faces);
//   - no chord duplicates an existing edge, no interior vertex drops below valence 3, and no
//     feature edge is removed (features and boundaries stay as they are);
//   - each new face's corner centroid lies within max_surface_distance (fraction of M's bounding
//     box diagonal) of M, as for merges (postprocess.h).
// Candidates are applied best first (most defects in the region, then smallest mean squared
// corner deviation, then fewest faces), disjoint within a pass; passes repeat until nothing changes. Vertices never
// move and none are created, so positions on M, features and vertex properties are kept; removed
// and re-created edges keep their feature/crease tags. The cage is garbage-collected at the end.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/t_vertices.h"

namespace qc {

struct DefectPairingOptions {
  double t_corner_min_deg = 160.0;  // T-vertex corners are above this (metrics.h t_vertex_angle_deg)
  int max_region_faces = 4;         // a defect and up to this many - 1 faces around it
  double max_corner_dev_deg = 60.0; // new faces: every corner within this of 90°
  double max_surface_distance = 0.0025;  // fraction of M's bbox diagonal (0 = no test)
  int max_loop_vertices = 24;       // regions whose boundary has more vertices are skipped
  int max_passes = 4;
};

struct DefectPairingStats {
  int defects_before = 0, defects_after = 0;  // faces with g != 4
  int regions = 0;                            // regions re-quadrangulated
  int faces_before = 0, faces_after = 0;
  int passes = 0;
};

/// Re-quadrangulates regions holding two defects (see the header comment). Never moves a vertex.
DefectPairingStats pair_defects(PolyMesh& cage, const SurfaceIndex& M, const DefectPairingOptions& options = {});

/// Number of faces whose geometric corner count is not 4.
int count_defects(const PolyMesh& cage, const SurfaceIndex& M, double t_corner_min_deg = 160.0);

}  // namespace qc
