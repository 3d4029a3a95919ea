// Fidelity refinement (ours): faces far from M split along their midlines or into quads.
#include "remesh/post/fidelity.h"

#include "core/errors.h"
#include "core/progress.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "remesh/post/sequence_insertion.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

namespace qc {

namespace {
/// True when each sample point of fan_error before the dense grid (the same points) lies within
/// `bound` of M: fan_error is then at most bound (up to rounding) and, for bound <= dense_above,
/// takes no grid samples. A within test stops at the first triangle near enough, much sooner than
/// an exact closest point; the first sample that is not within ends the test.
bool fan_within(const std::vector<Vec3d>& p, const SurfaceIndex& M, double bound, FaceHandle start) {
  const size_t k = p.size();
  Vec3d c(0, 0, 0);
  for (const auto& q : p) c += q;
  if (!M.within_from(c / static_cast<double>(k), bound, start)) return false;
  for (size_t i = 0; i < k; ++i)
    if (!M.within_from(0.5 * (p[i] + p[(i + 1) % k]), bound, start)) return false;
  for (size_t i = 1; i + 1 < k; ++i)
    if (!M.within_from((p[0] + p[i] + p[i + 1]) / 3.0, bound, start)) return false;
  return true;
}

}  // namespace

namespace {
/// A face charged from the reference side is split around the charging point when M reaches
/// this much farther from the face than the face's own samples are from M.
constexpr double kProtrusion = 1.1;
/// Bounds for within tests that stand for a distance comparison: a point within this fraction
/// of a distance is certainly nearer than the distance itself, whatever the rounding of the
/// squared distances the tests compare.
constexpr double kSmallBound = 1.0 - 1e-9;

/// One refine_far_faces call: the cage, its per-face errors and the split loop.
class FarFaceRefiner {
 public:
  FarFaceRefiner(PolyMesh& cage, const SurfaceIndex& M, const FidelityOptions& o, double limit)
      : cage_(cage), M_(M), o_(o), limit_(limit), threads_(resolve_threads(o.threads)), geo_(cage, &M) {
    ao_.corners = o.corners;
    ao_.extend = o.extend;
    ao_.extend.corners = o.corners;
  }

  // Per-face errors, computed once and then only for faces an insertion changed: every such face
  // holds a vertex of the split face or one the insertion created, or a neighbour of a created
  // vertex (vertices never move).
  void update_errors(const std::vector<int>& changed) {
    error_.resize(cage_.n_faces(), -1.0);
    flipped_.resize(cage_.n_faces(), 0);
    far_point_.resize(cage_.n_faces(), {false, Vec3d(0, 0, 0)});
    for (int fi : changed) {
      error_[fi] = -1.0;
      far_point_[fi].first = false;
      if (fi < static_cast<int>(tried_.size())) tried_[fi] = 0;  // a changed face may be split again
    }
    own_error_.resize(cage_.n_faces(), 0.0);
    std::vector<FaceHandle> todo;
    for (auto f : cage_.faces())
      if (error_[f.idx()] < 0) todo.push_back(f);
    // Each face reads the cage and M and writes its own entries: the same for any thread count.
    parallel_for(threads_, static_cast<int>(todo.size()), [&](int i) { measure(todo[i]); });
  }

  // A face's error and flipped flag. Only the exact error of a flipped face and whether the
  // error of another exceeds a quarter of the limit are ever read (farthest_face compares flipped
  // faces by error and others with the limit, rotate_fans skips faces within a quarter of it, a
  // charge from the reference side exceeds the limit, hence any such error, and 1.1 times it), so
  // a face that fan_within certifies within kSmallBound of a quarter of the limit keeps that
  // bound as its error, not the exact value.
  void measure(FaceHandle f) {
    const std::vector<Vec3d> p = face_polygon(cage_, f);
    const FaceHandle start = geo_.surface_face(f);
    const bool flipped = flipped_against(M_, p, start) == 1;
    const double small = kSmallBound * 0.25 * limit_;
    const double e = !flipped && fan_within(p, M_, small, start) ? small : fan_distance(p, M_, 0.5 * limit_, start);
    error_[f.idx()] = own_error_[f.idx()] = e;
    flipped_[f.idx()] = flipped ? 1 : 0;
  }

  int count_over() const {
    int n = 0;
    for (auto f : cage_.faces()) n += error_[f.idx()] > limit_ ? 1 : 0;
    return n;
  }

  void reset_tried() { std::fill(tried_.begin(), tried_.end(), 0); }

  // From the reference side: a point of M (vertex or face centroid) farther than the limit from
  // the cage's written fans lies where the cage cuts a part of M off; it charges the face closest
  // to it. Run once per pass (a changed face's charge is dropped with its old error).
  int charge_from_reference() {
    TriMesh soup;  // the fans as unconnected triangles, owner[t] = face
    std::vector<int> owner;
    for (auto f : cage_.faces()) {
      const std::vector<Vec3d> p = face_polygon(cage_, f);
      for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        soup.add_face(soup.add_vertex(p[0]), soup.add_vertex(p[i]), soup.add_vertex(p[i + 1]));
        owner.push_back(f.idx());
      }
    }
    int charged = 0;
    if (owner.empty()) return charged;
    const SurfaceIndex fans(soup);
    const TriMesh& m = M_.mesh();
    // The points: M's vertices, then its face centroids. Their closest points on the fans are
    // found in parallel (only for points not within kSmallBound of the limit of a fan: those
    // charge nothing) and charged in this order.
    std::vector<Vec3d> points;
    points.reserve(m.n_vertices() + m.n_faces());
    for (auto v : m.vertices()) points.push_back(m.point(v));
    for (auto f : m.faces()) {
      Vec3d c(0, 0, 0);
      for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;
      points.push_back(c);
    }
    std::vector<ClosestPoint> found(points.size());
    const double near = kSmallBound * limit_;
    // Queried in M's spatial order (SurfaceIndex::spatial_key of the point's face, a vertex's
    // first face): neighbouring queries then meet the same leaves of the fans' tree, which the
    // within test's leaf cache keeps. Each answer is independent of the order.
    std::vector<std::pair<int, int>> order;  // (key, point)
    order.reserve(points.size());
    for (auto v : m.vertices()) {
      const auto f = m.cvf_begin(v);
      order.emplace_back(f.is_valid() ? M_.spatial_key(*f) : -1, static_cast<int>(order.size()));
    }
    for (auto f : m.faces()) order.emplace_back(M_.spatial_key(f), static_cast<int>(order.size()));
    std::sort(order.begin(), order.end());
    parallel_for(threads_, static_cast<int>(order.size()), [&](int i) {
      const std::size_t k = static_cast<std::size_t>(order[static_cast<std::size_t>(i)].second);
      if (!fans.within(points[k], near)) found[k] = fans.closest(points[k]);
    });
    for (std::size_t i = 0; i < points.size(); ++i) {
      const ClosestPoint& cp = found[i];
      const Vec3d& q = points[i];
      if (!(cp.distance > limit_) || !cp.location.face.is_valid()) continue;
      const std::size_t fi = static_cast<std::size_t>(owner[static_cast<std::size_t>(cp.location.face.idx())]);
      double& e = error_[fi];
      charged += e <= limit_ ? 1 : 0;
      if (cp.distance > e) {
        e = cp.distance;
        // A protrusion: M reaches clearly farther from the face than the face's own samples are
        // from M (a tail tip; on a cylinder both sides are alike and the midline split is right).
        far_point_[fi] = {cp.distance > kProtrusion * own_error_[fi], q};
      }
    }
    return charged;
  }

  /// Splits the farthest faces while `budget` exceeds `keep` by two faces and fewer than
  /// max_sequences insertions were made (`round` counts them over the passes).
  void refine_pass(int keep, int& budget, int& round, FidelityStats& st) {
    for (; round < o_.max_sequences && budget - keep >= 2; ++round) {
      check_interrupt();
      std::size_t worst_sides = 0;
      const FaceHandle worst = farthest_face(&worst_sides);
      if (!worst.is_valid()) break;
      if (tried_.size() < cage_.n_faces()) tried_.resize(cage_.n_faces(), 0);
      tried_[worst.idx()] = 1;
      std::vector<int> around;  // the split face's vertices, then the created ones and their neighbours
      for (auto v : cage_.fv_range(worst)) around.push_back(v.idx());
      const int old_vertices = static_cast<int>(cage_.n_vertices());
      const PolyMesh backup = cage_;
      const int max_added = std::min(o_.max_faces_per_sequence, budget - keep);
      const bool around_far = worst.idx() < static_cast<int>(far_point_.size()) && far_point_[worst.idx()].first;
      const int added = around_far
                            ? split_face_into_quads(cage_, geo_, worst, max_added, ao_, &far_point_[worst.idx()].second)
                        : worst_sides == 4 ? insert_sequence_through(cage_, geo_, worst, max_added, ao_)
                                           : split_face_into_quads(cage_, geo_, worst, max_added, ao_);
      if (added <= 0) continue;
      for (int v = old_vertices; v < static_cast<int>(cage_.n_vertices()); ++v) {
        around.push_back(v);
        for (auto u : cage_.vv_range(VertexHandle(v))) around.push_back(u.idx());
      }
      std::sort(around.begin(), around.end());
      around.erase(std::unique(around.begin(), around.end()), around.end());
      const std::vector<int> changed = faces_around(cage_, around);
      // Undo an insertion that flips a face: projecting a midpoint onto a thin or sharply bent part
      // of M can put it on the far side (counted over the same old vertices before and after).
      std::vector<int> old_around;
      for (int v : around)
        if (v < old_vertices) old_around.push_back(v);
      if (flipped_faces(cage_, changed) > flipped_faces(backup, faces_around(backup, old_around))) {
        cage_ = backup;
        geo_.invalidate();
        ++st.undone;
        continue;
      }
      ++st.sequences;
      st.faces_added += added;
      budget -= added;
      update_errors(changed);
    }
  }

  // The fan each face is written with: the start vertex whose fan triangles lie closest to M
  // (a quad has two, an n-gon n), for faces beyond a quarter of the limit. Subdivision ignores the
  // start vertex; triangulating readers see the closer surface.
  void rotate_fans(FidelityStats& st) {
    std::vector<FaceHandle> todo;
    for (auto f : cage_.faces())
      if (cage_.valence(f) >= 4 && error_[f.idx()] > 0.25 * limit_) todo.push_back(f);
    // Each face's choice reads only the cage and M: in parallel, then applied in face order.
    std::vector<std::pair<std::size_t, double>> choice(todo.size());
    parallel_for(threads_, static_cast<int>(todo.size()), [&](int i) { choice[i] = best_fan(todo[i]); });
    for (std::size_t i = 0; i < todo.size(); ++i) {
      const FaceHandle f = todo[i];
      if (choice[i].first > 0) {
        std::size_t r = 0;
        for (auto h : cage_.fh_range(f))
          if (r++ == choice[i].first) {
            cage_.set_halfedge_handle(f, h);
            break;
          }
        ++st.fans_rotated;
      }
      error_[f.idx()] = choice[i].second;
    }
  }

 private:
  // The start (index into the face's corners as written) whose fan lies closest to M, and its
  // error. A later start is taken only when its error is below the best one's by 1e-15, so its
  // samples stop as soon as they reach that.
  std::pair<std::size_t, double> best_fan(FaceHandle f) const {
    const std::vector<Vec3d> p = face_polygon(cage_, f);
    const std::size_t k = p.size();
    const FaceHandle start = geo_.surface_face(f);
    // The start as written: a face whose own error exceeds half the limit was measured with the
    // grid already (update_errors), and that maximum is this one.
    const double own = own_error_[static_cast<std::size_t>(f.idx())];
    double best = own > 0.5 * limit_ ? own : fan_distance(p, M_, 0.0, start);
    std::size_t best_r = 0;
    for (std::size_t r = 1; r < (k == 4 ? 2 : k); ++r) {
      std::vector<Vec3d> q(p.begin() + static_cast<long>(r), p.end());
      q.insert(q.end(), p.begin(), p.begin() + static_cast<long>(r));
      const double e = fan_distance(q, M_, 0.0, start, best - 1e-15);
      if (e < best - 1e-15) {
        best = e;
        best_r = r;
      }
    }
    return {best_r, best};
  }

  // The farthest face, flipped faces first (at coarse sizes the budget runs out before every
  // far face is split); *sides_out: its geometric sides.
  FaceHandle farthest_face(std::size_t* sides_out) {
    FaceHandle worst;
    double worst_e = limit_;
    bool worst_flipped = false;
    for (auto f : cage_.faces()) {
      const double e = error_[f.idx()];
      const bool fl = flipped_[f.idx()] != 0;
      if (!fl && (worst_flipped || e <= worst_e)) continue;
      if (fl && worst_flipped && e <= worst_e) continue;
      if (f.idx() < static_cast<int>(tried_.size()) && tried_[f.idx()]) continue;
      // Any convex face (a triangle, a quad or T-face, an n-gon): far faces sit at irregular
      // vertices, and large T-faces are where sequences ended.
      if (!geometric_sides(cage_, geo_, f, o_.corners, sides_)) continue;
      worst_e = e;
      worst = f;
      worst_flipped = fl;
      *sides_out = sides_.size();
    }
    return worst;
  }

  // Faces around `verts` in `mesh` (sorted face indices).
  static std::vector<int> faces_around(const PolyMesh& mesh, const std::vector<int>& verts) {
    std::vector<int> fs;
    for (int v : verts)
      for (auto f : mesh.vf_range(VertexHandle(v))) fs.push_back(f.idx());
    std::sort(fs.begin(), fs.end());
    fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
    return fs;
  }

  // Faces whose (Newell) normal disagrees with M's at the closest point to their centroid: the
  // flipped faces `quadcage stats` counts (flipped_against, surface_index.h).
  int flipped_faces(const PolyMesh& mesh, const std::vector<int>& fs) const {
    int n = 0;
    for (int fi : fs) n += flipped_against(M_, face_polygon(mesh, FaceHandle(fi))) == 1 ? 1 : 0;
    return n;
  }

  PolyMesh& cage_;
  const SurfaceIndex& M_;
  const FidelityOptions& o_;
  const double limit_;
  const int threads_;
  CageGeometry geo_;
  AdjustOptions ao_;
  std::vector<char> tried_;
  std::vector<std::vector<HalfedgeHandle>> sides_;
  std::vector<double> error_;
  std::vector<char> flipped_;  // flipped against M (flipped_against): split first, whatever its error
  // The point of M that set a face's error from the reference side: the part of M the face cuts
  // off reaches out to it, so the face is split around it rather than around its centroid.
  std::vector<std::pair<bool, Vec3d>> far_point_;
  std::vector<double> own_error_;  // error by the face's own samples (before charges)
};
}  // namespace

FidelityStats refine_far_faces(PolyMesh& cage, const SurfaceIndex& M, const FidelityOptions& o) {
  if (!(o.max_distance_rel_diag >= 0) || o.max_sequences < 0 || !(o.max_added_fraction >= 0))
    throw UsageError("refine_far_faces: max_distance_rel_diag, max_sequences and max_added_fraction must be >= 0");
  if (o.threads < 0) throw UsageError("refine_far_faces: threads must be >= 0");
  FidelityStats st;
  if (o.max_distance_rel_diag <= 0 || M.num_triangles() == 0) return st;
  const double limit = o.max_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm();
  FarFaceRefiner refiner(cage, M, o, limit);
  refiner.update_errors({});
  st.faces_charged_from_reference = refiner.charge_from_reference();
  st.faces_over_before = refiner.count_over();
  // The face count is the user's: refinement adds at most max_added_fraction of it.
  int budget = static_cast<int>(o.max_added_fraction * static_cast<double>(cage.n_faces()));
  constexpr int kPasses = 2;  // the second pass re-measures from the reference side
  int round = 0;
  for (int pass = 0; pass < kPasses; ++pass) {
    if (pass > 0) {
      refiner.reset_tried();
      refiner.charge_from_reference();
    }
    // The first pass leaves a quarter of the budget to the second, which re-measures from the
    // reference side (docs/postprocess.md, "Fidelity refinement").
    const int keep = pass + 1 < kPasses ? budget / 4 : 0;
    refiner.refine_pass(keep, budget, round, st);
  }
  refiner.rotate_fans(st);
  st.faces_over_after = refiner.count_over();
  cage.garbage_collection();
  return st;
}
}  // namespace qc
