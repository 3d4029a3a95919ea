// Reaching M's farthest points (ours): see far_points.h.
#include "remesh/post/far_points.h"

#include "core/constants.h"
#include "core/geometry.h"
#include "core/parallel.h"
#include "core/stopwatch.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <numeric>
#include <queue>
#include <utility>
#include <vector>

namespace qc {

namespace {

constexpr std::array<double, 4> kSteps = {0.25, 0.5, 0.75, 1.0};

/// The cage's faces as fans from their first vertex (triangle -> face), indexed for distances.
struct Fans {
  TriMesh mesh;
  std::vector<int> face;
  std::unique_ptr<SurfaceIndex> index;

  // Fanned from the first corner of face_polygon, as the writers list them and `stats` measures,
  // as unconnected triangles (two fans sharing a diagonal the other way round would be
  // non-manifold as one mesh, and the points near the triangle left out would read far).
  explicit Fans(const PolyMesh& cage) {
    for (auto f : cage.faces()) {
      const std::vector<Vec3d> p = face_polygon(cage, f);
      for (size_t i = 1; i + 1 < p.size(); ++i) {
        mesh.add_face(mesh.add_vertex(p[0]), mesh.add_vertex(p[i]), mesh.add_vertex(p[i + 1]));
        face.push_back(f.idx());
      }
    }
    index = std::make_unique<SurfaceIndex>(mesh);
  }
};

/// Largest deviation from 90° of the corners of polygon p that are not straight (3D angles, degrees;
/// straight: beyond kStraightCornerDeg, the T corners `stats` drops).
double worst_corner_deg(const std::vector<Vec3d>& p) {
  double worst = 0;
  const size_t k = p.size();
  for (size_t i = 0; i < k; ++i) {
    const Vec3d a = p[(i + k - 1) % k] - p[i], b = p[(i + 1) % k] - p[i];
    const double la = a.norm(), lb = b.norm();
    if (!(la > 0 && lb > 0)) return 180.0;
    const double deg = std::acos(std::clamp(OpenMesh::dot(a, b) / (la * lb), -1.0, 1.0)) * 180.0 / M_PI;
    if (deg <= kStraightCornerDeg) worst = std::max(worst, std::abs(deg - 90.0));
  }
  return worst;
}

class Reach {
 public:
  Reach(PolyMesh& cage, const SurfaceIndex& M, const FarPointOptions& o)
      : cage_(cage), M_(M), o_(o), geo_(cage, &M) {
    diag_ = (M.bbox_max() - M.bbox_min()).norm();
    const double near = std::min(o.min_distance_rel_diag * diag_, o.min_distance_rel_edge * median_edge_length(cage));
    limit_ = std::max(near, o.noise_sigmas * o.noise);
    OpenMesh::VPropHandleT<bool> tv;
    const bool has_tv = cage.get_property_handle(tv, prop::kTVertex);
    free_.assign(cage.n_vertices(), 0);
    for (auto v : cage.vertices())
      free_[v.idx()] = !cage.is_boundary(v) && !geo_.on_feature(v) && !(has_tv && cage.property(tv, v));
  }

  /// Distances of M's vertices from the cage, the face nearest to each, and M's vertices per face;
  /// nothing (largest 0) when every M vertex lies within limit_ (a quick test per vertex).
  double measure() {
    const Fans fans(cage_);
    const TriMesh& m = M_.mesh();
    const int n = static_cast<int>(m.n_vertices());
    distance_.assign(n, 0.0);
    nearest_.assign(n, -1);
    near_face_.assign(cage_.n_faces(), {});
    std::vector<char> far(n, 0);
    parallel_for(o_.threads, n, [&](int i) { far[i] = !fans.index->within(m.point(VertexHandle(i)), limit_); });
    if (std::find(far.begin(), far.end(), 1) == far.end()) return 0.0;
    parallel_for(o_.threads, n, [&](int i) {
      const ClosestPoint cp = fans.index->closest(m.point(VertexHandle(i)));
      distance_[i] = cp.distance;
      nearest_[i] = cp.location.face.is_valid() ? fans.face[cp.location.face.idx()] : -1;
    });
    double largest = 0;
    for (int i = 0; i < n; ++i) {
      largest = std::max(largest, distance_[i]);
      if (nearest_[i] >= 0) near_face_[nearest_[i]].push_back(i);
    }
    return largest;
  }

  /// The far points, farthest first (distances as they stand after each move); returns the
  /// vertices moved. Stops when the farthest cannot be reached: a move elsewhere would not lower
  /// the largest distance.
  int run(int budget) {
    using Item = std::pair<double, int>;
    std::priority_queue<Item> queue;
    for (int i = 0; i < static_cast<int>(distance_.size()); ++i)
      if (nearest_[i] >= 0 && distance_[i] > limit_) queue.emplace(distance_[i], -i);
    candidates_ = static_cast<int>(queue.size());
    moved_.assign(cage_.n_vertices(), 0);
    int moved = 0;
    while (!queue.empty() && moved < budget) {
      const auto [d, neg] = queue.top();
      queue.pop();
      const int i = -neg;
      if (d != distance_[i]) continue;  // stale: the point was measured again after a move
      if (!(d > limit_) || !try_point(i, queue)) break;
      ++moved;
    }
    return moved;
  }

  int candidates() const { return candidates_; }

  /// What measure() would return after run()'s moves, without measuring every M vertex again.
  /// Every stored distance bounds the vertex's distance from the cage from above (it is the
  /// distance to its recorded face, and the vertices of every face a move changed were measured
  /// again), so the vertices are measured in descending stored order (taken from a heap, ties by
  /// index) until the largest found reaches the next bound.
  double largest_after_moves() const {
    const Fans fans(cage_);
    const TriMesh& m = M_.mesh();
    std::vector<int> heap(distance_.size());
    std::iota(heap.begin(), heap.end(), 0);
    const auto below = [&](int a, int b) {
      return distance_[a] < distance_[b] || (distance_[a] == distance_[b] && a > b);
    };
    std::make_heap(heap.begin(), heap.end(), below);
    double best = 0;
    int at = -1;
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), below);
      const int i = heap.back();
      heap.pop_back();
      if (!(distance_[i] > best)) break;
      const double d = fans.index->closest(m.point(VertexHandle(i))).distance;
      if (d > best) best = d, at = i;
    }
    // measure() reads 0 when every M vertex lies within the limit (its quick test).
    if (at < 0 || fans.index->within(m.point(VertexHandle(at)), limit_)) return 0.0;
    return best;
  }

 private:
  PolyMesh& cage_;
  const SurfaceIndex& M_;
  const FarPointOptions& o_;
  CageGeometry geo_;
  double diag_ = 0, limit_ = 0;
  std::vector<char> free_, moved_;
  std::vector<double> distance_;
  std::vector<int> nearest_;
  std::vector<std::vector<int>> near_face_;
  int candidates_ = 0;

  std::vector<Vec3d> polygon(FaceHandle f) const { return face_polygon(cage_, f); }

  /// Distance from q to the fans of the polygons (their first vertex first); *nearest = the index
  /// of the nearest polygon.
  static double fan_distance_to(const Vec3d& q, const std::vector<std::vector<Vec3d>>& polygons, size_t* nearest) {
    double d = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < polygons.size(); ++g) {
      const std::vector<Vec3d>& p = polygons[g];
      for (size_t k = 1; k + 1 < p.size(); ++k) {
        const double e = (q - closest_point_on_triangle(q, p[0], p[k], p[k + 1], nullptr)).norm();
        if (e < d) d = e, *nearest = g;
      }
    }
    return d;
  }

  std::vector<std::vector<Vec3d>> polygons(const std::vector<FaceHandle>& faces) const {
    std::vector<std::vector<Vec3d>> p;
    for (FaceHandle f : faces) p.push_back(polygon(f));
    return p;
  }

  /// The faces of v and the faces sharing a vertex with them.
  std::vector<FaceHandle> region(VertexHandle v) const {
    std::vector<FaceHandle> r;
    for (auto f : cage_.vf_range(v))
      for (auto u : cage_.fv_range(f))
        for (auto g : cage_.vf_range(u))
          if (std::find(r.begin(), r.end(), g) == r.end()) r.push_back(g);
    return r;
  }

  /// The larger of the distance of the M vertices nearest to the region's faces from those faces
  /// and the distance of v's faces from M, with v where it is now.
  /// `around`: polygons(faces) with v where it is now.
  double local_distance(VertexHandle v, const std::vector<FaceHandle>& faces,
                        const std::vector<std::vector<Vec3d>>& around) const {
    double worst = 0;
    for (auto f : cage_.vf_range(v)) {
      const std::vector<Vec3d> p = polygon(f);
      worst = std::max(worst, fan_distance(p, M_, 0.0, geo_.surface_face(f)));
    }
    size_t nearest = 0;
    for (FaceHandle f : faces)
      for (int i : near_face_[f.idx()]) worst = std::max(worst, fan_distance_to(M_.mesh().point(VertexHandle(i)), around, &nearest));
    return worst;
  }

  /// v's faces with v where it is now: none flipped against M, corners within bounds.
  bool acceptable(VertexHandle v, const std::vector<double>& corner_before) const {
    size_t k = 0;
    for (auto f : cage_.vf_range(v)) {
      const std::vector<Vec3d> p = polygon(f);
      if (flipped_against(M_, p, geo_.surface_face(f)) != 0) return false;
      if (worst_corner_deg(p) > std::max(o_.max_corner_dev_deg, corner_before[k++])) return false;
    }
    return true;
  }

  /// The M vertices nearest to the region's faces, measured again against them (v moved):
  /// nearest face and distance (an upper bound of the distance from the whole cage), queued.
  void remeasure(const std::vector<FaceHandle>& faces, std::priority_queue<std::pair<double, int>>& queue) {
    std::vector<int> samples;
    for (FaceHandle f : faces) {
      samples.insert(samples.end(), near_face_[f.idx()].begin(), near_face_[f.idx()].end());
      near_face_[f.idx()].clear();
    }
    std::sort(samples.begin(), samples.end());
    const std::vector<std::vector<Vec3d>> around = polygons(faces);
    for (int i : samples) {
      size_t nearest = 0;
      const double d = fan_distance_to(M_.mesh().point(VertexHandle(i)), around, &nearest);
      distance_[i] = d;
      nearest_[i] = faces[nearest].idx();
      near_face_[nearest_[i]].push_back(i);
      if (d > limit_) queue.emplace(d, -i);
    }
  }

  /// Moves a free vertex of the face nearest to M vertex i toward it, when that pays (header).
  bool try_point(int i, std::priority_queue<std::pair<double, int>>& queue) {
    const FaceHandle f(nearest_[i]);
    const Vec3d target = M_.mesh().point(VertexHandle(i));
    std::vector<VertexHandle> order;
    for (auto v : cage_.fv_range(f))
      if (free_[v.idx()] && !moved_[v.idx()]) order.push_back(v);
    std::stable_sort(order.begin(), order.end(), [&](VertexHandle a, VertexHandle b) {
      return (cage_.point(a) - target).sqrnorm() < (cage_.point(b) - target).sqrnorm();
    });
    for (VertexHandle v : order) {
      const std::vector<FaceHandle> faces = region(v);
      std::vector<double> corner_before;
      for (auto g : cage_.vf_range(v)) corner_before.push_back(worst_corner_deg(polygon(g)));
      const Vec3d start = cage_.point(v);
      const double before = local_distance(v, faces, polygons(faces));
      // The far point must come min_gain closer to the region's faces, and the local distance
      // must drop: another far point nearby may keep it from dropping by as much (it is reached
      // from its own queue entry).
      const double reach = (1.0 - o_.min_gain) * distance_[i];
      double best = before;
      Vec3d best_at = start;
      for (double t : kSteps) {
        cage_.set_point(v, M_.closest(start + t * (target - start)).point);
        if (!acceptable(v, corner_before)) continue;
        const std::vector<std::vector<Vec3d>> around = polygons(faces);
        size_t nearest = 0;
        if (fan_distance_to(target, around, &nearest) > reach) continue;
        const double d = local_distance(v, faces, around);
        if (d < best) best = d, best_at = cage_.point(v);
      }
      cage_.set_point(v, best_at);
      if (best_at == start) continue;
      geo_.invalidate_around(v);
      moved_[v.idx()] = 1;
      remeasure(faces, queue);
      return true;
    }
    return false;
  }
};

}  // namespace

FarPointStats reach_far_points(PolyMesh& cage, const SurfaceIndex& M, const FarPointOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  FarPointStats st;
  if (M.mesh().n_faces() == 0 || cage.n_faces() == 0) return st;
  cage.garbage_collection();
  Reach reach(cage, M, options);
  st.largest_before = st.largest_after = reach.measure();
  const int budget = options.max_moved_fraction > 0
                         ? std::max(1, static_cast<int>(std::lround(options.max_moved_fraction * cage.n_vertices())))
                         : 0;
  st.moved = reach.run(budget);
  if (st.moved > 0) st.largest_after = reach.largest_after_moves();
  st.candidates = reach.candidates();
  st.seconds = seconds_since(t0);
  return st;
}

}  // namespace qc
