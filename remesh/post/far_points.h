// Reaching M's farthest points (ours): a cage vertex slides along M toward a point of M that lies
// far beyond the cage. Choices and measurements: docs/postprocess.md.
//
// reach_far_points(cage, M, options) -> FarPointStats
//   cage  PolyMesh whose vertices lie on M (the post-processed cage); positions change, the
//         connectivity does not. Faces are measured by their fans from the first vertex, as
//         `quadcage stats` measures the Hausdorff distance.
//   M     SurfaceIndex of the input surface; its vertices are the points of M that are sampled.
// On a coarse cage a thin or pointed part of M (an ear tip, a finger, a tail) can lie beyond the
// faces; it sets the two-sided Hausdorff distance, and no split of those faces reaches it (new
// vertices are projections of points of the cage onto M, not M's extreme points). M's vertices
// farther from the cage than the smaller of min_distance_rel_diag × M's diagonal and
// min_distance_rel_edge × the cage's median edge (a dense cage's misses are small against M but
// large against its faces), and than noise_sigmas × M's noise, are taken farthest first; for
// each, every free vertex (interior, on no feature, no T-vertex) of the cage face nearest to it
// tries positions on M a quarter, half, three quarters and all of the way toward it (each the
// closest point of M to the straight step). The position kept is the one with the smallest local
// distance, the larger of (a) the distance of the M vertices nearest to the vertex's faces or to
// their neighbours from those faces and (b) the distance of the vertex's faces from M (sampled as
// the fidelity refinement does), among the positions that bring the far point min_gain closer to
// the faces around the vertex, when it is below the local distance before,
// flips none of the vertex's faces against M, and leaves every corner of them within
// max_corner_dev_deg of 90° or no farther from it than before. The far M vertices around it are
// then measured again against the moved faces and queued again. A vertex moves once; at most
// max_moved_fraction of the cage's vertices move; the stage stops at the first far point it cannot
// reach (moves elsewhere would not lower the largest distance, only the corners). Serial except
// for the distance queries (threads); the result does not depend on the thread count.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"

namespace qc {

struct FarPointOptions {
  double min_distance_rel_diag = 0.004;  // points nearer than this (fraction of M's diagonal) are left alone
  double min_distance_rel_edge = 0.2;    // ... or than this multiple of the cage's median edge length
  /// M's noise (model units; the isotropic stage's surface_noise estimate, 0 on clean meshes):
  /// points nearer than noise_sigmas × noise are left alone too (on a scan they are noise).
  double noise = 0;
  double noise_sigmas = 5.0;
  double max_moved_fraction = 0.01;      // of the cage's vertices (at least one moves when any may)
  double min_gain = 0.1;                 // relative drop of the far point's distance a move must bring
  double max_corner_dev_deg = 60.0;      // corners of the moved vertex's faces (3D angles)
  int threads = 1;                       // worker threads of the distance queries (0 = hardware)
};

struct FarPointStats {
  int candidates = 0;             // M vertices beyond min_distance_rel_diag (first pass)
  int moved = 0;                  // cage vertices moved
  double largest_before = 0;      // largest distance of an M vertex from the cage, model units (0
                                  // when none is beyond min_distance_rel_diag)
  double largest_after = 0;       // the same after the moves
  double seconds = 0;
};

/// Moves free cage vertices toward the points of M farthest from the cage (see the header comment).
FarPointStats reach_far_points(PolyMesh& cage, const SurfaceIndex& M, const FarPointOptions& options = {});

}  // namespace qc
