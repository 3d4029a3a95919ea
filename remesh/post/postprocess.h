// Post-processing of the raw quad-dominant cage (paper §3.4.1, §3.4.2) and face-count control.
//
// Input: the cage from quad extraction (a PolyMesh whose vertices lie on the input surface M),
// M's SurfaceIndex for back-projection and tangent-plane normals, optional feature tags on the cage
// (prop::kFeatureEdge / prop::kCreaseSharpness, boundary edges are always features; see
// t_vertices.h). Phases, in the order postprocess() runs them:
//   1. merge_faces            (§3.4.1) remove a common edge when the merged face is more rectangular
//   2. split_nonconvex_faces  (§3.4.1) split faces with non-convex corners, most rectangular split
//   3. extend_t_vertex_sequences (§3.4.2, t_vertices.h) extend T-vertex edge sequences
//   4. remove_short_sequences    (§3.4.2, t_vertices.h) remove too short / too close sequences
//   4b. pair_defects          (ours, defect_pairing.h) re-quadrangulate small regions around non-quad
//                             faces; when relax_cage runs it runs after it instead (as 6a)
//   5. adjust_face_count      (ours) insert / remove edge sequences toward options.target_faces
//   5b. dissolve_slivers      (ours, sliver_removal.h) merge near-collinear triangles into the face
//                             across their long edge
//   6. relax_cage             (§3.4.2, relaxation.h) relaxation with back-projection
//   6b. orthogonalize_cage    (ours, relaxation.h) corner angles toward π/2, back-projected
//   6c. refine_far_faces      (ours) split faces far from M along their midlines
//   6d. repair_folds          (ours, fold_repair.h) merge or move faces flipped against M
//   7. tag_t_vertices         writes prop::kTVertex for subdiv/
// Every phase is a public function; each keeps the mesh manifold, keeps faces simple, never removes
// or crosses a feature edge, and garbage-collects before returning (handles are renumbered).
#pragma once

#include "remesh/post/defect_pairing.h"
#include "remesh/post/fold_repair.h"
#include "core/mesh_types.h"
#include "remesh/post/relaxation.h"
#include "remesh/post/sliver_removal.h"
#include "core/surface_index.h"
#include "remesh/post/t_vertices.h"

namespace qc {

class Progress;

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
  /// fraction of M's bounding-box diagonal (merged faces across fillets made most of the cage's
  /// Hausdorff distance: rounded box 0.86% without merges, 1.55% with). 0 = no test.
  double max_surface_distance = 0.0025;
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

// ---------------------------------------------------------------------------------------------
// Face-count control (issue 6: --target-faces N gives N ± 5% faces).
//
// The cage's face count is governed by the isotropic vertex count of the initial remesh (§5,
// Fig. 10: roughly one quad per vertex of M'). The pipeline therefore:
//   1. runs with isotropic vertices V0 = N × options.faces_per_vertex_guess, gets F0 faces after
//      postprocess (with target_faces = 0);
//   2. if |F0 - N| > 5% N, re-runs isotropic remeshing with V1 = isotropic_vertices_for_target(V0, F0, N)
//      (faces scale linearly with vertices) — one re-run is normally enough, at most two;
//   3. calls postprocess with target_faces = N: adjust_face_count closes the remaining gap by
//      inserting edge sequences (splitting the largest quads along their long midline, extended
//      through regular regions) or removing them (shortest T-vertex sequences first, then merging
//      the smallest quad pairs), limited to options.max_adjust_fraction of the faces.

/// Isotropic vertex count to re-run with: V × target / faces (clamped to [V/8, 8V]).
long isotropic_vertices_for_target(long vertices_used, long faces_obtained, long target_faces);

struct AdjustOptions {
  CornerOptions corners;
  double tolerance = 0.05;          // stop once | faces - target | <= tolerance × target... 
  double aim = 0.01;                // ...but aim at | faces - target | <= aim × target
  double max_adjust_fraction = 0.25;  // never change the face count by more than this fraction
  /// 0 = off. Otherwise leave the cage unchanged when | faces - target | > skip_beyond × target:
  /// the pipeline's first run, which its resolution control re-runs anyway at that distance
  /// (RemeshOptions::rerun_adjusted_tolerance). Removing 2350 faces there took 48 s on igea.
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

// ---------------------------------------------------------------------------------------------
// Fidelity refinement (ours): the Hausdorff distance of a cage to M is set by a few large faces
// on curved parts (a quad spanning a fillet is flat where M bends).

struct FidelityOptions {
  CornerOptions corners;
  /// A face is too far when one of its sample points (vertex centroid, edge midpoints, fan
  /// triangle centroids) is farther from M than this fraction of M's bounding-box diagonal.
  /// 0 = off.
  double max_distance = 0.004;
  int max_sequences = 200;         // edge sequences inserted at most
  double max_added_fraction = 0.03;  // faces added at most, as a fraction of the cage's faces (2% until session 6: kitten ran out)
  int max_faces_per_sequence = 12; // faces one insertion may add (the split quad and its extension)
  TExtendOptions extend;           // how the two new T-vertices' sequences are extended
};

struct FidelityStats {
  int faces_over_before = 0, faces_over_after = 0;  // faces beyond max_distance
  int sequences = 0, faces_added = 0;
  int undone = 0;        // insertions undone because they flipped a face
  int fans_rotated = 0;  // faces whose written start vertex was changed
  int faces_charged_from_reference = 0;  // faces closest to a point of M beyond the limit (first pass)
};

/// While a face is farther from M than max_distance (sampled as face_surface_error does: centroid,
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

// ---------------------------------------------------------------------------------------------

struct PostprocessOptions {
  CornerOptions corners;        // shared corner thresholds (degrees), copied into every phase
  bool dissolve_slivers = true; // ours: near-collinear triangles merged before relaxing (sliver_removal.h)
  bool merge = true;            // §3.4.1 merging
  bool split = true;            // §3.4.1 splitting
  bool extend_t_vertices = true;  // §3.4.2 extension (increases the face count, §5)
  bool remove_sequences = true;   // §3.4.2 removal
  bool pair_defects = true;       // ours: defect pairing (defect_pairing.h), after relaxing if relax
  bool relax = true;            // §3.4.2 final relaxation
  bool orthogonalize = true;    // ours: corner angles toward π/2 after the relaxation (relaxation.h)
  bool refine = true;           // ours: refine_far_faces after the orthogonalization (when relax or orthogonalize run)
  bool repair_folds = true;     // ours: repair_folds last (fold_repair.h)
  SliverOptions sliver_options;
  FoldRepairOptions fold_options;
  MergeOptions merge_options;
  FaceSplitOptions split_options;
  TExtendOptions extend_options;
  TRemoveOptions remove_options;
  DefectPairingOptions pairing_options;
  FidelityOptions fidelity_options;
  CageRelaxOptions relax_options;
  OrthogonalizeOptions orthogonalize_options;
  int target_faces = 0;         // 0 = off; otherwise adjust_face_count toward it before relaxing
  AdjustOptions adjust_options;
  /// Worker threads of the phases that use them (0 = hardware), copied into every phase like
  /// `corners`: the orthogonalization. Results are the same for any count.
  int threads = 1;
};

struct PostprocessStats {
  int faces_before = 0, faces_after = 0;
  int quads_before = 0, quads_after = 0;        // faces with exactly 4 vertices
  int t_vertices_before = 0, t_vertices_after = 0;
  int merges = 0, splits = 0, t_extended = 0, t_met = 0, t_removed = 0, relax_iterations = 0;
  SliverStats slivers;
  MergeStats merge;
  FaceSplitStats split;
  TExtendStats extend;
  TRemoveStats remove;
  DefectPairingStats pairing;              // phase 4b (relax off)
  DefectPairingStats pairing_after_relax;  // phase 6a (relax on)
  AdjustStats adjust;
  CageRelaxStats relax;
  OrthogonalizeStats orthogonalize;
  FidelityStats fidelity;
  FoldRepairStats folds;
  double seconds_merge = 0, seconds_split = 0, seconds_extend = 0, seconds_remove = 0, seconds_pairing = 0,
         seconds_adjust = 0, seconds_slivers = 0, seconds_relax = 0, seconds_orthogonalize = 0, seconds_fidelity = 0,
         seconds_folds = 0, seconds_total = 0;
};

/// Runs all phases (see the header comment) on `cage` in place and tags T-vertices (prop::kTVertex).
PostprocessStats postprocess(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options = {},
                             Progress* progress = nullptr);

}  // namespace qc
