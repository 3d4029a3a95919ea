// Edge rotation (ours, after the edge rotation of Tarini et al. 2010, "Practical quad mesh
// simplification", §4): fewer irregular vertices in a quad-dominant cage by re-splitting the union
// of two adjacent faces along another chord. Choices and measurements: docs/postprocess.md.
//
// rotate_edges(cage, M, options) -> EdgeRotationStats
//   cage  quad-dominant PolyMesh whose vertices lie on M; changed in place and garbage-collected.
//         Vertices never move and none are created or removed.
//   M     SurfaceIndex of the input surface: tangent-plane normals for the corner angles, and the
//         distance of a new edge's midpoint to the surface.
// For an interior edge (a, b) that is not a feature, its two faces form one polygon P; every other
// chord (c, d) of P splits it into two faces. Valence changes: a and b lose one edge, c and d
// gain one. The cost of a vertex is |valence − 4|, 0 for a T-vertex (valence 3 and a straight
// corner, kStraightCornerDeg: the rule `quadcage stats` counts by), so the summed cost over the
// vertices whose valence changes is the irregular-vertex measure the cage is judged by. A chord is
// taken when it lowers that cost and:
//   - no more of the two faces are triangles than before (an all-quad cage stays all-quad);
//   - no new face has more defects (faces whose geometric corner count is not 4) than the two old
//     faces had, and no new corner is non-convex;
//   - every geometric corner of a new face with four of them is within max_corner_dev_deg of 90°;
//   - (c, d) is no edge yet; the new faces lie no farther from M than the old ones (largest
//     distance over the chord's midpoint and the faces' vertex centroids), or within
//     max_surface_distance_rel_diag of M;
//   - no boundary vertex and no feature corner changes its valence, and no vertex drops below 3.
// Candidates are applied best first (largest cost drop, then smallest Σ(θ − 90°)² over the new
// geometric corners), with disjoint polygons per pass; passes repeat until nothing changes.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/t_vertices.h"

namespace qc {

struct EdgeRotationOptions {
  CornerOptions corners;              // flat and non-convex corners (degrees)
  double max_corner_dev_deg = 85.0;   // new faces with four geometric corners: each within this of 90°
  /// New faces farther from M than the old ones are accepted up to this fraction of M's
  /// bounding-box diagonal (see the header comment; 0 = no distance test).
  double max_surface_distance_rel_diag = 0.0005;
  int max_passes = 8;
};

struct EdgeRotationStats {
  int rotations = 0;                        // chords replaced
  int passes = 0;
  int cost_before = 0, cost_after = 0;      // Σ |valence − 4| over interior non-T vertices
};

/// Rotates edges while that lowers the irregular-vertex cost (see the header comment).
EdgeRotationStats rotate_edges(PolyMesh& cage, const SurfaceIndex& M, const EdgeRotationOptions& options = {});

/// Σ |valence − 4| over the interior vertices of `cage` that are not T-vertices (valence 3 with a
/// straight corner), the cost rotate_edges lowers.
int valence_cost(const PolyMesh& cage, const SurfaceIndex& M);

}  // namespace qc
