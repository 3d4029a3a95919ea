// Edge rotation (ours, after the edge rotation of Tarini et al. 2010, "Practical quad mesh
// simplification", §4, extended to paths of three faces): fewer irregular vertices in a
// quad-dominant cage by re-splitting small face unions along other chords. Choices and
// measurements: docs/smoothing.md.
//
// rotate_edges(cage, M, options) -> EdgeRotationStats
//   cage  quad-dominant PolyMesh whose vertices lie on M; changed in place and garbage-collected.
//         Vertices never move and none are created or removed; the face count stays.
//   M     SurfaceIndex of the input surface: tangent-plane normals for the corner angles, and the
//         distance of the new faces to the surface.
// A region is two faces across an interior non-feature edge, or (max_region_faces = 3) three in a
// path through a middle face; its union is a simple polygon P of at most 12 vertices. Every other
// set of as many chords splits P into as many faces. Valence changes: the ends of the removed
// edges lose one, the ends of the chords gain one. The cost of a vertex is |valence − 4|, 0 for a
// T-vertex (valence 3 and a straight corner, kStraightCornerDeg: the rule `quadcage stats` counts
// by), so the summed cost over the vertices whose valence changes is the irregular-vertex measure
// the cage is judged by. A re-split is taken when it lowers that cost (or keeps it and has fewer
// defects, below) and:
//   - no more of the new faces are triangles than before (an all-quad cage stays all-quad);
//   - no more faces are defects (geometric corner count not 4) than before, counting the new
//     faces and the faces outside the region at a vertex whose valence changes (a T-vertex raised
//     to valence 4 turns its T-face into a pentagon), and no new corner is non-convex;
//   - every geometric corner of a new face with four of them is within max_corner_dev_deg of 90°;
//   - no chord is an edge elsewhere; the new faces lie no farther from M than the old ones in
//     both directions (faces to M, M to faces, by samples), or within max_surface_distance_rel_diag;
//   - no boundary vertex and no feature corner changes its valence, and no vertex drops below 3.
// A region with at least min_region_defects defect faces (a triangle beside a pentagon, the defects
// `quadcage stats` counts) may also be re-split when the cost does not rise and the defects drop:
// its gain is then the cost drop plus the defect drop. Candidates are applied best first (largest
// gain, then smallest Σ(θ − 90°)² over the new geometric corners), with disjoint neighbourhoods
// per pass; passes repeat until a pass lowers neither the summed cost nor any defect (re-splits
// whose claimed gains the measured cost did not show cycled), or max_passes.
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
  /// Regions of 2 faces (edge rotation) or also 3 in a path (two chords at once).
  int max_region_faces = 3;
  /// Regions with at least this many defect faces are also re-split for fewer defects at equal
  /// cost (see the header comment); 0 = cost only.
  int min_region_defects = 2;
  /// Worker threads for evaluating the regions (0 = hardware); the result is the same for any count.
  int threads = 1;
};

struct EdgeRotationStats {
  int rotations = 0;                        // regions re-split
  int passes = 0;
  int cost_before = 0, cost_after = 0;      // Σ |valence − 4| over interior non-T vertices
};

/// Rotates edges while that lowers the irregular-vertex cost (see the header comment).
EdgeRotationStats rotate_edges(PolyMesh& cage, const SurfaceIndex& M, const EdgeRotationOptions& options = {});

/// Σ |valence − 4| over the interior vertices of `cage` that are not T-vertices (valence 3 with a
/// straight corner), the cost rotate_edges lowers.
int valence_cost(const PolyMesh& cage, const SurfaceIndex& M);

}  // namespace qc
