// Edge rotation (ours, see edge_rotation.h): chords of two-face polygons re-chosen where that
// lowers the irregular-vertex cost.
#include "remesh/post/edge_rotation.h"

#include "core/constants.h"
#include "core/errors.h"
#include "core/progress.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace qc {

namespace {

bool straight(double angle_rad) { return std::abs(angle_rad / kDeg - 180.0) <= 180.0 - kStraightCornerDeg; }

/// Cost of a vertex of valence k: |k − 4|, 0 for a T-vertex (valence 3 with a straight corner).
int vertex_cost(int valence, bool has_straight_corner) {
  if (valence == 3 && has_straight_corner) return 0;
  return std::abs(valence - 4);
}

/// A chord replacing the edge between faces f1, f2: the new faces' vertex loops.
struct Candidate {
  FaceHandle f1, f2;
  std::vector<VertexHandle> polygon;                 // the union's vertices
  std::vector<std::vector<VertexHandle>> faces;      // two loops
  int gain = 0;                                      // cost drop
  double corner_cost = 0;                            // Σ (θ − 90°)² over new geometric corners, deg²
};

class Evaluator {
 public:
  Evaluator(const PolyMesh& m, const CageGeometry& geo, const SurfaceIndex& M, const EdgeRotationOptions& o,
            const std::vector<int>& cost)
      : m_(m), geo_(geo), M_(M), o_(o), cost_(cost) {
    max_dist_ = o.max_surface_distance_rel_diag > 0 && M.num_triangles() > 0
                    ? o.max_surface_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm()
                    : 0.0;
  }

  /// The best chord for edge e, or gain 0.
  Candidate best_for(EdgeHandle e) {
    Candidate best;
    if (m_.is_boundary(e) || geo_.is_feature(e)) return best;
    const HalfedgeHandle h0 = m_.halfedge_handle(e, 0), h1 = m_.halfedge_handle(e, 1);
    const FaceHandle f1 = m_.face_handle(h0), f2 = m_.face_handle(h1);
    if (!f1.is_valid() || !f2.is_valid() || f1 == f2) return best;
    // P = a, (f2 from a to b), b, (f1 from b to a).
    std::vector<VertexHandle>& P = polygon_;
    P.clear();
    for (HalfedgeHandle h = m_.next_halfedge_handle(h1); h != h1; h = m_.next_halfedge_handle(h))
      P.push_back(m_.from_vertex_handle(h));
    const int kb = static_cast<int>(P.size());  // index of b
    for (HalfedgeHandle h = m_.next_halfedge_handle(h0); h != h0; h = m_.next_halfedge_handle(h))
      P.push_back(m_.from_vertex_handle(h));
    const int n = static_cast<int>(P.size());
    if (n > 12) return best;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (P[i] == P[j]) return best;
    const int old_defects = defect(m_, f1) + defect(m_, f2);
    for (int i = 0; i < n; ++i)
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent along P
        if (i == 0 && j == kb) continue;     // the edge itself
        Candidate c;
        if (!evaluate(P, kb, i, j, f1, f2, old_defects, c)) continue;
        if (c.gain > best.gain || (c.gain == best.gain && c.gain > 0 && c.corner_cost < best.corner_cost))
          best = std::move(c);
      }
    return best;
  }

 private:
  int valence(VertexHandle v) const { return static_cast<int>(m_.valence(v)); }

  Vec3d pos(VertexHandle v) const { return m_.point(v); }
  Vec3d centroid(const std::vector<VertexHandle>& f) const {
    Vec3d c(0, 0, 0);
    for (auto v : f) c += pos(v);
    return c / static_cast<double>(f.size());
  }
  /// Samples of two faces split by chord (u, w): the chord's quarter points, each face's vertex
  /// centroid and the midpoints between it and the face's vertices.
  void samples(const std::vector<std::vector<VertexHandle>>& faces, VertexHandle u, VertexHandle w,
               std::vector<Vec3d>& out) const {
    for (double t : {0.25, 0.5, 0.75}) out.push_back((1 - t) * pos(u) + t * pos(w));
    for (const auto& f : faces) {
      const Vec3d c = centroid(f);
      out.push_back(c);
      for (auto v : f) out.push_back(0.5 * (c + pos(v)));
    }
  }
  /// Distance from p to the faces, each a fan of triangles around its vertex centroid.
  double distance_to_faces(const Vec3d& p, const std::vector<std::vector<VertexHandle>>& faces) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& f : faces) {
      const Vec3d c = centroid(f);
      for (size_t t = 0; t < f.size(); ++t) {
        Vec3d bary;
        const Vec3d q = closest_point_on_triangle(p, c, pos(f[t]), pos(f[(t + 1) % f.size()]), &bary);
        d = std::min(d, (q - p).norm());
      }
    }
    return d;
  }
  /// Are the new faces (chord (u, w)) as close to M as the old ones (f1, f2 split by (a, b)), in
  /// both directions, or within max_dist_? From the faces to M: the samples' distance to M. From
  /// M to the faces: the closest points on M of both sample sets, their distance to the faces
  /// (a fold of the old faces over a ridge of M is not cut off).
  bool close_to_M(const std::vector<std::vector<VertexHandle>>& faces, VertexHandle u, VertexHandle w, FaceHandle f1,
                  FaceHandle f2, VertexHandle a, VertexHandle b) {
    std::vector<std::vector<VertexHandle>>& old = old_faces_;
    old.assign(2, {});
    for (auto v : m_.fv_range(f1)) old[0].push_back(v);
    for (auto v : m_.fv_range(f2)) old[1].push_back(v);
    std::vector<Vec3d>& sn = new_samples_;
    std::vector<Vec3d>& so = old_samples_;
    sn.clear();
    so.clear();
    samples(faces, u, w, sn);
    samples(old, a, b, so);
    double to_M_new = 0, to_M_old = 0, from_M_new = 0, from_M_old = 0;
    auto visit = [&](const Vec3d& p, double* to_M) {
      const ClosestPoint cp = M_.closest(p);
      *to_M = std::max(*to_M, cp.distance);
      from_M_new = std::max(from_M_new, distance_to_faces(cp.point, faces));
      from_M_old = std::max(from_M_old, distance_to_faces(cp.point, old));
    };
    for (const Vec3d& p : sn) visit(p, &to_M_new);
    for (const Vec3d& p : so) visit(p, &to_M_old);
    return to_M_new <= std::max(max_dist_, to_M_old) && from_M_new <= std::max(max_dist_, from_M_old);
  }

  /// Faces of the mesh as they are: geometric corner count != 4.
  int defect(const PolyMesh& m, FaceHandle f) const {
    int g = 0;
    for (auto h : m.fh_range(f)) {
      const VertexHandle v = m.to_vertex_handle(h);
      g += !m.is_boundary(v) && valence(v) == 3 && straight(geo_.corner_angle(h)) ? 0 : 1;
    }
    return g != 4 ? 1 : 0;
  }

  /// Does v have a straight corner in a face other than f1, f2?
  bool straight_outside(VertexHandle v, FaceHandle f1, FaceHandle f2) const {
    for (auto h : m_.vih_range(v)) {
      const FaceHandle f = m_.face_handle(h);
      if (!f.is_valid() || f == f1 || f == f2) continue;
      if (straight(geo_.corner_angle(h))) return true;
    }
    return false;
  }

  /// Chord (P[i], P[j]) of the union P of f1 (from P[kb] to P[0]) and f2 (from P[0] to P[kb]):
  /// fills c and returns true when it is taken by the rules of the header comment.
  bool evaluate(const std::vector<VertexHandle>& P, int kb, int i, int j, FaceHandle f1, FaceHandle f2,
                int old_defects, Candidate& c) {
    const int n = static_cast<int>(P.size());
    const VertexHandle va = P[0], vb = P[static_cast<size_t>(kb)];
    const VertexHandle vc = P[static_cast<size_t>(i)], vd = P[static_cast<size_t>(j)];
    // Valence deltas: a and b lose the edge, c and d gain the chord.
    auto delta = [&](VertexHandle v) { return (v == vc || v == vd ? 1 : 0) - (v == va || v == vb ? 1 : 0); };
    changed_.clear();
    for (VertexHandle v : {va, vb, vc, vd})
      if (delta(v) != 0 && std::find(changed_.begin(), changed_.end(), v) == changed_.end()) changed_.push_back(v);
    for (VertexHandle v : changed_) {
      if (m_.is_boundary(v) || geo_.feature_kind_prop(v) == 2 || geo_.feature_degree(v) > 2) return false;
      if (valence(v) + delta(v) < 3) return false;
    }
    // Upper bound of the gain from valences alone (a new valence 3 may be a T-vertex): most chords
    // stop here, before any angle is measured.
    int before = 0, least_after = 0;
    for (VertexHandle v : changed_) {
      const int k = valence(v) + delta(v);
      before += cost_[static_cast<size_t>(v.idx())];
      least_after += k == 3 ? 0 : std::abs(k - 4);
    }
    if (least_after >= before) return false;
    // No more triangles than before (an all-quad cage stays all-quad).
    const int s0 = j - i + 1, s1 = n - (j - i) + 1, old_tris = (kb == 2 ? 1 : 0) + (n - kb == 2 ? 1 : 0);
    if ((s0 == 3 ? 1 : 0) + (s1 == 3 ? 1 : 0) > old_tris) return false;
    if (m_.find_halfedge(vc, vd).is_valid()) return false;
    c.faces.assign(2, {});
    for (int t = i; t <= j; ++t) c.faces[0].push_back(P[static_cast<size_t>(t)]);
    for (int t = j; t != i + n + 1; ++t) c.faces[1].push_back(P[static_cast<size_t>(t % n)]);
    if (!corners_ok(c, delta, old_defects)) return false;
    int after = 0;
    for (VertexHandle v : changed_) {
      bool new_s = straight_outside(v, f1, f2);
      for (const auto& [w, st] : straight_new_)
        if (w == v) new_s = new_s || st;
      after += vertex_cost(valence(v) + delta(v), new_s);
    }
    c.gain = before - after;
    if (c.gain <= 0) return false;
    if (max_dist_ > 0 && !close_to_M(c.faces, vc, vd, f1, f2, va, vb)) return false;
    c.f1 = f1;
    c.f2 = f2;
    c.polygon = P;
    return true;
  }

  /// The new faces' corners: convex, within the limit, no more defects than old_defects; fills
  /// straight_new_ (changed vertices' straight corners) and c.corner_cost.
  template <class Delta>
  bool corners_ok(Candidate& c, const Delta& delta, int old_defects) {
    straight_new_.clear();
    int new_defects = 0;
    c.corner_cost = 0;
    for (const auto& f : c.faces) {
      const int k = static_cast<int>(f.size());
      angles_.resize(static_cast<size_t>(k));
      int g = 0;
      for (int t = 0; t < k; ++t) {
        const VertexHandle v = f[static_cast<size_t>(t)];
        const double a = CageGeometry::angle_of(pos(f[static_cast<size_t>((t + k - 1) % k)]), pos(v),
                                                pos(f[static_cast<size_t>((t + 1) % k)]), geo_.normal(v));
        if (classify_corner(a, o_.corners) == CornerKind::NonConvex) return false;
        const bool s = straight(a);
        if (delta(v) != 0) straight_new_.emplace_back(v, s);
        const bool t_corner = s && !m_.is_boundary(v) && valence(v) + delta(v) == 3;
        angles_[static_cast<size_t>(t)] = t_corner ? -1.0 : a / kDeg;
        g += t_corner ? 0 : 1;
      }
      new_defects += g != 4 ? 1 : 0;
      for (double a : angles_) {
        if (a < 0) continue;
        if (a < 90.0 - o_.max_corner_dev_deg) return false;
        if (g == 4 && a > 90.0 + o_.max_corner_dev_deg) return false;
        if (g == 4) c.corner_cost += (a - 90.0) * (a - 90.0);
      }
    }
    return new_defects <= old_defects;
  }

  const PolyMesh& m_;
  const CageGeometry& geo_;
  const SurfaceIndex& M_;
  const EdgeRotationOptions& o_;
  const std::vector<int>& cost_;  // per vertex, vertex_cost now
  double max_dist_ = 0;
  std::vector<VertexHandle> polygon_, changed_;
  std::vector<double> angles_;
  std::vector<std::pair<VertexHandle, bool>> straight_new_;
  std::vector<std::vector<VertexHandle>> old_faces_;
  std::vector<Vec3d> new_samples_, old_samples_;
};

}  // namespace

namespace {
/// vertex_cost of every vertex (0 on the boundary and for isolated vertices).
std::vector<int> vertex_costs(const PolyMesh& cage, const CageGeometry& geo) {
  std::vector<int> cost(cage.n_vertices(), 0);
  for (auto v : cage.vertices()) {
    if (cage.is_boundary(v) || cage.is_isolated(v)) continue;
    bool s = false;
    for (auto h : cage.vih_range(v))
      if (cage.face_handle(h).is_valid()) s = s || straight(geo.corner_angle(h));
    cost[static_cast<size_t>(v.idx())] = vertex_cost(static_cast<int>(cage.valence(v)), s);
  }
  return cost;
}

int sum(const std::vector<int>& v) {
  int s = 0;
  for (int x : v) s += x;
  return s;
}
}  // namespace

int valence_cost(const PolyMesh& cage, const SurfaceIndex& M) {
  const CageGeometry geo(cage, &M);
  return sum(vertex_costs(cage, geo));
}

EdgeRotationStats rotate_edges(PolyMesh& cage, const SurfaceIndex& M, const EdgeRotationOptions& o) {
  if (!(o.max_corner_dev_deg > 0) || o.max_corner_dev_deg > 90.0)
    throw UsageError("rotate_edges: max_corner_dev_deg must be in (0, 90]");
  EdgeRotationStats st;
  cage.garbage_collection();
  // Edges worth evaluating: all in the first pass, then those near the last pass's rotations.
  std::vector<char> near(cage.n_vertices(), 1);
  for (int pass = 0; pass < o.max_passes; ++pass) {
    check_interrupt();
    const CageGeometry geo(cage, &M);
    const std::vector<int> cost = vertex_costs(cage, geo);
    if (pass == 0) st.cost_before = sum(cost);
    Evaluator eval(cage, geo, M, o, cost);
    std::vector<Candidate> cands;
    for (auto e : cage.edges()) {
      const HalfedgeHandle h = cage.halfedge_handle(e, 0);
      if (!near[static_cast<size_t>(cage.from_vertex_handle(h).idx())] &&
          !near[static_cast<size_t>(cage.to_vertex_handle(h).idx())])
        continue;
      Candidate c = eval.best_for(e);
      if (c.gain > 0) cands.push_back(std::move(c));
    }
    std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
      if (a.gain != b.gain) return a.gain > b.gain;
      return a.corner_cost < b.corner_cost;
    });
    // Disjoint per pass: a candidate's gain depends on the valences of its polygon's vertices and
    // on the corners of their faces.
    std::vector<char> used(cage.n_vertices(), 0);
    int applied = 0;
    for (const Candidate& c : cands) {
      bool free = true;
      for (auto v : c.polygon)
        for (auto w : cage.vv_range(v)) free = free && !used[static_cast<size_t>(w.idx())];
      if (!free) continue;
      if (!replace_faces(cage, {c.f1, c.f2}, c.faces)) continue;
      for (auto v : c.polygon) used[static_cast<size_t>(v.idx())] = 1;
      ++applied;
    }
    st.passes = pass + 1;
    st.rotations += applied;
    // Vertices keep their indices through the collection (none is deleted).
    std::fill(near.begin(), near.end(), 0);
    for (size_t v = 0; v < used.size(); ++v)
      if (used[v])
        for (auto w : cage.vv_range(VertexHandle(static_cast<int>(v)))) {
          near[static_cast<size_t>(w.idx())] = 1;
          for (auto x : cage.vv_range(w)) near[static_cast<size_t>(x.idx())] = 1;
        }
    cage.garbage_collection();
    if (applied == 0) break;
  }
  st.cost_after = valence_cost(cage, M);
  return st;
}

}  // namespace qc
