// Straightening of near-T corners (ours; the last step on a written cage, docs/smoothing.md):
// an interior valence-3 vertex whose largest corner in a face of five or more listed corners is a
// little short of straight (kStraightCornerDeg, 160°, the T-vertex test of `quadcage stats`) leaves
// that face with five geometric corners, a defect, though the post-processing treated it as a
// T-vertex (its flat tolerance is wider). The vertex slides toward the chord of its two neighbours
// in that face until the corner is min_corner_deg.
//
// straighten_t_corners(cage, M, options) -> TStraightenStats
//   cage  quad-dominant PolyMesh near M (after the vertex offset); positions change, the
//         connectivity does not.
//   M     SurfaceIndex of the input surface: a moved vertex slides along it, keeping its offset
//         from it (its distance to its closest point on M, as a vector).
// Candidates: interior vertices on no feature, of valence 3, with a corner in [min_start_deg,
// kStraightCornerDeg] in a face F that would be a geometric quad were that corner straight.
// Trial positions: the closest point on M to v + t (q − v) plus v's offset, t = 1/4, 1/2, 3/4, 1,
// q the point of the chord between v's neighbours in F nearest to v; the first whose corner (measured as `stats`
// measures it: tangent plane of the sum of the faces' Newell vectors) reaches min_corner_deg is
// kept when no face of v turns against M, the defects (faces that are not geometric quads, as
// `stats` counts them) among the faces of v and of its neighbours drop, and every geometric corner
// of v's faces stays within max_corner_dev_deg of 90° or no farther from it than before. A
// straightened vertex is tagged prop::kTVertex when the cage carries that property. One sweep in
// vertex order.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

namespace qc {

struct TStraightenOptions {
  double min_start_deg = 130.0;      // corners from this angle up to straight are candidates
  double min_corner_deg = 165.0;     // the corner a move must reach
  double max_corner_dev_deg = 45.0;  // geometric corners of v's faces afterwards (or no worse)
};

struct TStraightenStats {
  int candidates = 0;
  int straightened = 0;
};

/// Moves near-T vertices so that their corner is straight (see the header comment).
TStraightenStats straighten_t_corners(PolyMesh& cage, const SurfaceIndex& M, const TStraightenOptions& options = {});

}  // namespace qc
