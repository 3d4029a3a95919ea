// Diagonal collapse (Tarini et al. 2010, "Practical quad mesh simplification", §4: the diagonal
// collapse, as the clean-up of a quad-dominant cage; choices and measurements:
// docs/smoothing.md "Diagonal collapse"): fewer irregular vertices by merging the two opposite
// corners A, C of a quad into one vertex. The quad disappears; the merged vertex has valence
// v(A) + v(C) − 2, the quad's other corners B, D lose one edge each. So a quad with two
// valence-3 corners opposite each other (the rhombus a 3-5 pair leaves) becomes regular at the
// merge, and valence-5 vertices at B and D become regular too.
//
// collapse_diagonals(cage, M, options) -> DiagonalCollapseStats
//   cage  quad-dominant PolyMesh whose vertices lie on M; changed in place and garbage-collected.
//         One face and one vertex fewer per collapse; the merged vertex is C, placed at the
//         closest point of M to the midpoint of AC.
//   M     SurfaceIndex of the input surface: tangent-plane normals and the fidelity test.
// Cost of a vertex: |valence − 4| at interior vertices, 0 at T-vertices (the irregular-vertex
// measure `quadcage stats` counts; irregularity_cost in cage_geometry.h). A collapse is made when:
//   - A and C are interior vertices off the features and not T-vertices, B and D interior
//     vertices of valence >= 4 (they keep >= 3) that are no feature corner or junction;
//   - A and C share no neighbour but B and D, and no edge (the merged vertex's faces are simple);
//   - the summed cost over A, B, C, D drops, and no more faces around them are defects (faces
//     `stats` does not count as geometric quads);
//   - every corner of the merged vertex's faces is convex, no such face turns against M, and each
//     lies no farther from M than max(max_surface_distance_rel_diag · diagonal, the farthest of
//     the faces it replaces).
// The smoothing after it (orthogonalize_cage) shapes the merged vertex's faces. Candidates are
// taken largest cost drop first, then the shortest diagonal relative to the other; disjoint
// neighbourhoods per pass; passes repeat until nothing changes.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/cage_geometry.h"

#include <functional>

namespace qc {

struct DiagonalCollapseOptions {
  CornerOptions corners;  // non-convex corners (degrees)
  /// The merged vertex's faces may be this fraction of M's bounding-box diagonal from M when the
  /// faces they replace are nearer (0 = no more than those).
  double max_surface_distance_rel_diag = 0.0025;
  int max_passes = 4;
};

struct DiagonalCollapseStats {
  int collapses = 0;
  int passes = 0;
  int cost_before = 0, cost_after = 0;  // Σ irregularity_cost over the vertices
  int faces_before = 0, faces_after = 0;
};

/// One diagonal collapse of quad `quad`: its corner a merges into the opposite corner c, placed at
/// `position`, when a and c share no neighbour but the quad's other two corners, no edge and no
/// other face; `keep()` then judges the cage (c's faces in place, normals not refreshed) and on
/// false everything is restored. Returns whether the collapse was kept (a deleted, no garbage
/// collection). Used by the fold repair for a flipped quad between two opposite corners.
bool collapse_quad_diagonal(PolyMesh& cage, FaceHandle quad, VertexHandle a, const Vec3d& position,
                            const std::function<bool()>& keep);

/// Collapses quad diagonals for fewer irregular vertices (see the header comment).
DiagonalCollapseStats collapse_diagonals(PolyMesh& cage, const SurfaceIndex& M,
                                         const DiagonalCollapseOptions& options = {});

}  // namespace qc
