// Post-processing: the structural and the smoothing phases in their order (postprocess.h).
#include "remesh/post/postprocess.h"

#include "core/geometry.h"
#include "core/progress.h"
#include "core/stopwatch.h"

#include <chrono>

namespace qc {

namespace {
int count_quads(const PolyMesh& m) {
  int n = 0;
  for (auto f : m.faces()) n += m.valence(f) == 4 ? 1 : 0;
  return n;
}

}  // namespace

namespace {
using PhaseClock = std::chrono::steady_clock;
/// Runs phase(), timing it into *seconds; returns its statistics.
template <class Phase>
auto timed(double* seconds, Phase&& phase) {
  const auto t = PhaseClock::now();
  auto stats = phase();
  *seconds = seconds_since(t);
  return stats;
}

/// Runs phase(o) with o = `phase_options` given the shared corner thresholds, timed into *seconds.
template <class Options, class Phase>
auto timed_phase(Options o, const CornerOptions& corners, double* seconds, Phase&& phase) {
  o.corners = corners;
  return timed(seconds, [&] { return phase(o); });
}

DefectPairingStats run_pairing(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                               double* seconds) {
  return timed(seconds, [&] { return pair_defects(cage, M, options.pairing_options); });
}

// Slivers left by extraction and the structural phases, merged before the smoothing phases
// judge their corners (sliver_removal.h).
SliverStats run_slivers(PolyMesh& cage, const PostprocessOptions& options, double* seconds) {
  return timed(seconds, [&] { return dissolve_slivers(cage, options.sliver_options); });
}

// After the refinement: slivers once more, and triangles merged into a neighbour that becomes a
// geometric quad (sliver_removal.h); counted with the first sliver run's figures.
void run_absorption(PolyMesh& cage, const PostprocessOptions& options, SmoothingStats& st) {
  double seconds = 0;
  const SliverStats late = timed(&seconds, [&] { return absorb_triangles(cage, options.sliver_options); });
  st.slivers.slivers += late.slivers;
  st.slivers.dissolved += late.dissolved;
  st.slivers.absorbed += late.absorbed;
  st.seconds_slivers += seconds;
}

// Faces flipped against M, where it is thin or sharply bent (fold_repair.h).
FoldRepairStats run_folds(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                          double* seconds) {
  FoldRepairOptions fo = options.fold_options;
  fo.threads = options.threads;
  return timed(seconds, [&] { return repair_folds(cage, M, fo); });
}
}  // namespace

StructureStats postprocess_structure(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                                     Progress* progress) {
  const auto t_all = PhaseClock::now();
  StructureStats st;
  cage.garbage_collection();
  st.faces_before = static_cast<int>(cage.n_faces());
  st.quads_before = count_quads(cage);
  {
    CageGeometry geo(cage, &M);
    st.t_vertices_before = static_cast<int>(find_t_vertices(geo, options.corners).size());
  }
  progress_stage(progress, "postprocess", 6);
  if (options.merge)
    st.merge = timed_phase(options.merge_options, options.corners, &st.seconds_merge,
                           [&](const MergeOptions& o) { return merge_faces(cage, M, o); });
  progress_advance(progress);
  if (options.split)
    st.split = timed_phase(options.split_options, options.corners, &st.seconds_split,
                           [&](const FaceSplitOptions& o) { return split_nonconvex_faces(cage, M, o); });
  progress_advance(progress);
  if (options.extend_t_vertices)
    st.extend = timed_phase(options.extend_options, options.corners, &st.seconds_extend,
                            [&](const TExtendOptions& o) { return extend_t_vertex_sequences(cage, M, o); });
  progress_advance(progress);
  if (options.remove_sequences)
    st.remove = timed_phase(options.remove_options, options.corners, &st.seconds_remove,
                            [&](const TRemoveOptions& o) { return remove_short_sequences(cage, M, o); });
  if (options.pair_defects) st.pairing = run_pairing(cage, M, options, &st.seconds_pairing);
  progress_advance(progress);
  if (options.target_faces > 0) {
    AdjustOptions ao = options.adjust_options;
    ao.extend.corners = options.corners;
    st.adjust = timed_phase(ao, options.corners, &st.seconds_adjust, [&](const AdjustOptions& o) {
      return adjust_face_count(cage, M, options.target_faces, o);
    });
  }
  progress_advance(progress);
  if (options.dissolve_slivers) st.slivers = run_slivers(cage, options, &st.seconds_slivers);
  if (options.repair_folds) st.folds = run_folds(cage, M, options, &st.seconds_folds);
  progress_advance(progress);
  st.t_vertices_after = tag_t_vertices(cage, &M, options.corners);
  st.faces_after = static_cast<int>(cage.n_faces());
  st.quads_after = count_quads(cage);
  st.seconds_total = seconds_since(t_all);
  return st;
}

SmoothingStats postprocess_smoothing(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                                     Progress* progress) {
  const auto t_all = PhaseClock::now();
  SmoothingStats st;
  cage.garbage_collection();
  st.faces_before = static_cast<int>(cage.n_faces());
  progress_stage(progress, "postprocess", 2);
  // Defect pairing judges corner angles: after the relaxation when there is one (they are then
  // nearly final), else first.
  const bool pair_after_relax = options.relax;
  if (options.pair_defects && !pair_after_relax) st.pairing = run_pairing(cage, M, options, &st.seconds_pairing);
  if (options.dissolve_slivers) st.slivers = run_slivers(cage, options, &st.seconds_slivers);
  if (options.relax) {
    CageRelaxOptions ro = options.relax_options;
    ro.threads = options.threads;
    const std::vector<Vec3d> before = vertex_positions(cage);
    st.relax = timed_phase(ro, options.corners, &st.seconds_relax,
                           [&](const CageRelaxOptions& o) { return relax_cage(cage, M, o); });
    st.restored += undo_flipping_moves(cage, M, before);
  }
  if (options.pair_defects && pair_after_relax) st.pairing = run_pairing(cage, M, options, &st.seconds_pairing);
  if (options.rotate_edges) {
    EdgeRotationOptions eo = options.rotation_options;
    eo.threads = options.threads;
    st.rotation = timed_phase(eo, options.corners, &st.seconds_rotation,
                              [&](const EdgeRotationOptions& o) { return rotate_edges(cage, M, o); });
  }
  if (options.collapse_diagonals)
    st.collapse = timed_phase(options.collapse_options, options.corners, &st.seconds_collapse,
                              [&](const DiagonalCollapseOptions& o) { return collapse_diagonals(cage, M, o); });
  if (options.orthogonalize) {
    OrthogonalizeOptions oo = options.orthogonalize_options;
    oo.threads = options.threads;
    const std::vector<Vec3d> before = vertex_positions(cage);
    st.orthogonalize = timed_phase(oo, options.corners, &st.seconds_orthogonalize,
                                   [&](const OrthogonalizeOptions& o) { return orthogonalize_cage(cage, M, o); });
    st.restored += undo_flipping_moves(cage, M, before);
  }
  progress_advance(progress);
  if (options.refine && (options.relax || options.orthogonalize)) {
    FidelityOptions fo = options.fidelity_options;
    fo.threads = options.threads;
    st.fidelity = timed_phase(fo, options.corners, &st.seconds_fidelity,
                              [&](const FidelityOptions& o) { return refine_far_faces(cage, M, o); });
  }
  if (options.dissolve_slivers) run_absorption(cage, options, st);
  if (options.repair_folds) st.folds = run_folds(cage, M, options, &st.seconds_folds);
  progress_advance(progress);
  st.t_vertices_after = tag_t_vertices(cage, &M, options.corners);
  st.faces_after = static_cast<int>(cage.n_faces());
  st.quads_after = count_quads(cage);
  st.seconds_total = seconds_since(t_all);
  return st;
}

}  // namespace qc
