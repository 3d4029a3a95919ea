// Post-processing: the structural and the smoothing phases in their order (postprocess.h).
#include "remesh/post/postprocess.h"

#include "core/geometry.h"
#include "core/progress.h"
#include "core/stopwatch.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <unordered_map>

namespace qc {

namespace {
int count_quads(const PolyMesh& m) {
  int n = 0;
  for (auto f : m.faces()) n += m.valence(f) == 4 ? 1 : 0;
  return n;
}

// Which vertices the fidelity refinement and the triangle absorption changed: they add vertices
// and replace faces but move no vertex, so a vertex is known by its position, and its ring by a
// hash of its neighbours' positions (order-free). Vertices sharing a position read as changed.
using PositionKey = std::array<double, 3>;
struct PositionHash {
  std::size_t operator()(const PositionKey& k) const {
    std::size_t h = 1469598103934665603ull;
    for (double x : k) h = (h ^ std::hash<double>()(x)) * 1099511628211ull;
    return h;
  }
};
using RingHashes = std::unordered_map<PositionKey, std::size_t, PositionHash>;
PositionKey key_of(const Vec3d& p) { return {p[0], p[1], p[2]}; }

std::size_t ring_hash(const PolyMesh& m, VertexHandle v) {
  std::vector<std::size_t> hs;
  for (auto u : m.vv_range(v)) hs.push_back(PositionHash()(key_of(m.point(u))));
  std::sort(hs.begin(), hs.end());
  std::size_t h = hs.size() + 1;  // never 0: 0 marks a shared position
  for (std::size_t x : hs) h = (h ^ x) * 1099511628211ull;
  return h == 0 ? 1 : h;
}

RingHashes ring_hashes(const PolyMesh& m) {
  RingHashes map;
  for (auto v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    auto [it, fresh] = map.emplace(key_of(m.point(v)), ring_hash(m, v));
    if (!fresh) it->second = 0;
  }
  return map;
}

// Per vertex index: 1 for a vertex that is new since `before` or whose ring changed.
std::vector<char> changed_since(const PolyMesh& m, const RingHashes& before) {
  std::vector<char> mark(m.n_vertices(), 0);
  for (auto v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    const auto it = before.find(key_of(m.point(v)));
    mark[static_cast<std::size_t>(v.idx())] = it == before.end() || it->second != ring_hash(m, v);
  }
  return mark;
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
  DefectPairingOptions po = options.pairing_options;
  po.threads = options.threads;
  return timed(seconds, [&] { return pair_defects(cage, M, po); });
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

namespace {
// The orthogonalization (on the vertices `movable` marks, all free ones when nullptr), timed into
// st.seconds_orthogonalize; the moves that flip a face are put back.
OrthogonalizeStats run_orthogonalize(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                                     const std::vector<char>* movable, SmoothingStats& st) {
  OrthogonalizeOptions oo = options.orthogonalize_options;
  oo.threads = options.threads;
  oo.movable = movable;
  const std::vector<Vec3d> before = vertex_positions(cage);
  double seconds = 0;
  const OrthogonalizeStats os = timed_phase(oo, options.corners, &seconds,
                                            [&](const OrthogonalizeOptions& o) { return orthogonalize_cage(cage, M, o); });
  st.seconds_orthogonalize += seconds;
  st.restored += undo_flipping_moves(cage, M, before);
  return os;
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
  if (options.orthogonalize) st.orthogonalize = run_orthogonalize(cage, M, options, nullptr, st);
  progress_advance(progress);
  const bool refine = options.refine && (options.relax || options.orthogonalize);
  const bool again = refine && options.orthogonalize && options.orthogonalize_refined;
  RingHashes rings;
  if (again) rings = ring_hashes(cage);
  if (refine) {
    FidelityOptions fo = options.fidelity_options;
    fo.threads = options.threads;
    st.fidelity = timed_phase(fo, options.corners, &st.seconds_fidelity,
                              [&](const FidelityOptions& o) { return refine_far_faces(cage, M, o); });
  }
  if (options.dissolve_slivers) run_absorption(cage, options, st);
  if (again) {
    const std::vector<char> changed = changed_since(cage, rings);
    st.reorthogonalized = static_cast<int>(std::count(changed.begin(), changed.end(), 1));
    if (st.reorthogonalized > 0) run_orthogonalize(cage, M, options, &changed, st);
  }
  if (options.repair_folds) st.folds = run_folds(cage, M, options, &st.seconds_folds);
  progress_advance(progress);
  st.t_vertices_after = tag_t_vertices(cage, &M, options.corners);
  st.faces_after = static_cast<int>(cage.n_faces());
  st.quads_after = count_quads(cage);
  st.seconds_total = seconds_since(t_all);
  return st;
}

}  // namespace qc
