// Face-count control (ours): --target-faces N gives N ± 5% faces.
//
// The cage's face count is governed by the isotropic vertex count of the initial remesh (§5,
// Fig. 10: roughly one quad per vertex of M'). The pipeline (pipeline.h) therefore:
//   1. runs with isotropic vertices V0 = N / RemeshOptions::faces_per_isotropic_vertex and gets
//      F0 faces after the structural post-processing, whose adjust_face_count moves the count
//      toward N;
//   2. if the count is still off by more than RemeshOptions::rerun_tolerance (or the adjustment
//      changed it by more than rerun_adjusted_tolerance), re-runs isotropic remeshing once with
//      V1 = isotropic_vertices_for_target(V0, F0', N), F0' the count before the adjustment
//      (faces scale linearly with vertices);
//   3. adjust_face_count closes the remaining gap by inserting edge sequences (splitting the
//      largest quads along their long midline, extended through regular regions, §3.4.2) or
//      removing them (shortest T-vertex sequences first, then merging the smallest quad pairs),
//      limited to max_adjust_fraction of the faces.
#pragma once

#include "remesh/post/t_vertices.h"

namespace qc {

/// Isotropic vertex count to re-run with: V × target / faces (clamped to [V/8, 8V]).
long isotropic_vertices_for_target(long vertices_used, long faces_obtained, long target_faces);

struct AdjustOptions {
  CornerOptions corners;
  double tolerance = 0.05;          // stop once | faces - target | <= tolerance × target... 
  double aim = 0.01;                // ...but aim at | faces - target | <= aim × target
  double max_adjust_fraction = 0.25;  // never change the face count by more than this fraction
  /// 0 = off. Otherwise leave the cage unchanged when | faces - target | > skip_beyond × target:
  /// the pipeline's first run, which its resolution control re-runs anyway at that distance
  /// (RemeshOptions::rerun_adjusted_tolerance); large removals are slow.
  double skip_beyond = 0;
  TExtendOptions extend;            // how inserted sequences are extended
};

struct AdjustStats {
  int faces_before = 0, faces_after = 0, target = 0;
  int sequences_inserted = 0, sequences_removed = 0, pairs_merged = 0;
  bool within_tolerance = false;
  bool skipped = false;  // AdjustOptions::skip_beyond applied
};

/// Moves the face count toward target (see above). No-op when target <= 0.
AdjustStats adjust_face_count(PolyMesh& cage, const SurfaceIndex& M, int target, const AdjustOptions& options = {});

}  // namespace qc
