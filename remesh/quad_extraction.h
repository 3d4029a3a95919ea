// Quad extraction (Lai, Kobbelt & Hu 2010, §3.4): after the incremental alignment (§4), the
// badly aligned edges of M' (the diagonals) are removed so that pairs of triangles become quads.
//
// extract_quads(Mp, deviation, options) -> {PolyMesh cage, MeshTags creases, stats}
//   Mp          aligned triangle mesh (remesh/alignment.h); may carry prop::kFeatureEdge,
//               prop::kFeatureVertex and prop::kSurfaceLocation (copied to the cage).
//   deviation   per edge index of Mp: angle (radians, [0, π/4]) between the edge and the nearest
//               axis of the frame at its midpoint (qc::edge_deviations), -1 for deleted edges.
// Output vertex i is the i-th used vertex of Mp; faces are ordered by their first triangle.
//
// Choices (the paper only says "removing the badly aligned edges"; docs/extraction.md has the
// evidence for each):
//   - A diagonal is an edge deviating more than diagonal_min_deg; feature and boundary edges
//     are never removed.
//   - Pass 1: greedy maximum-weight matching of triangle pairs across the diagonals, best quad
//     first (score: largest |corner - 90°| + 0.5 (45° - deviation)). A quad is valid with four
//     distinct vertices, every corner (in the plane of the summed normals) below max_corner_deg,
//     fold below max_fold_deg, and no interior vertex left below valence 3 (valence 2 has no
//     proper Catmull-Clark limit).
//   - Augmenting paths (augment_max_corner_dev_deg > 0): triangles left single are re-paired
//     along the shortest alternating path, through quads with every corner within that of 90°,
//     removing no edge that deviates less than augment_min_deviation_deg.
//   - Pass 2 (t_vertex_pentagons): triangle + quad -> pentagon with exactly one T-corner (above
//     t_vertex_min_deg), all corners below 180° + t_vertex_slack_deg.
//   - Pass 3 (absorb_max_corner_dev_deg > 0): a single triangle merges with one or two neighbours
//     into a quad with T-vertices (§3.4.2, Fig. 1): four corners within that of 90°, the others
//     flat (absorb_flat_min_deg .. 180° + t_vertex_slack_deg) at interior valence-3 vertices.
//   - Interior feature edges become creases (MeshTags::creases, prop::kCreaseSharpness) of
//     sharpness crease_sharpness (10 = infinitely sharp in OpenSubdiv); boundary edges are not
//     tagged (boundary interpolation handles them).
#pragma once

#include "core/constants.h"
#include "core/mesh_types.h"
#include "core/raw_mesh.h"

#include <vector>

namespace qc {

/// Pass 1: a quad corner must stay below this (degrees). Above kStraightCornerDeg: a quad with a
/// 160-170° corner still beats two triangles; at 170° the quad is nearly a triangle.
inline constexpr double kMaxQuadCornerDeg = 170.0;
/// Pass 2: the T-corner of a pentagon is above this (degrees). Below kStraightCornerDeg: pass 2
/// needs exactly one corner above it, so the lower bar also rejects a second near-straight corner.
inline constexpr double kPentagonTCornerDeg = 150.0;

struct QuadExtractionOptions {
  double diagonal_min_deg = kDiagonalDeviationDeg;  // deviation above which an edge is a diagonal
  double max_corner_deg = kMaxQuadCornerDeg;        // pass 1: every quad corner below this
  double max_fold_deg = 60.0;         // pass 1: dihedral between the two triangles below this
  double augment_max_corner_dev_deg = 45.0;  // augmenting paths: quads with corners within this
                                             // of 90° (0 = off)
  double augment_min_deviation_deg = 15.0;   // augmenting paths never remove edges aligned better
  bool t_vertex_pentagons = true;     // pass 2 on/off
  double t_vertex_min_deg = kPentagonTCornerDeg;  // pass 2: the T-corner is above this
  double t_vertex_slack_deg = 10.0;   // passes 2, 3: corners may exceed 180° by this much
  double crease_sharpness = 10.0;     // sharpness written for interior feature edges
  double absorb_max_corner_dev_deg = 35.0;  // pass 3: real corners within this of 90° (0 = off)
  double absorb_flat_min_deg = kStraightCornerDeg;  // pass 3: a T-corner is at least this
  int absorb_max_sides = 8;                 // pass 3: merged faces up to this many corners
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
