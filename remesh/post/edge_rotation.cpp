// Edge rotation (ours, see edge_rotation.h): chords of two- and three-face polygons re-chosen
// where that lowers the irregular-vertex cost.
#include "remesh/post/edge_rotation.h"

#include "core/constants.h"
#include "core/errors.h"
#include "core/parallel.h"
#include "core/progress.h"
#include "remesh/face_loop.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <vector>

namespace qc {

namespace {

using Loop = std::vector<VertexHandle>;
using Chord = std::pair<VertexHandle, VertexHandle>;

/// A region's faces re-split: the new faces' vertex loops.
struct Candidate {
  std::vector<FaceHandle> region;                    // the faces replaced (2 or 3)
  Loop polygon;                                      // the union's vertices
  std::vector<Loop> faces;                           // as many loops as region faces
  std::vector<Chord> chords, inner;                  // new and removed edges
  std::vector<Loop> old_faces;                       // the region's faces now
  int gain = 0;                                      // cost drop (+ defect drop in a defect region)
  int defect_drop = 0;                               // defect faces before - after
  double corner_cost = 0;                            // Σ (θ − 90°)² over new geometric corners, deg²
};

/// A region: two faces across an edge, or three in a path; the union's boundary and inner edges.
struct Region {
  std::vector<FaceHandle> faces;
  Loop polygon;
  std::vector<Chord> inner;
  std::vector<Loop> old_faces;
  int defects = 0, triangles = 0;
};

/// What every evaluator of one pass reads: per vertex its valence and whether the valence must
/// stay (boundary, feature corner or junction; no rotation changes that), the cost now, the
/// distance bound.
struct PassData {
  std::vector<int> valence;
  std::vector<char> blocked;
  const std::vector<int>* cost = nullptr;
  double max_dist = 0;
};

PassData pass_data(const PolyMesh& m, const CageGeometry& geo, const SurfaceIndex& M, const EdgeRotationOptions& o,
                   const std::vector<int>& cost) {
  PassData d;
  d.valence.resize(m.n_vertices());
  d.blocked.resize(m.n_vertices());
  for (auto v : m.vertices()) {
    d.valence[static_cast<size_t>(v.idx())] = static_cast<int>(m.valence(v));
    d.blocked[static_cast<size_t>(v.idx())] = valence_is_fixed(m, geo, v);
  }
  d.cost = &cost;
  d.max_dist = o.max_surface_distance_rel_diag > 0 && M.num_triangles() > 0
                   ? o.max_surface_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm()
                   : 0.0;
  return d;
}

/// Evaluates regions of one pass (the mesh is not edited meanwhile). Holds scratch space: one per
/// thread. Reads the geometry's cached normals only, so several may run at once once the normals
/// of the regions' vertices are computed.
class Evaluator {
 public:
  Evaluator(const PolyMesh& m, const CageGeometry& geo, const SurfaceIndex& M, const EdgeRotationOptions& o,
            const PassData& d)
      : m_(m), geo_(geo), M_(M), o_(o), cost_(*d.cost), valence_(d.valence), blocked_(d.blocked), max_dist_(d.max_dist) {}

  /// The best re-split of the faces `faces` (an edge-connected path) across the inner halfedges
  /// `inner` (one per shared edge), or gain 0.
  Candidate best_for(const std::vector<FaceHandle>& faces, const std::vector<HalfedgeHandle>& inner) {
    Candidate best;
    // The valence changes sum to zero, so a cheaper re-split lowers a vertex of valence >= 5 and
    // raises one of valence <= 3 (a T-vertex raised to 4 costs nothing), or raises a valence-3
    // vertex that is no T-vertex (the one lowered may become a T-vertex): regions with neither
    // are skipped.
    bool high = false, low = false, costly_low = false;
    for (auto f : faces)
      for (auto v : m_.fv_range(f)) {
        const size_t i = static_cast<size_t>(v.idx());
        if (blocked_[i]) continue;
        high = high || valence_[i] >= 5;
        low = low || valence_[i] <= 3;
        costly_low = costly_low || (valence_[i] <= 3 && cost_[i] > 0);
      }
    // A region with min_region_defects defect faces may also be re-split for fewer defects at no
    // valence cost (a triangle beside a pentagon: two quads).
    int region_defects = 0;
    if (o_.min_region_defects > 0)
      for (auto f : faces) region_defects += defect(f);
    defects_here_ = o_.min_region_defects > 0 && region_defects >= o_.min_region_defects;
    if (!((high && low) || costly_low || defects_here_)) return best;
    Region r;
    if (!make_region(faces, inner, r)) return best;
    taken_.clear();
    // Without a costly vertex of valence >= 5 at an inner edge (the only vertices that lose one),
    // the cost can only drop at a chord's end on a valence-3 vertex that is no T-vertex.
    bool inner_high = false;
    for (const Chord& e : r.inner)
      for (VertexHandle v : {e.first, e.second}) {
        const size_t i = static_cast<size_t>(v.idx());
        inner_high = inner_high || (!blocked_[i] && valence_[i] >= 5);
      }
    auto lowers = [&](const Chord& c) {
      for (VertexHandle v : {c.first, c.second}) {
        const size_t i = static_cast<size_t>(v.idx());
        if (!blocked_[i] && valence_[i] <= 3 && cost_[i] > 0) return true;
      }
      return false;
    };
    const int n = static_cast<int>(r.polygon.size());
    for (int i = 0; i < n; ++i)
      for (int j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;  // adjacent along the polygon
        const Chord c1(r.polygon[static_cast<size_t>(i)], r.polygon[static_cast<size_t>(j)]);
        const bool c1_lowers = inner_high || lowers(c1) || defects_here_;
        if (r.inner.size() == 1 && !c1_lowers) continue;
        if (r.inner.size() == 1 && !promising(r, &c1, 1)) continue;
        Loop A(r.polygon.begin() + i, r.polygon.begin() + j + 1), B;
        for (int t = j; t != i + n + 1; ++t) B.push_back(r.polygon[static_cast<size_t>(t % n)]);
        if (r.inner.size() == 1) {
          consider(r, {c1}, {A, B});
          continue;
        }
        for (int side = 0; side < 2; ++side) {
          const Loop& S = side == 0 ? A : B;
          const Loop& other = side == 0 ? B : A;
          const int k = static_cast<int>(S.size());
          for (int u = 0; u < k; ++u)
            for (int w = u + 2; w < k; ++w) {
              if (u == 0 && w == k - 1) continue;
              const Chord c2(S[static_cast<size_t>(u)], S[static_cast<size_t>(w)]);
              if (!c1_lowers && !lowers(c2)) continue;
              const Chord pair[2] = {c1, c2};
              if (!promising(r, pair, 2)) continue;
              Loop S1(S.begin() + u, S.begin() + w + 1), S2;
              for (int t = w; t != u + k + 1; ++t) S2.push_back(S[static_cast<size_t>(t % k)]);
              consider(r, {c1, c2}, {other, S1, S2});
            }
        }
      }
    for (auto& c : taken_)
      if (c.gain > best.gain || (c.gain == best.gain && c.corner_cost < best.corner_cost)) best = std::move(c);
    if (best.gain > 0) {
      best.inner = r.inner;
      best.old_faces = r.old_faces;
    }
    return best;
  }

  /// The distance test of the header comment (the costliest, run on the candidates about to be
  /// applied only).
  bool close_enough(const Candidate& c) { return max_dist_ <= 0 || close_to_M(c); }

 private:
  int valence(VertexHandle v) const { return valence_[static_cast<size_t>(v.idx())]; }

  Vec3d pos(VertexHandle v) const { return m_.point(v); }

  static bool same(const Chord& a, const Chord& b) {
    return (a.first == b.first && a.second == b.second) || (a.first == b.second && a.second == b.first);
  }

  /// The union's boundary loop (simple, at most 12 vertices) and the old faces' figures.
  bool make_region(const std::vector<FaceHandle>& faces, const std::vector<HalfedgeHandle>& inner, Region& r) const {
    r.faces = faces;
    for (auto h : inner) {
      if (m_.is_boundary(m_.edge_handle(h)) || geo_.is_feature(m_.edge_handle(h))) return false;
      r.inner.emplace_back(m_.from_vertex_handle(h), m_.to_vertex_handle(h));
    }
    auto crosses = [&](HalfedgeHandle h) {
      for (auto g : inner)
        if (h == g || h == m_.opposite_halfedge_handle(g)) return true;
      return false;
    };
    HalfedgeHandle start;
    for (auto h : m_.fh_range(faces[0]))
      if (!crosses(h)) {
        start = h;
        break;
      }
    if (!start.is_valid()) return false;
    std::vector<HalfedgeHandle> loop;
    if (!merged_face_loop(m_, start, crosses, 12, loop)) return false;
    size_t expected = 0;
    for (auto f : faces) expected += m_.valence(f);
    if (loop.size() + 2 * inner.size() != expected) return false;
    for (auto h : loop) r.polygon.push_back(m_.from_vertex_handle(h));
    for (size_t i = 0; i < r.polygon.size(); ++i)
      for (size_t j = i + 1; j < r.polygon.size(); ++j)
        if (r.polygon[i] == r.polygon[j]) return false;
    for (auto f : faces) {
      Loop l;
      for (auto v : m_.fv_range(f)) l.push_back(v);
      r.triangles += l.size() == 3 ? 1 : 0;
      r.old_faces.push_back(std::move(l));
      r.defects += defect(f);
    }
    return true;
  }

  /// Evaluates one re-split and keeps it in taken_ when the rules but the distance test take it.
  void consider(const Region& r, std::vector<Chord> chords, std::vector<Loop> faces) {
    // The re-split that gives back the old faces (same chords) is not a change.
    bool all_old = true;
    for (const Chord& c : chords) {
      bool old = false;
      for (const Chord& e : r.inner) old = old || same(c, e);
      all_old = all_old && old;
    }
    if (all_old) return;
    Candidate c;
    c.faces = std::move(faces);
    if (!evaluate(r, chords, c)) return;
    c.chords = std::move(chords);
    taken_.push_back(std::move(c));
  }
  Vec3d centroid(const std::vector<VertexHandle>& f) const {
    Vec3d c(0, 0, 0);
    for (auto v : f) c += pos(v);
    return c / static_cast<double>(f.size());
  }
  /// Samples of faces split by chords: the chords' quarter points, each face's vertex centroid and
  /// the midpoints between it and the face's vertices.
  void samples(const std::vector<Loop>& faces, const std::vector<Chord>& chords, std::vector<Vec3d>& out) const {
    for (const Chord& c : chords)
      for (double t : {0.25, 0.5, 0.75}) out.push_back((1 - t) * pos(c.first) + t * pos(c.second));
    for (const auto& f : faces) {
      const Vec3d c = centroid(f);
      out.push_back(c);
      for (auto v : f) out.push_back(0.5 * (c + pos(v)));
    }
  }
  /// Distance from p to the faces, each a fan of triangles around its vertex centroid.
  double distance_to_faces(const Vec3d& p, const std::vector<Loop>& faces) const {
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
  /// Are the candidate's new faces as close to M as the region's old ones, in both directions, or
  /// within max_dist_? From the faces to M: the samples' distance to M. From M to the faces: the
  /// closest points on M of both sample sets, their distance to the faces (a fold of the old faces
  /// over a ridge of M is not cut off).
  bool close_to_M(const Candidate& c) {
    const std::vector<Loop>& faces = c.faces;
    std::vector<Vec3d>& sn = new_samples_;
    std::vector<Vec3d>& so = old_samples_;
    sn.clear();
    so.clear();
    samples(faces, c.chords, sn);
    samples(c.old_faces, c.inner, so);
    double to_M_new = 0, to_M_old = 0, from_M_new = 0, from_M_old = 0;
    auto visit = [&](const Vec3d& p, double* to_M) {
      const ClosestPoint cp = M_.closest(p);
      *to_M = std::max(*to_M, cp.distance);
      from_M_new = std::max(from_M_new, distance_to_faces(cp.point, faces));
      from_M_old = std::max(from_M_old, distance_to_faces(cp.point, c.old_faces));
    };
    for (const Vec3d& p : sn) visit(p, &to_M_new);
    for (const Vec3d& p : so) visit(p, &to_M_old);
    return to_M_new <= std::max(max_dist_, to_M_old) && from_M_new <= std::max(max_dist_, from_M_old);
  }

  /// Faces of the mesh as they are: geometric corner count != 4.
  int defect(FaceHandle f) const {
    return geometric_corner_count(m_, geo_, f, [&](VertexHandle v) { return valence(v); }) != 4 ? 1 : 0;
  }

  /// Does v have a straight corner in a face outside the region?
  bool straight_outside(VertexHandle v, const Region& r) const {
    for (auto h : m_.vih_range(v)) {
      const FaceHandle f = m_.face_handle(h);
      if (!f.is_valid() || std::find(r.faces.begin(), r.faces.end(), f) != r.faces.end()) continue;
      if (is_straight_corner(geo_.corner_angle(h))) return true;
    }
    return false;
  }

  /// Valence change of v under the last promising() call: the inner edges' ends lose one, the
  /// chords' ends gain one.
  int valence_delta(VertexHandle v) const {
    for (size_t i = 0; i < changed_.size(); ++i)
      if (changed_[i] == v) return deltas_[i];
    return 0;
  }

  /// The valence rules, and an upper bound of the gain from valences alone (a new valence 3 may
  /// be a T-vertex) above 0: most chords stop here, before any face is built or angle measured.
  /// Fills changed_ / deltas_ (the vertices whose valence changes, by how much) and before_ (their
  /// cost now).
  bool promising(const Region& r, const Chord* chords, int n_chords) {
    changed_.clear();
    deltas_.clear();
    auto add = [&](VertexHandle v, int d) {
      for (size_t i = 0; i < changed_.size(); ++i)
        if (changed_[i] == v) {
          deltas_[i] += d;
          return;
        }
      changed_.push_back(v);
      deltas_.push_back(d);
    };
    for (int c = 0; c < n_chords; ++c) add(chords[c].first, 1), add(chords[c].second, 1);
    for (const Chord& e : r.inner) add(e.first, -1), add(e.second, -1);
    size_t k = 0;
    for (size_t i = 0; i < changed_.size(); ++i)
      if (deltas_[i] != 0) changed_[k] = changed_[i], deltas_[k++] = deltas_[i];
    changed_.resize(k);
    deltas_.resize(k);
    before_ = 0;
    int least_after = 0;
    for (size_t i = 0; i < k; ++i) {
      const VertexHandle v = changed_[i];
      const int val = valence(v) + deltas_[i];
      if (val < 3 || blocked_[static_cast<size_t>(v.idx())]) return false;
      before_ += cost_[static_cast<size_t>(v.idx())];
      least_after += val == 3 ? 0 : std::abs(val - 4);
    }
    return least_after < before_ || (defects_here_ && least_after <= before_);
  }

  /// The region re-split by `chords` into c.faces, right after promising(r, chords) held: fills c
  /// and returns true when it is taken by the rules of the header comment but the distance test
  /// (close_enough, run on the candidates about to be applied).
  bool evaluate(const Region& r, const std::vector<Chord>& chords, Candidate& c) {
    // No more triangles than before (an all-quad cage stays all-quad).
    int triangles = 0;
    for (const Loop& f : c.faces) triangles += f.size() == 3 ? 1 : 0;
    if (triangles > r.triangles) return false;
    // A chord may be an old inner edge (three faces: one of the two kept), never another edge.
    for (const Chord& e : chords) {
      bool old = false;
      for (const Chord& i : r.inner) old = old || same(e, i);
      if (!old && m_.find_halfedge(e.first, e.second).is_valid()) return false;
    }
    // Defects of the new faces, and of the faces outside the region at a vertex whose valence
    // changes (a T-vertex raised to valence 4 turns its T-face into a pentagon; a vertex lowered
    // to 3 with a straight corner outside makes that face a T-face).
    if (!corners_ok(c, r.defects - outside_defect_change(r))) return false;
    int after = 0;
    for (VertexHandle v : changed_) {
      bool new_s = straight_outside(v, r);
      for (const auto& [w, st] : straight_new_)
        if (w == v) new_s = new_s || st;
      after += irregularity_of(valence(v) + valence_delta(v), new_s);
    }
    c.gain = before_ - after;
    if (defects_here_) {
      if (c.gain < 0) return false;
      c.gain += c.defect_drop;
    }
    if (c.gain <= 0) return false;
    c.region = r.faces;
    c.polygon = r.polygon;
    return true;
  }

  /// How many more of the faces outside the region that hold a vertex whose valence changes are
  /// defects after the change than now.
  int outside_defect_change(const Region& r) {
    outside_.clear();
    for (VertexHandle v : changed_)
      for (auto f : m_.vf_range(v))
        if (std::find(r.faces.begin(), r.faces.end(), f) == r.faces.end() &&
            std::find(outside_.begin(), outside_.end(), f) == outside_.end())
          outside_.push_back(f);
    int change = 0;
    for (FaceHandle f : outside_) {
      const int now = geometric_corner_count(m_, geo_, f, [&](VertexHandle v) { return valence(v); });
      const int after = geometric_corner_count(m_, geo_, f, [&](VertexHandle v) { return valence(v) + valence_delta(v); });
      change += (after != 4 ? 1 : 0) - (now != 4 ? 1 : 0);
    }
    return change;
  }

  /// The new faces' corners: convex, within the limit, no more defects than old_defects; fills
  /// straight_new_ (changed vertices' straight corners) and c.corner_cost.
  bool corners_ok(Candidate& c, int old_defects) {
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
        const int delta = valence_delta(v);
        if (delta != 0) straight_new_.emplace_back(v, is_straight_corner(a));
        const bool t_corner = is_t_vertex_corner(m_.is_boundary(v), valence(v) + delta, a);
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
    c.defect_drop = old_defects - new_defects;
    return new_defects <= old_defects;
  }

  const PolyMesh& m_;
  const CageGeometry& geo_;
  const SurfaceIndex& M_;
  const EdgeRotationOptions& o_;
  const std::vector<int>& cost_;       // per vertex, irregularity_cost now
  const std::vector<int>& valence_;    // per vertex
  const std::vector<char>& blocked_;   // per vertex: its valence must stay
  double max_dist_ = 0;
  std::vector<VertexHandle> changed_;
  std::vector<int> deltas_;
  int before_ = 0;
  bool defects_here_ = false;  // the region holds two or more defect faces (best_for)
  std::vector<FaceHandle> outside_;
  std::vector<Candidate> taken_;  // re-splits of the current region
  std::vector<double> angles_;
  std::vector<std::pair<VertexHandle, bool>> straight_new_;
  std::vector<Vec3d> new_samples_, old_samples_;
};

}  // namespace

namespace {
std::vector<int> vertex_costs(const PolyMesh& cage, const CageGeometry& geo) {
  std::vector<int> cost(cage.n_vertices(), 0);
  for (auto v : cage.vertices()) cost[static_cast<size_t>(v.idx())] = irregularity_cost(cage, geo, v);
  return cost;
}

int sum(const std::vector<int>& v) {
  int s = 0;
  for (int x : v) s += x;
  return s;
}
}  // namespace

namespace {
bool is_near(const PolyMesh& m, FaceHandle f, const std::vector<char>& near) {
  for (auto v : m.fv_range(f))
    if (near[static_cast<size_t>(v.idx())]) return true;
  return false;
}

/// The best re-split of every region (two faces across an edge, three in a path through a middle
/// face) that touches a `near` vertex and lowers the cost, in edge then face index order whatever
/// the thread count.
void collect_candidates(const PolyMesh& cage, const CageGeometry& geo, const SurfaceIndex& M,
                        const EdgeRotationOptions& o, const PassData& data, const std::vector<char>& near,
                        std::vector<Candidate>& out) {
  std::vector<int> edges, faces;
  for (auto e : cage.edges()) {
    if (cage.is_boundary(e) || geo.is_feature(e)) continue;
    const HalfedgeHandle h = cage.halfedge_handle(e, 0);
    const FaceHandle f1 = cage.face_handle(h), f2 = cage.face_handle(cage.opposite_halfedge_handle(h));
    if (f1 != f2 && (is_near(cage, f1, near) || is_near(cage, f2, near))) edges.push_back(e.idx());
  }
  if (o.max_region_faces >= 3)
    for (auto f : cage.faces())
      if (is_near(cage, f, near)) faces.push_back(f.idx());
  // Normals of the regions' vertices first (lazily cached, one writer per vertex), then the
  // evaluations, which only read them.
  std::vector<char> seen(cage.n_vertices(), 0);
  std::vector<VertexHandle> warm;
  auto add = [&](VertexHandle x) {
    if (!seen[static_cast<size_t>(x.idx())]) seen[static_cast<size_t>(x.idx())] = 1, warm.push_back(x);
  };
  for (auto v : cage.vertices())
    if (near[static_cast<size_t>(v.idx())])
      for (auto w : cage.vv_range(v)) {
        add(w);
        for (auto x : cage.vv_range(w)) add(x);
      }
  parallel_for(o.threads, static_cast<int>(warm.size()), [&](int i) { geo.normal(warm[static_cast<size_t>(i)]); });
  const int ne = static_cast<int>(edges.size()), n = ne + static_cast<int>(faces.size());
  std::vector<std::vector<Candidate>> found(static_cast<size_t>(n));
  constexpr int kChunk = 64;
  parallel_for(o.threads, (n + kChunk - 1) / kChunk, [&](int chunk) {
    Evaluator eval(cage, geo, M, o, data);
    for (int i = chunk * kChunk; i < std::min(n, (chunk + 1) * kChunk); ++i) {
      auto keep = [&](Candidate c) {
        if (c.gain > 0) found[static_cast<size_t>(i)].push_back(std::move(c));
      };
      if (i < ne) {
        const HalfedgeHandle h = cage.halfedge_handle(EdgeHandle(edges[static_cast<size_t>(i)]), 0);
        keep(eval.best_for({cage.face_handle(h), cage.face_handle(cage.opposite_halfedge_handle(h))}, {h}));
        continue;
      }
      const FaceHandle f(faces[static_cast<size_t>(i - ne)]);
      std::vector<HalfedgeHandle> hs;
      for (auto h : cage.fh_range(f))
        if (!cage.is_boundary(cage.edge_handle(h)) && !geo.is_feature(cage.edge_handle(h)))
          hs.push_back(cage.opposite_halfedge_handle(h));
      for (size_t a = 0; a < hs.size(); ++a)
        for (size_t b = a + 1; b < hs.size(); ++b) {
          const FaceHandle fa = cage.face_handle(hs[a]), fb = cage.face_handle(hs[b]);
          if (fa != fb && fa != f && fb != f) keep(eval.best_for({fa, f, fb}, {hs[a], hs[b]}));
        }
    }
  });
  for (auto& list : found)
    for (auto& c : list) out.push_back(std::move(c));
}
}  // namespace

int valence_cost(const PolyMesh& cage, const SurfaceIndex& M) {
  const CageGeometry geo(cage, &M);
  return sum(vertex_costs(cage, geo));
}

EdgeRotationStats rotate_edges(PolyMesh& cage, const SurfaceIndex& M, const EdgeRotationOptions& o) {
  if (!(o.max_corner_dev_deg > 0) || o.max_corner_dev_deg > 90.0 || o.max_region_faces < 2 ||
      o.max_region_faces > 3)
    throw UsageError("rotate_edges: max_corner_dev_deg must be in (0, 90], max_region_faces 2 or 3");
  EdgeRotationStats st;
  cage.garbage_collection();
  // Edges worth evaluating: all in the first pass, then those near the last pass's rotations.
  std::vector<char> near(cage.n_vertices(), 1), used;
  std::vector<int> cost;
  // One geometry for all passes: vertices never move; the normals of the vertices whose faces
  // changed are computed again.
  CageGeometry geo(cage, &M);
  PassData data;
  int last_total = 0;        // the summed cost after the previous pass
  bool defect_gain = false;  // the previous pass applied a re-split with fewer defect faces
  for (int pass = 0; pass < o.max_passes; ++pass) {
    check_interrupt();
    // Costs change only at the vertices of the last pass's polygons (their valences and corners).
    if (pass == 0) {
      cost = vertex_costs(cage, geo);
      st.cost_before = sum(cost);
      last_total = st.cost_before;
    } else {
      for (size_t v = 0; v < used.size(); ++v)
        if (used[v]) cost[v] = irregularity_cost(cage, geo, VertexHandle(static_cast<int>(v)));
      // A pass that lowered neither the cost nor any defect ends the rotation: the gain leaves out
      // a vertex that loses an inner edge and gains a chord (its valence stays, its straight
      // corner may not), so re-splits can claim gains the measured cost does not show, and cycle.
      const int total = sum(cost);
      if (total >= last_total && !defect_gain) break;
      last_total = total;
    }
    defect_gain = false;
    if (pass == 0) {
      data = pass_data(cage, geo, M, o, cost);
    } else {
      for (size_t v = 0; v < used.size(); ++v)
        if (used[v]) data.valence[v] = static_cast<int>(cage.valence(VertexHandle(static_cast<int>(v))));
    }
    Evaluator eval(cage, geo, M, o, data);
    std::vector<Candidate> cands;
    collect_candidates(cage, geo, M, o, data, near, cands);
    std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
      if (a.gain != b.gain) return a.gain > b.gain;
      return a.corner_cost < b.corner_cost;
    });
    // Disjoint per pass: a candidate's gain depends on the valences of its polygon's vertices and
    // on the corners of their faces.
    used.assign(cage.n_vertices(), 0);
    int applied = 0;
    for (const Candidate& c : cands) {
      bool free = true;
      for (auto v : c.polygon)
        for (auto w : cage.vv_range(v)) free = free && !used[static_cast<size_t>(w.idx())];
      if (!free || !eval.close_enough(c)) continue;
      if (!replace_faces(cage, c.region, c.faces)) continue;
      for (auto v : c.polygon) used[static_cast<size_t>(v.idx())] = 1;
      defect_gain = defect_gain || c.defect_drop > 0;
      ++applied;
    }
    st.passes = pass + 1;
    st.rotations += applied;
    // Vertices keep their indices through the collection (none is deleted).
    for (size_t v = 0; v < used.size(); ++v)
      if (used[v]) geo.invalidate_around(VertexHandle(static_cast<int>(v)));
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
  for (size_t v = 0; v < used.size(); ++v)
    if (used[v]) cost[v] = irregularity_cost(cage, geo, VertexHandle(static_cast<int>(v)));
  st.cost_after = sum(cost);
  return st;
}

}  // namespace qc
