#include "remesh/post/diagonal_collapse.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/progress.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <vector>

namespace qc {

namespace {

using Loop = std::vector<VertexHandle>;

/// A quad whose corners a, c may merge; b, d its other corners.
struct Candidate {
  FaceHandle quad;
  VertexHandle a, b, c, d;
  int gain = 0;       // estimated from the valences now
  double ratio = 0;   // |ac| / |bd|
};

size_t ix(VertexHandle v) { return static_cast<size_t>(v.idx()); }

/// Interior, no T-vertex, and off the features (the merged-away corner) or on one feature curve
/// (the kept corner, which then stays where it is).
bool mergeable(const PolyMesh& m, const CageGeometry& geo, const std::vector<int>& cost, VertexHandle v,
               bool kept) {
  if (m.is_boundary(v) || (m.valence(v) == 3 && cost[ix(v)] == 0)) return false;
  if (!geo.on_feature(v)) return true;
  return kept && geo.feature_kind_prop(v) != 2 && geo.feature_degree(v) == 2;
}

/// Valence >= 4 and free to change (interior, no feature corner or junction): a corner that may
/// lose an edge.
bool lowerable(const PolyMesh& m, const CageGeometry& geo, VertexHandle v) {
  return m.valence(v) >= 4 && !valence_is_fixed(m, geo, v);
}

/// A and C share no neighbour but B and D, no edge, and no face but the quad.
bool link_ok(const PolyMesh& m, const Candidate& k) {
  if (m.find_halfedge(k.a, k.c).is_valid()) return false;
  std::vector<VertexHandle> na;
  for (auto w : m.vv_range(k.a)) na.push_back(w);
  for (auto w : m.vv_range(k.c))
    if (w != k.b && w != k.d && std::find(na.begin(), na.end(), w) != na.end()) return false;
  for (auto f : m.vf_range(k.a)) {
    if (f == k.quad) continue;
    for (auto v : m.fv_range(f))
      if (v == k.c) return false;
  }
  return true;
}

int estimated_gain(const PolyMesh& m, const std::vector<int>& cost, const Candidate& k) {
  const int va = static_cast<int>(m.valence(k.a)), vc = static_cast<int>(m.valence(k.c));
  const int vb = static_cast<int>(m.valence(k.b)), vd = static_cast<int>(m.valence(k.d));
  const int before = cost[ix(k.a)] + cost[ix(k.b)] + cost[ix(k.c)] + cost[ix(k.d)];
  return before - (std::abs(va + vc - 6) + std::abs(vb - 5) + std::abs(vd - 5));
}

std::vector<Candidate> collect(const PolyMesh& m, const CageGeometry& geo, const std::vector<int>& cost) {
  std::vector<Candidate> out;
  for (auto f : m.faces()) {
    if (m.valence(f) != 4) continue;
    VertexHandle v[4];
    int i = 0;
    for (auto w : m.fv_range(f)) v[i++] = w;
    for (int s = 0; s < 2; ++s) {
      Candidate k{f, v[s], v[s + 1], v[s + 2], v[(s + 3) % 4]};
      if (geo.on_feature(k.a)) std::swap(k.a, k.c);  // the corner on a feature is kept
      if (!mergeable(m, geo, cost, k.a, false) || !mergeable(m, geo, cost, k.c, true) || !lowerable(m, geo, k.b) ||
          !lowerable(m, geo, k.d))
        continue;
      k.gain = estimated_gain(m, cost, k);
      if (k.gain <= 0 || !link_ok(m, k)) continue;
      const double bd = (m.point(k.b) - m.point(k.d)).norm();
      k.ratio = bd > 0 ? (m.point(k.a) - m.point(k.c)).norm() / bd : 1e9;
      out.push_back(k);
    }
  }
  std::stable_sort(out.begin(), out.end(), [](const Candidate& x, const Candidate& y) {
    if (x.gain != y.gain) return x.gain > y.gain;
    return x.ratio < y.ratio;
  });
  return out;
}

/// The quad, then the other faces of a and of c in one rotational order starting after the quad:
/// each face shares an edge with the one before it, so re-adding them in this order never makes a
/// vertex with two fans (OpenMesh's add_face cannot always link those).
std::vector<FaceHandle> region_in_order(const PolyMesh& m, const Candidate& k) {
  std::vector<FaceHandle> out{k.quad};
  for (auto v : {k.a, k.c}) {
    std::vector<FaceHandle> fan;
    for (auto f : m.vf_range(v)) fan.push_back(f);
    const auto at = std::find(fan.begin(), fan.end(), k.quad);
    std::rotate(fan.begin(), at, fan.end());
    out.insert(out.end(), fan.begin() + 1, fan.end());
  }
  return out;
}

Loop loop_of(const PolyMesh& m, FaceHandle f) {
  Loop l;
  for (auto v : m.fv_range(f)) l.push_back(v);
  return l;
}

/// Merges k.a into k.c (placed at p), the quad disappearing: the quad and the faces of a and c are
/// rebuilt with a replaced by c. `keep` judges the result; when it returns false (or the region
/// cannot be rebuilt) the faces and c's position are restored and false is returned. When kept, a
/// is deleted (no garbage collection) and old_loops holds the region's faces before.
template <class Keep>
bool merge_diagonal(PolyMesh& m, const Candidate& k, const Vec3d& p, std::vector<Loop>& old_loops, Keep&& keep) {
  const std::vector<FaceHandle> region = region_in_order(m, k);
  for (size_t i = 0; i < region.size(); ++i)
    if (std::find(region.begin() + static_cast<long>(i) + 1, region.end(), region[i]) != region.end()) return false;
  std::vector<Loop> new_loops;
  old_loops.clear();
  for (auto f : region) {
    old_loops.push_back(loop_of(m, f));
    if (f == k.quad) continue;
    Loop l = old_loops.back();
    for (auto& v : l)
      if (v == k.a) v = k.c;
    new_loops.push_back(std::move(l));
  }
  const Vec3d old_c = m.point(k.c);
  if (!replace_faces(m, region, new_loops)) return false;
  m.set_point(k.c, p);
  if (!keep()) {
    std::vector<FaceHandle> now;
    for (auto f : m.vf_range(k.c)) now.push_back(f);
    if (!replace_faces(m, now, old_loops)) throw std::logic_error("collapse_diagonals: could not undo a collapse");
    m.set_point(k.c, old_c);
    return false;
  }
  m.delete_vertex(k.a, false);
  return true;
}

/// Applies and judges one collapse: kept (true) or undone (false, the mesh as before).
class Collapser {
 public:
  Collapser(PolyMesh& m, CageGeometry& geo, const SurfaceIndex& M, const DiagonalCollapseOptions& o,
            std::vector<int>& cost)
      : m_(m), geo_(geo), M_(M), o_(o), cost_(cost) {
    if (o.max_surface_distance_rel_diag > 0 && M.num_triangles() > 0)
      bound_ = o.max_surface_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm();
  }

  bool apply(const Candidate& k, std::vector<char>& touched) {
    double old_far = 0;
    if (bound_ > 0)
      for (auto f : region_in_order(m_, k))
        if (f != k.quad)
          old_far = std::max(old_far, fan_distance(loop_polygon(m_, loop_of(m_, f)), M_, bound_, geo_.surface_face(f)));
    const int defects_before = defects({k.a, k.b, k.c, k.d});
    const int cost_before = cost_[ix(k.a)] + cost_[ix(k.b)] + cost_[ix(k.c)] + cost_[ix(k.d)];
    const Vec3d p = geo_.on_feature(k.c) ? m_.point(k.c) : geo_.project(0.5 * (m_.point(k.a) + m_.point(k.c)), k.c);
    std::vector<Loop> old_loops;
    const bool kept = merge_diagonal(m_, k, p, old_loops, [&] {
      invalidate(k);
      const int cost_after =
          irregularity_cost(m_, geo_, k.c) + irregularity_cost(m_, geo_, k.b) + irregularity_cost(m_, geo_, k.d);
      return cost_after < cost_before && defects({k.b, k.c, k.d}) <= defects_before && shaped(k.c) &&
             near_M(k.c, old_far);
    });
    if (!kept) {
      invalidate(k);
      return false;
    }
    // The valences of a, b, c, d changed and the corners at c's neighbours moved.
    for (auto& l : old_loops)
      for (auto v : l) {
        touched[ix(v)] = 1;
        cost_[ix(v)] = v == k.a ? 0 : irregularity_cost(m_, geo_, v);
      }
    return true;
  }

 private:
  void invalidate(const Candidate& k) {
    geo_.invalidate_around(k.c);
    geo_.invalidate_around(k.a);
  }

  int defects(const std::vector<VertexHandle>& vs) const {
    return count_geometric_defects(m_, geo_, faces_of_vertices(m_, vs));
  }

  /// Every corner of c's faces convex (a face turned against M has reflex tangent-plane corners).
  bool shaped(VertexHandle c) const {
    for (auto f : m_.vf_range(c))
      for (auto h : m_.fh_range(f))
        if (classify_corner(geo_.corner_angle(h), o_.corners) == CornerKind::NonConvex) return false;
    return true;
  }

  bool near_M(VertexHandle c, double old_far) const {
    if (bound_ <= 0) return true;
    const double limit = std::max(bound_, old_far);
    for (auto f : m_.vf_range(c))
      if (fan_distance(loop_polygon(m_, loop_of(m_, f)), M_, limit, geo_.surface_face(c), limit) >= limit) return false;
    return true;
  }

  PolyMesh& m_;
  CageGeometry& geo_;
  const SurfaceIndex& M_;
  const DiagonalCollapseOptions& o_;
  std::vector<int>& cost_;
  double bound_ = 0;
};

bool is_touched(const PolyMesh& m, const Candidate& k, const std::vector<char>& touched) {
  for (auto v : {k.a, k.b, k.c, k.d}) {
    if (touched[ix(v)]) return true;
    for (auto w : m.vv_range(v))
      if (touched[ix(w)]) return true;
  }
  return false;
}

}  // namespace

bool collapse_quad_diagonal(PolyMesh& cage, FaceHandle quad, VertexHandle a, const Vec3d& position,
                            const std::function<bool()>& keep) {
  if (cage.status(quad).deleted() || cage.valence(quad) != 4) return false;
  VertexHandle v[4];
  int i = 0, at = -1;
  for (auto w : cage.fv_range(quad)) {
    if (w == a) at = i;
    v[i++] = w;
  }
  if (at < 0) return false;
  const Candidate k{quad, a, v[(at + 1) % 4], v[(at + 2) % 4], v[(at + 3) % 4]};
  if (!link_ok(cage, k)) return false;
  std::vector<Loop> old_loops;
  return merge_diagonal(cage, k, position, old_loops, keep);
}

DiagonalCollapseStats collapse_diagonals(PolyMesh& cage, const SurfaceIndex& M, const DiagonalCollapseOptions& o) {
  if (o.max_passes < 0 || !(o.max_surface_distance_rel_diag >= 0))
    throw UsageError("collapse_diagonals: max_passes and max_surface_distance_rel_diag must be >= 0");
  DiagonalCollapseStats st;
  cage.garbage_collection();
  st.faces_before = static_cast<int>(cage.n_faces());
  CageGeometry geo(cage, &M);
  std::vector<int> cost(cage.n_vertices(), 0);
  for (auto v : cage.vertices()) cost[ix(v)] = irregularity_cost(cage, geo, v);
  for (int c : cost) st.cost_before += c;
  Collapser collapser(cage, geo, M, o, cost);
  for (int pass = 0; pass < o.max_passes; ++pass) {
    check_interrupt();
    std::vector<char> touched(cage.n_vertices(), 0);
    int applied = 0;
    bool stale = false;
    for (const Candidate& k : collect(cage, geo, cost)) {
      // An undone collapse re-creates its faces under new handles: the quad is seen again next pass.
      if (cage.status(k.quad).deleted()) {
        stale = true;
        continue;
      }
      if (is_touched(cage, k, touched)) continue;
      if (collapser.apply(k, touched)) ++applied;
    }
    st.passes = pass + 1;
    st.collapses += applied;
    if (applied == 0 && !stale) break;
  }
  cage.garbage_collection();
  for (int c : cost) st.cost_after += c;
  st.faces_after = static_cast<int>(cage.n_faces());
  return st;
}

}  // namespace qc
