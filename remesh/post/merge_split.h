// Merging and splitting of cage faces (paper §3.4.1), the first structural phases of
// post-processing: a common edge is removed when the merged face is more rectangular, and faces
// with non-convex corners are split along their most rectangular chord. Corners and features as
// in cage_geometry.h; both phases back-project new vertices onto M and garbage-collect.
#pragma once

#include "remesh/post/cage_geometry.h"

namespace qc {

/// Rectangularity of a face (§3.4.1): non-convex corners (should be 0), |4 - quasi-perpendicular
/// corners| (should be 0) and corners that are neither perpendicular nor flat (should be 0).
/// Flat corners (T-vertices) are not penalised. Smaller is better, compared lexicographically.
struct FaceQuality {
  int nonconvex = 0;
  int perpendicular_defect = 0;
  int other = 0;
  bool better_than(const FaceQuality& q) const;
  int penalty() const { return 100 * nonconvex + 10 * perpendicular_defect + other; }
};

FaceQuality face_quality(const CageGeometry& geo, FaceHandle f, const CornerOptions& options);

struct MergeOptions {
  CornerOptions corners;
  int max_face_vertices = 12;   // never create a face with more vertices than this
  bool dissolve_valence2 = true;  // dissolve flat valence-2 vertices left behind by merges
  /// Ours: a merge is refused when the merged face's vertex centroid is farther from M than this
  /// fraction of M's bounding-box diagonal (merged faces across fillets make most of the cage's
  /// Hausdorff distance; docs/postprocess.md, "Merging and splitting"). 0 = no test.
  double max_surface_distance_rel_diag = 0.0025;
  /// Second stage (ours, §5 "heuristic rules"): merge two triangles into a convex quad whose corners
  /// are all below max_pair_corner_deg even when rectangularity does not improve.
  bool merge_triangle_pairs = true;
  double max_pair_corner_deg = 150.0;
  double max_pair_fold_deg = 30.0;  // ... and whose triangle normals differ by less than this
};

struct MergeStats {
  int merges = 0;               // paper rule (§3.4.1)
  int pair_merges = 0;          // triangle pairs merged by the second stage
  int passes = 0;
  int dissolved = 0;            // valence-2 vertices dissolved
};

/// Merging phase (§3.4.1): greedily (largest penalty decrease first, ties by edge index) removes
/// the common edge of two faces when the merged face's quality is strictly better than the worse
/// face's and not worse than the better face's ("superior to the quality of the two faces").
/// Never across a feature / boundary edge, never when the two faces share more than that edge
/// (the result would not be simple) or an endpoint has valence < 3.
MergeStats merge_faces(PolyMesh& cage, const SurfaceIndex& M, const MergeOptions& options = {});

struct FaceSplitOptions {
  CornerOptions corners;
  /// A split ray that hits an edge within snap_fraction × edge length of an endpoint ends at that
  /// vertex instead of creating a new one.
  double snap_fraction = 0.2;
  int max_splits_per_face = 8;
};

struct FaceSplitStats {
  int splits = 0;
  int vertices_added = 0;        // new vertices on edges (they become T-vertices of the neighbour)
  int nonconvex_before = 0, nonconvex_after = 0;  // non-convex corners over the cage
};

/// Splitting phase (§3.4.1): removes non-convex corners by splitting each non-convex face along the
/// most rectangular chord from its reflex vertex: candidates are the diagonals to the face's other
/// vertices and the continuations of the two edges at the reflex vertex (ending on an opposite edge,
/// where a vertex is inserted), scored by the quality of the two parts. An L-shaped hexagon becomes
/// two rectangles.
FaceSplitStats split_nonconvex_faces(PolyMesh& cage, const SurfaceIndex& M, const FaceSplitOptions& options = {});

}  // namespace qc
