// Fold repair (ours; the last post-processing phase, after the fidelity refinement): where M is
// thin or sharply bent (an elephant's trunk tip and ear rims), a cage face can stand across the
// fold with all its vertices on M but its normal along or against M's. Such a face is *flipped*:
// its Newell normal is against the normal of M's triangle closest to its centroid
// (flipped_against in surface_index.h, the test `quadcage stats` counts by). Measurements:
// docs/smoothing.md.
//
// repair_folds(cage, M, options) -> FoldRepairStats
//   cage   quad-dominant PolyMesh, vertices on M (post-processing input, postprocess.h); changed
//          in place, garbage-collected when an edge was removed.
//   M      SurfaceIndex of the input surface (orientation reference and back-projection).
//
// For every flipped face, in face order, the first repair that leaves it unflipped wins:
//   1. Merge: remove one of its edges, so that the face merges with the neighbour across it (no
//      vertex moves). Only non-feature, non-boundary edges whose removal leaves a simple face of
//      at most max_merged_vertices vertices and both end vertices at valence >= 3 (2 on the
//      boundary). Of the merges whose face is not flipped, the one closest to a quad wins, then
//      the one whose normal agrees best with M's.
//   2. Move: a vertex of the face that is on no feature and no boundary goes to the projection
//      onto M of the mean of its neighbours (the relaxation of §3.4.2 for that one vertex); else
//      such vertices go to the closest point of the sheet of M that faces as the face does
//      (SurfaceIndex::closest_facing, within the face's longest edge; one, else all together: a
//      face across a part thinner than itself); else a vertex inside a feature or boundary curve
//      (no corner, two curve edges), then a kink or an end of one (one or two curve edges),
//      slides along the curve, half then a quarter of the way to a curve neighbour, projected
//      onto M. Each is kept when it strictly lowers the number of flipped faces around the moved
//      vertices and flips or degenerates none of them.
//   3. Collapse: an edge of the face (neither end a T-vertex) goes into its to-vertex: an edge
//      that is no feature with a free from-vertex, else a feature or boundary edge whose
//      from-vertex lies inside that curve (the curve loses a vertex and keeps its ends), else one
//      whose from-vertex is a kink or an end of the curve. Only when
//      OpenMesh allows it, a triangle beside the edge (which disappears) leaves its third corner
//      its minimum valence, and no face around the kept vertex is flipped or degenerate afterwards.
//   4. Untangle: the free vertices of the face and their free neighbours move together, Jacobi
//      steps (up to 10) toward the mean of each one's neighbours projected onto M, kept by the
//      test of step 2 after the first step that passes it: a face turned over with its ring.
//   5. Merge across a crease: step 1 with tagged feature edges allowed (never boundary edges),
//      where nothing above unflips the face: a crease shorter than the cage's faces loses an edge.
//   6. Diagonal collapse: a quad with two opposite free corners (no T-vertex) whose other two
//      corners have valence >= 4 loses one of the two into the other, placed at the closest point
//      of M to their midpoint (diagonal_collapse.h), when no face around it is then flipped or
//      degenerate: a quad between two valence-3 corners across a knot of singularities. Only
//      with options.diagonal_collapse; every other face keeps its corner count, so the all-quad
//      mesh may use it (after undo_flipping_moves, which needs the vertices' indices).
// Passes repeat until nothing changes or max_passes.
// undo_flipping_moves(cage, M, before): after a phase that only moved vertices (the all-quad
// mesh's orthogonalization), the vertices of faces it flipped go back where they were;
// undo_sagging_moves does the same for the faces it moved far off M.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

#include <vector>

namespace qc {

struct FoldRepairOptions {
  int max_merged_vertices = 6;  // a merge may create a face of at most this many vertices
  int max_passes = 3;           // repeat the sweep over the flipped faces at most this often
  bool collapse = true;         // step 3 (collapse an edge of the face)
  /// Step 6 (merge two opposite corners of a flipped quad): every other face keeps its corner
  /// count, so an all-quad mesh stays all-quad.
  bool diagonal_collapse = true;
  int threads = 1;              // worker threads for the flipped-face tests (0 = hardware); same result for any count
};

struct FoldRepairStats {
  int flipped_before = 0;  // flipped faces found in the first pass
  int merged = 0;          // repaired by removing an edge
  int moved = 0;           // repaired by moving a vertex
  int collapsed = 0;       // repaired by collapsing an edge
  int untangled = 0;       // repaired by relaxing the free vertices around the face (step 4)
  int merged_across_creases = 0;  // repaired by removing a crease edge (step 5)
  int diagonals = 0;       // repaired by a diagonal collapse (step 6)
  int flipped_after = 0;   // flipped faces left
};

/// Repairs faces that are flipped against M (see the header comment).
FoldRepairStats repair_folds(PolyMesh& cage, const SurfaceIndex& M, const FoldRepairOptions& options = {});

/// The faces of the cage flipped against M (the test above), in face order.
std::vector<FaceHandle> flipped_faces(const PolyMesh& cage, const SurfaceIndex& M, int threads = 1);

/// The faces of `faces` thinner than max_thinness (Newell area over squared diameter: 0.5 for a
/// square, 0.11 for a 1:9 strip, small for a folded face) lose their shortest edges, thinnest
/// first, until they are gone or no longer thin: an edge goes into its to-vertex when its
/// from-vertex is free (or inside a feature or boundary curve, along it), neither end is a
/// T-vertex and the collapse passes step 3's tests. Returns the collapses; garbage-collects when
/// there were any (face handles change).
int collapse_thin_faces(PolyMesh& cage, const SurfaceIndex& M, const std::vector<FaceHandle>& faces,
                        double max_thinness);

/// For a phase that moved vertices only: every face flipped against M now but not with the vertex
/// positions `before` (one per vertex, as they were) gets its vertices back there; repeated for
/// the faces that this flips, until none or max_passes. Returns the vertices put back. Keeps an
/// all-quad mesh all-quad (repair_folds' merges would not).
int undo_flipping_moves(PolyMesh& cage, const SurfaceIndex& M, const std::vector<Vec3d>& before, int max_passes = 8);

/// For a phase that moved vertices only: every face whose sag (the largest distance to M of its
/// edges' points at a quarter, half and three quarters and of its vertex centroid) is now beyond
/// max_distance (model units) and beyond max_growth × its sag with the positions `before` gets its
/// moved vertices back there; repeated for the faces this changes, until none or max_passes.
/// Returns the vertices put back. The all-quad mesh's orthogonalization stretches some quads
/// across a groove of M that the split had followed.
int undo_sagging_moves(PolyMesh& cage, const SurfaceIndex& M, const std::vector<Vec3d>& before, double max_distance,
                       double max_growth, int max_passes = 4);

}  // namespace qc
