// Quad-only cages (`remesh --pure-quad`): one Catmull-Clark topology step, for users whose tools
// reject triangles and n-gons. Choices and measurements: docs/pure_quad.md.
//
// split_to_quads(cage, ref, options) replaces every face with n corners (T-vertex corners
// included) by n quads (corner, edge point, face point, edge point), the refinement topology of
// Catmull-Clark (paper §5). A pure-quad mesh cannot be had with fewer faces in general: a quad
// mesh of a disk has an even number of boundary vertices, and a T-face (a quad with a T-vertex on
// one side) has five.
//
// Positions are those of a cage, not of a smoothed surface (the paper leaves them open; the
// Catmull-Clark masks would shrink the cage and pull it off M):
//   - edge points are edge midpoints, projected onto M (onto the input feature curves when the
//     edge is a feature or boundary edge, so creases and boundaries keep their shape);
//   - face points are the centroid of the face's geometric corners (T corners skipped, as in the
//     T-vertex-aware rules of §5), projected onto M: its closest point, or on a thin part, where
//     M's normal there is against the cage's at the face's first corner (the other sheet of M is
//     nearer), the point a walk over M finds from that corner's sheet. closest_positions, when
//     given, receives every vertex's position with the closest points instead (for
//     undo_flipping_moves after a smoothing, fold_repair.h).
// Without ref the points are not projected.
//
// Properties: both halves of a split edge keep its prop::kFeatureEdge and prop::kCreaseSharpness;
// new inner edges get none. Edge points of feature edges are curve vertices (prop::kFeatureVertex
// = 1), other new vertices free; prop::kTVertex is cleared (no face has a T corner now: a former
// T-vertex is a flat corner of one quad). The cage is rebuilt, so handles change.
//
// Input: a PolyMesh cage (manifold, faces simple; std::runtime_error otherwise, nothing is
// dropped silently). Output: faces = Σ corners over the old faces; vertices = V + E + F.
#pragma once

#include "core/mesh_types.h"
#include "remesh/post/t_vertices.h"

#include <vector>

namespace qc {

class ReferenceSurface;

struct PureQuadOptions {
  CornerOptions corners;  // which corners are flat (T corners, skipped by the face points)
};

struct PureQuadStats {
  int faces_before = 0, faces_after = 0;
  int vertices_before = 0, vertices_after = 0;
  int non_quads_before = 0;  // faces with 3 or more than 4 corners before the split
  int sheet_points = 0;      // face points taken on their first corner's sheet of M (thin parts)
  double seconds = 0;
};

/// Faces split_to_quads would produce: the sum of the face valences.
long pure_quad_face_count(const PolyMesh& cage);

/// Splits every face into quads (see above). ref: the input surface for back-projection (nullptr:
/// none).
PureQuadStats split_to_quads(PolyMesh& cage, const ReferenceSurface* ref, const PureQuadOptions& options = {},
                             std::vector<Vec3d>* closest_positions = nullptr);

}  // namespace qc
