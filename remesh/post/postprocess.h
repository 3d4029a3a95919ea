// Post-processing of the raw quad-dominant cage (paper §3.4.1, §3.4.2), in two groups of phases
// that the pipeline (pipeline.cpp) calls separately.
//
// Input: the cage from quad extraction (a PolyMesh whose vertices lie on the input surface M),
// M's SurfaceIndex for back-projection and tangent-plane normals, optional feature tags on the cage
// (prop::kFeatureEdge / prop::kCreaseSharpness, boundary edges are always features; see
// cage_geometry.h).
//
// Structural phases (postprocess_structure), on every run of the pipeline's resolution control:
//   merge_faces, split_nonconvex_faces  (§3.4.1, merge_split.h)
//   extend_t_vertex_sequences, remove_short_sequences  (§3.4.2, t_vertices.h)
//   pair_defects        (ours, defect_pairing.h) re-quadrangulate small regions around non-quad faces
//   adjust_face_count   (ours, face_count.h) insert / remove edge sequences toward target_faces
//   dissolve_slivers    (ours, sliver_removal.h) merge near-collinear triangles into a neighbour
//   repair_folds        (ours, fold_repair.h) merge or move faces flipped against M
// Smoothing phases (postprocess_smoothing), once on the final cage:
//   dissolve_slivers, relax_cage (§3.4.2, relaxation.h), pair_defects, rotate_edges (ours,
//   edge_rotation.h), collapse_diagonals (ours, diagonal_collapse.h), orthogonalize_cage (ours, relaxation.h), refine_far_faces (ours,
//   fidelity.h), absorb_triangles (ours, sliver_removal.h), orthogonalize_cage again on the
//   vertices those two added or re-connected, repair_folds; after the relaxation and after each
//   orthogonalization, undo_flipping_moves (fold_repair.h) puts back the vertices of faces the
//   phase flipped against M.
// Both end with tag_t_vertices (prop::kTVertex for subdiv/). Every phase is a public function;
// each keeps the mesh manifold, keeps faces simple, never removes or crosses a feature edge, and
// garbage-collects before returning (handles are renumbered). docs/postprocess.md gives the
// order's reasons.
#pragma once

#include "core/mesh_types.h"
#include "core/surface_index.h"
#include "remesh/post/cage_geometry.h"
#include "remesh/post/defect_pairing.h"
#include "remesh/post/diagonal_collapse.h"
#include "remesh/post/edge_rotation.h"
#include "remesh/post/face_count.h"
#include "remesh/post/fidelity.h"
#include "remesh/post/fold_repair.h"
#include "remesh/post/merge_split.h"
#include "remesh/post/relaxation.h"
#include "remesh/post/sliver_removal.h"
#include "remesh/post/t_vertices.h"

namespace qc {

class Progress;

struct PostprocessOptions {
  CornerOptions corners;        // shared corner thresholds (degrees), copied into every phase
  // Structural phases (postprocess_structure).
  bool merge = true;            // §3.4.1 merging
  bool split = true;            // §3.4.1 splitting
  bool extend_t_vertices = true;  // §3.4.2 extension (increases the face count, §5)
  bool remove_sequences = true;   // §3.4.2 removal
  // Smoothing phases (postprocess_smoothing).
  bool relax = true;            // §3.4.2 final relaxation
  bool rotate_edges = true;     // ours: chords re-chosen for fewer irregular vertices (edge_rotation.h)
  bool collapse_diagonals = true;  // ours: quad diagonals merged for fewer irregular vertices (diagonal_collapse.h)
  bool orthogonalize = true;    // ours: corner angles toward π/2 after the relaxation (relaxation.h)
  bool refine = true;           // ours: refine_far_faces after the orthogonalization (when relax or orthogonalize run)
  /// ours: after the refinement and the triangle absorption, the orthogonalization again on the
  /// vertices they added or whose ring they changed (the rest keep their positions)
  bool orthogonalize_refined = true;
  // Clean-up phases run by both functions.
  bool pair_defects = true;     // ours: defect pairing (defect_pairing.h)
  bool dissolve_slivers = true; // ours: near-collinear triangles merged into a neighbour (sliver_removal.h)
  bool repair_folds = true;     // ours: faces flipped against M merged or moved (fold_repair.h)
  SliverOptions sliver_options;
  FoldRepairOptions fold_options;
  MergeOptions merge_options;
  FaceSplitOptions split_options;
  TExtendOptions extend_options;
  TRemoveOptions remove_options;
  DefectPairingOptions pairing_options;
  EdgeRotationOptions rotation_options;
  DiagonalCollapseOptions collapse_options;
  FidelityOptions fidelity_options;
  CageRelaxOptions relax_options;
  OrthogonalizeOptions orthogonalize_options;
  int target_faces = 0;         // 0 = off; otherwise adjust_face_count toward it (structural phases)
  AdjustOptions adjust_options;
  /// Worker threads of the phases that use them (0 = hardware), copied into every phase like
  /// `corners`: the relaxation, the edge rotation, the orthogonalization, the fidelity refinement
  /// and the fold repair. Results are the same for any count.
  int threads = 1;
};

/// Statistics of one postprocess_structure call.
struct StructureStats {
  int faces_before = 0, faces_after = 0;
  int quads_before = 0, quads_after = 0;        // faces with exactly 4 vertices
  int t_vertices_before = 0, t_vertices_after = 0;
  MergeStats merge;
  FaceSplitStats split;
  TExtendStats extend;
  TRemoveStats remove;
  DefectPairingStats pairing;
  AdjustStats adjust;
  SliverStats slivers;
  FoldRepairStats folds;
  double seconds_merge = 0, seconds_split = 0, seconds_extend = 0, seconds_remove = 0, seconds_pairing = 0,
         seconds_adjust = 0, seconds_slivers = 0, seconds_folds = 0, seconds_total = 0;
};

/// Statistics of one postprocess_smoothing call.
struct SmoothingStats {
  int faces_before = 0, faces_after = 0;
  int quads_after = 0;
  int t_vertices_after = 0;
  DefectPairingStats pairing;
  SliverStats slivers;
  CageRelaxStats relax;
  EdgeRotationStats rotation;
  DiagonalCollapseStats collapse;
  OrthogonalizeStats orthogonalize;
  FidelityStats fidelity;
  FoldRepairStats folds;
  int restored = 0;  // vertices the relaxation or the orthogonalization moved into a flipped face, put back
  int reorthogonalized = 0;  // vertices the refinement and absorption changed, orthogonalized again
  double seconds_pairing = 0, seconds_slivers = 0, seconds_relax = 0, seconds_rotation = 0, seconds_collapse = 0,
         seconds_orthogonalize = 0,
         seconds_fidelity = 0, seconds_folds = 0, seconds_total = 0;
};

/// The structural phases, each when its flag is set, in this order: merge_faces,
/// split_nonconvex_faces, extend_t_vertex_sequences, remove_short_sequences, pair_defects,
/// adjust_face_count (target_faces > 0), dissolve_slivers, repair_folds; then tag_t_vertices.
/// They change the connectivity and the face count; vertices stay on M.
StructureStats postprocess_structure(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options = {},
                                     Progress* progress = nullptr);

/// The smoothing phases, each when its flag is set, in this order: dissolve_slivers, relax_cage,
/// pair_defects (first instead when relax is off: it judges corner angles, nearly final after the
/// relaxation), rotate_edges, collapse_diagonals, orthogonalize_cage, refine_far_faces (when relax or orthogonalize),
/// absorb_triangles (with dissolve_slivers), orthogonalize_cage on the vertices those two changed
/// (orthogonalize_refined), repair_folds;
/// then tag_t_vertices. They move vertices on M; refinement and the clean-up phases add or
/// remove a few faces. Run once, on the final cage.
SmoothingStats postprocess_smoothing(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options = {},
                                     Progress* progress = nullptr);

}  // namespace qc
