// Vertex offset (ours): the cage's vertices moved off M along their normals so that the
// piecewise-flat cage straddles M instead of lying inside its convex parts. Choices and
// measurements: docs/postprocess.md.
//
// offset_vertices(cage, M, options) -> VertexOffsetStats
//   cage  PolyMesh whose vertices lie on M (the post-processed cage); positions change, the
//         connectivity does not.
//   M     SurfaceIndex of the input surface.
// A flat face spanning a curved part of M lies inside it by its sag s_f: the signed distance,
// along the face's normal, from its vertex centroid to the closest point of M (> 0 where M bulges
// out). Each free vertex (interior, on no feature curve or corner) moves along its normal (the sum
// of its faces' normals) by fraction × the mean sag of its faces: with fraction ½ a sphere's
// inscribed cage has equal errors at its vertices and its face centres, half the largest error
// of the cage on M. The move is clamped to max_move_rel_edge × the vertex's mean edge length;
// moves that would turn a face against its old normal, or against M (as `quadcage stats` counts
// flipped faces) where it was not, are undone. Vertex positions only, one
// Jacobi step (every sag from the input positions): the same result for any thread count.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

namespace qc {

struct VertexOffsetOptions {
  double fraction = 0.5;          // of the incident faces' mean sag, in [0, 1]
  double max_move_rel_edge = 0.25;  // largest move, a multiple of the vertex's mean edge length
  int threads = 1;                // worker threads of the distance queries (0 = hardware)
};

struct VertexOffsetStats {
  int moved = 0;                  // vertices moved
  int undone = 0;                 // moves undone (a face would turn over)
  double mean_move = 0, max_move = 0;  // model units, over the moved vertices
};

/// Moves the free vertices of `cage` off M (see the header comment).
VertexOffsetStats offset_vertices(PolyMesh& cage, const SurfaceIndex& M, const VertexOffsetOptions& options = {});

}  // namespace qc
