// Quad extraction (Lai, Kobbelt & Hu 2010, §3.4): after the incremental alignment (§4), the
// badly aligned edges of M' (the diagonals) are removed so that pairs of triangles become quads.
//
// extract_quads(Mp, deviation, options) -> {PolyMesh cage, MeshTags creases, stats}
//   Mp          aligned triangle mesh (remesh/alignment.h); may carry prop::kFeatureEdge,
//               prop::kFeatureVertex and prop::kSurfaceLocation (copied to the cage).
//   deviation   per edge index of Mp: angle (radians, [0, π/4]) between the edge and the nearest
//               axis of the frame at its midpoint (qc::edge_deviations), -1 for deleted edges.
//
// Choices (the paper only says "removing the badly aligned edges"):
//   - An edge is a diagonal when its deviation exceeds diagonal_min_deg (default 25°: aligned edges
//     sit near 0°, diagonals of aligned quads near 45°). Feature and boundary edges are never
//     removed.
//   - Pass 1 is a greedy maximum-weight matching: candidate pairs are ranked by the merged quad's
//     largest |corner - 90°| plus 0.5 * (45° - deviation), best first. It merges two triangles into a quad; the
//     quad must be a valid face: four distinct vertices, every corner (measured in the plane of
//     the summed triangle normals) below max_corner_deg, the two triangles folded by less than
//     max_fold_deg, and no interior vertex left with valence below 3 (valence-2 vertices have no
//     proper limit in Catmull-Clark, see docs/stack.md).
//   - Augmenting paths (augment_max_corner_dev_deg > 0): the triangles pass 1 left single are
//     re-paired along the shortest alternating path to another single triangle, using only quads
//     whose corners are all within that of 90° and removing only edges that deviate at least
//     augment_min_deviation_deg from the field (see quad_extraction.cpp). Measured on the
//     generated torus / revolution / ellipsoid (~900 faces, no post-processing): quads 80/82/85%
//     without, 83/86/87% at 45°, 94/95/94% at 60° but with alignment error 6-9° instead of 5-6°.
//   - Pass 2 (T-vertices): a remaining triangle is merged across a diagonal with an adjacent quad
//     when the result is a pentagon with exactly one corner near π (a T-vertex, corner above
//     t_vertex_min_deg), all corners below 180° + t_vertex_slack_deg.
//   - Pass 3 (T-quad absorption, absorb_max_corner_dev_deg > 0): a triangle still single is
//     merged with one or two neighbouring faces when the result is a quad with T-vertices:
//     exactly four corners within absorb_max_corner_dev_deg of 90°, every other corner flat
//     (absorb_flat_min_deg = the metrics' T-vertex angle .. 180° + t_vertex_slack_deg) at an
//     interior vertex left with three edges, at most absorb_max_sides corners. Its main case is the
//     wedge where a column of quads ends (§3.4.2, Fig. 1): the triangle from one vertex of the
//     narrower row to two of the wider one, both sides ~20° off the field, and the two cells beside
//     it form a rectangle with three T-vertices. The pipeline uses it only without
//     post-processing (remesh/pipeline.cpp). Generated torus / revolution / ellipsoid (~900
//     faces, no post-processing): quads incl. T-quads 93.9/94.5/92.3% -> 98.3/98.1/97.3%, plain
//     quads 85.6/88.9/85.1% -> 85.3/86.5/83.4%, alignment error 3.86/3.53/4.68° -> 3.36/3.04/4.20°.
//   - Interior feature edges become creases (MeshTags::creases and prop::kCreaseSharpness on the
//     cage) with sharpness crease_sharpness (10 = infinitely sharp in OpenSubdiv). Boundary
//     edges are not tagged: boundary interpolation handles them.
// Output vertex i is the i-th non-deleted vertex of Mp; faces are ordered by their first triangle.
#pragma once

#include "core/mesh_types.h"
#include "core/raw_mesh.h"

#include <vector>

namespace qc {

struct QuadExtractionOptions {
  double diagonal_min_deg = 25.0;     // deviation above which an edge is a diagonal (degrees)
  double max_corner_deg = 170.0;      // quads: every corner below this (degrees)
  double max_fold_deg = 60.0;         // quads: dihedral between the two triangles below this
  double augment_max_corner_dev_deg = 45.0;  // augmenting paths: quads with corners within this
                                             // of 90° (0 = off), see the choices above
  double augment_min_deviation_deg = 15.0;   // augmenting paths never remove edges aligned better
  bool t_vertex_pentagons = true;     // pass 2
  double t_vertex_min_deg = 150.0;    // pass 2: the T-corner is above this
  double t_vertex_slack_deg = 10.0;   // pass 2: corners may exceed 180° by this much
  double crease_sharpness = 10.0;     // sharpness written for interior feature edges
  double absorb_max_corner_dev_deg = 35.0; // pass 3: T-quad absorption of single triangles,
                                           // real corners within this of 90° (0 = off)
  double absorb_flat_min_deg = 160.0;      // pass 3: a T-corner is at least this (metrics' T-vertex)
  int absorb_max_sides = 8;                // pass 3: merged faces up to this many corners
};

struct QuadExtractionStats {
  int triangles_in = 0;
  int diagonals = 0;          // edges classified as diagonals
  int removed = 0;            // diagonals removed
  int faces = 0, quads = 0, triangles = 0, pentagons = 0, other = 0;
  int creases = 0;
  int absorbed = 0;           // pass 3: triangles merged into quads with T-vertices
  double quad_share = 0;      // quads / faces
  double seconds = 0;
};

struct QuadExtractionResult {
  PolyMesh mesh;
  MeshTags tags;
  QuadExtractionStats stats;
};

QuadExtractionResult extract_quads(const TriMesh& Mp, const std::vector<double>& deviation,
                                   const QuadExtractionOptions& options = {});

}  // namespace qc
