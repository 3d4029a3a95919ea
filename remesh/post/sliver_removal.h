// Sliver removal (ours; a clean-up before the smoothing phases, docs/smoothing.md): merges
// near-degenerate triangles, whose three vertices are almost collinear, into the face across
// their long edge. Quad extraction (§3.4) and the structural phases leave a few, where a vertex
// slid onto the edge between two others during the alignment (§4.3); their normal is ill-defined
// and their tangent-plane corners (e.g. 358° / 1° / 171°) mislead the later phases.
//
// dissolve_slivers(cage, options) -> SliverStats
//   cage   quad-dominant PolyMesh (post-processing input, postprocess.h). Only its connectivity
//          changes: no vertex moves, so no surface is needed. Garbage-collected when an edge was
//          removed.
//
// A sliver is a triangle whose largest corner, measured in 3D between its edges (tangent-plane
// angles are unreliable on exactly these faces), is at least min_corner_deg. Its long edge is
// removed: the obtuse vertex becomes a flat corner of the neighbour, i.e. a T-vertex on its side
// (§3.4.2); a triangle next to a quad becomes a T-quad. The edge is kept when it is a boundary or
// a tagged feature edge, when the face across already holds the obtuse vertex, when an end vertex
// would drop below valence 3 (2 on the boundary), or when the merged face would have more than
// max_merged_vertices vertices. One sweep in face order.
//
// absorb_triangles(cage, options) -> SliverStats: dissolve_slivers once more, then triangle
// absorption, a clean-up after the smoothing has moved the vertices (postprocess.h). A triangle
// merges into the face across one of its edges when the merge lowers the defects `quadcage stats`
// counts (AbsorbRule::FewerDefects): faces that are not geometric quads (a triangle; five or more
// listed corners of which not exactly four remain once the T-vertex corners are dropped:
// |θ − 180°| < 180° − kStraightCornerDeg at an interior vertex of valence 3) plus irregular
// interior vertices (valence != 4, T-vertices excepted), counted over the faces and vertices at
// the removed edge's two ends, the only vertices whose valence changes. So two triangles make a
// quad, a triangle and a quad make a T-quad, or a pentagon when that leaves two valence-5 vertices
// regular, and a valence-4 vertex left at valence 3 makes the face where its corner is straight
// a geometric quad. Every geometric corner of the merged face must be within
// absorb_max_corner_dev_deg of 90° (straight ones excepted: they are counted as defects). With
// AbsorbRule::GeometricQuad (the --pure-quad cage, whose split counts corners) the merged face
// must be a geometric quad and no interior vertex may become irregular. Corners are measured in
// the tangent plane of the cage's own normal (no surface, as `stats` measures them); at the
// edge's two ends the merged corner is the sum of the two faces'. Of a triangle's valid merges
// the largest drop wins, then the smallest Σ|θ − 90°|. Same edge conditions as for slivers. One
// sweep in face order. The cage is final there, so every merge of absorb_triangles (its sliver
// merges too) keeps the written surface: the merged face is written from the end of the edge
// whose fan is the triangle plus the fan the neighbour was written with (to_raw_mesh writes a
// face from the from-vertex of its halfedge handle); a merge for which no end gives that (a
// neighbour of five or more vertices written from elsewhere) is not made.
#pragma once

#include "core/mesh_types.h"

namespace qc {

/// What absorb_triangles' merges must achieve (see the header comment).
enum class AbsorbRule {
  FewerDefects,   // fewer defect faces plus irregular vertices around the merge
  GeometricQuad,  // the merged face a geometric quad, no vertex made irregular
};

struct SliverOptions {
  /// A triangle with a 3D corner at least this wide is a sliver. Below kStraightCornerDeg (160°,
  /// core/constants.h), which judges corners of faces that are kept: at 150° the other two corners
  /// sum to at most 30° (height at most 13% of the long edge), already too thin for a triangle.
  double min_corner_deg = 150.0;
  int max_merged_vertices = 8;    // the merged face may have at most this many vertices
  /// absorb_triangles: each geometric corner of the merged face within this of 90° (in (0, 90]).
  double absorb_max_corner_dev_deg = 60.0;
  AbsorbRule absorb_rule = AbsorbRule::FewerDefects;
};

struct SliverStats {
  int slivers = 0;    // triangles found with a corner >= min_corner_deg
  int dissolved = 0;  // of which merged into their neighbour
  int absorbed = 0;   // absorb_triangles: triangles merged into a neighbour
};

/// Merges near-collinear triangles into the face across their long edge (see the header comment).
SliverStats dissolve_slivers(PolyMesh& cage, const SliverOptions& options = {});

/// dissolve_slivers, then merges triangles into a neighbour that becomes a geometric quad (see the
/// header comment).
SliverStats absorb_triangles(PolyMesh& cage, const SliverOptions& options = {});

}  // namespace qc
