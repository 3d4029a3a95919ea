// Fidelity refinement (ours): the Hausdorff distance of a cage to M is set by a few large faces
// on curved parts (a quad spanning a fillet is flat where M bends). refine_far_faces splits the
// faces farthest from M, a smoothing phase after the orthogonalization (postprocess.h).
#pragma once

#include "remesh/post/t_vertices.h"

namespace qc {

struct FidelityOptions {
  CornerOptions corners;
  /// A face is too far when one of its sample points (vertex centroid, edge midpoints, fan
  /// triangle centroids) is farther from M than this fraction of M's bounding-box diagonal.
  /// 0 = off.
  double max_distance_rel_diag = 0.004;
  int max_sequences = 200;         // edge sequences inserted at most
  double max_added_fraction = 0.03;  // faces added at most, as a fraction of the cage's faces
  int max_faces_per_sequence = 12; // faces one insertion may add (the split quad and its extension)
  TExtendOptions extend;           // how the two new T-vertices' sequences are extended
  /// Worker threads for the distance queries (0 = hardware); the result is the same for any count.
  int threads = 1;
};

struct FidelityStats {
  int faces_over_before = 0, faces_over_after = 0;  // faces beyond max_distance_rel_diag
  int sequences = 0, faces_added = 0;
  int undone = 0;        // insertions undone because they flipped a face
  int fans_rotated = 0;  // faces whose written start vertex was changed
  int faces_charged_from_reference = 0;  // faces closest to a point of M beyond the limit (first pass)
};

/// While a face is farther from M than max_distance_rel_diag × M's diagonal (sampled by fan_error in fidelity.cpp: centroid,
/// edge midpoints, fan centroids, and a barycentric grid on faces above half the limit), splits the
/// farthest one, faces flipped against M (flipped_against) first whatever their distance (§3.4.2
/// rules for the new T-vertices):
///   - a convex face with four geometric corners (a quad, or a T-face whose other corners are flat)
///     along its longer midline, between the middles of its two longer opposite sides; a flat
///     vertex within the middle 40% of a side ends the midline (it stops being a T-vertex), else a
///     new vertex does, projected onto M;
///   - a triangle into three quads around its projected centroid (Catmull-Clark style);
/// then extends the new T-vertices' edge sequences through regular quads, as adjust_face_count
/// inserts sequences. An insertion that adds a flipped face (normal against M's at the closest
/// point to its centroid, as `stats` counts them) is undone: on thin parts of M a projected
/// midpoint can land on the far side.
FidelityStats refine_far_faces(PolyMesh& cage, const SurfaceIndex& M, const FidelityOptions& options = {});

}  // namespace qc
