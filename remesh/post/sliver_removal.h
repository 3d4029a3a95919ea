// Sliver removal (ours; a clean-up before the final relaxation of §3.4.2): quad extraction (§3.4)
// and the structural post-processing phases leave a few near-degenerate triangles whose three
// vertices are almost collinear, where a vertex slid onto the edge between two others during the
// alignment (§4.3). Such a triangle is a fold waiting to happen: its normal is ill-defined, so
// `quadcage stats` often counts it as flipped, and the smoothing phases judge its corners in the
// tangent plane as e.g. 358° / 1° / 171°. Measured at Table-1 sizes: 1–4 per model.
//
// dissolve_slivers(cage, options) -> SliverStats
//   cage   quad-dominant PolyMesh (post-processing input, postprocess.h). Only its connectivity
//          changes: no vertex moves, so no surface is needed.
//
// A sliver is a triangle whose largest corner, measured in 3D between its edges (tangent-plane
// angles are unreliable on exactly these faces), is at least min_corner_deg. Its long edge (the
// one opposite that corner) is removed, merging the sliver into the face across it: the obtuse
// vertex becomes a flat corner of that face, i.e. a T-vertex on its side (§3.4.2), and no vertex
// moves. A triangle next to a quad becomes a T-quad. The edge is kept when it is a boundary or a
// tagged feature edge, when the face across already holds the obtuse vertex, when one of its end
// vertices would drop below valence 3 (2 on the boundary), or when the merged face would have
// more than max_merged_vertices vertices. Garbage-collects the cage when something was removed.
#pragma once

#include "core/mesh_types.h"

namespace qc {

struct SliverOptions {
  double min_corner_deg = 150.0;  // a triangle with a 3D corner at least this is a sliver
  int max_merged_vertices = 8;    // the merged face may have at most this many vertices
};

struct SliverStats {
  int slivers = 0;    // triangles found with a corner >= min_corner_deg
  int dissolved = 0;  // of which merged into their neighbour
};

/// Merges near-collinear triangles into the face across their long edge (see the header comment).
SliverStats dissolve_slivers(PolyMesh& cage, const SliverOptions& options = {});

}  // namespace qc
