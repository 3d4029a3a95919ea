// Merging and splitting of cage faces (paper §3.4.1).
#include "remesh/post/merge_split.h"

#include "core/errors.h"
#include "core/progress.h"
#include "core/geometry.h"
#include "core/constants.h"
#include "remesh/post/t_vertices.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>
#include <vector>

namespace qc {

namespace {

FaceQuality quality_of(const std::vector<double>& angles, const CornerOptions& o) {
  FaceQuality q;
  int perp = 0;
  for (double a : angles) {
    switch (classify_corner(a, o)) {
      case CornerKind::Perpendicular: ++perp; break;
      case CornerKind::Flat: break;  // T-vertices are not penalised (§3.4.1)
      case CornerKind::NonConvex: ++q.nonconvex; break;
      case CornerKind::Other: ++q.other; break;
    }
  }
  q.perpendicular_defect = std::abs(4 - perp);
  return q;
}

/// Sum over non-flat corners of |θ - 90°| in degrees (tie-break: rectangularity).
double rect_deviation(const std::vector<double>& angles, const CornerOptions& o) {
  double s = 0;
  for (double a : angles)
    if (classify_corner(a, o) != CornerKind::Flat) s += std::abs(a / kDeg - 90.0);
  return s;
}

int count_nonconvex(const CageGeometry& geo, const CornerOptions& o) {
  int n = 0;
  for (auto f : geo.cage().faces())
    for (auto h : geo.cage().fh_range(f))
      if (classify_corner(geo.corner_angle(h), o) == CornerKind::NonConvex) ++n;
  return n;
}
}  // namespace

bool FaceQuality::better_than(const FaceQuality& q) const {
  return std::tie(nonconvex, perpendicular_defect, other) < std::tie(q.nonconvex, q.perpendicular_defect, q.other);
}

FaceQuality face_quality(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  std::vector<double> a;
  for (auto h : geo.cage().fh_range(f)) a.push_back(geo.corner_angle(h));
  return quality_of(a, o);
}

// ---------------------------------------------------------------------------------------------
// Merging (§3.4.1): "An edge is removed if the quality of the resulting face is superior to the
// quality of the two faces before the merge."

namespace {
/// Corner angles by halfedge while the positions and the normals stay fixed (the merges only
/// remove edges, and `geo` keeps each normal once computed): an angle is a function of the
/// corner's three vertices, kept with them and computed again only when they changed (the
/// corner's face was merged). Each value is the one geo.corner_angle returns, computed at the
/// same first request.
class CornerAngleCache {
 public:
  explicit CornerAngleCache(const CageGeometry& geo) : geo_(geo) {}
  double operator()(HalfedgeHandle h) {
    const PolyMesh& m = geo_.cage();
    const std::size_t i = static_cast<std::size_t>(h.idx());
    if (i >= e_.size()) e_.resize(std::max(i + 1, m.n_halfedges()));
    Entry& x = e_[i];
    const int prev = m.from_vertex_handle(h).idx(), at = m.to_vertex_handle(h).idx();
    const int next = m.to_vertex_handle(m.next_halfedge_handle(h)).idx();
    if (x.prev != prev || x.at != at || x.next != next) {
      x = {prev, at, next, geo_.corner_angle(h)};
    }
    return x.angle;
  }

 private:
  struct Entry {
    int prev = -1, at = -1, next = -1;
    double angle = 0;
  };
  const CageGeometry& geo_;
  std::vector<Entry> e_;
};

/// The paper's rule (§3.4.1), in passes: every candidate edge scored by the penalty decrease of
/// its merge, the independent best ones removed.
void merge_by_quality(PolyMesh& cage, const CageGeometry& geo, CornerAngleCache& angle, const SurfaceIndex& M,
                      const MergeOptions& o, double max_distance, MergeStats& st) {
  std::vector<int> mark;
  std::vector<double> a0, a1, am;  // corner angles of the two faces and of the merged one
  for (int pass = 0; pass < 64; ++pass) {
    check_interrupt();
    struct Cand {
      int gain;
      int edge;
    };
    std::vector<Cand> cands;
    mark.assign(cage.n_vertices(), 0);
    for (auto e : cage.edges()) {
      if (geo.is_feature(e)) continue;
      const HalfedgeHandle h0 = cage.halfedge_handle(e, 0), h1 = cage.halfedge_handle(e, 1);
      const FaceHandle f0 = cage.face_handle(h0), f1 = cage.face_handle(h1);
      if (!f0.is_valid() || !f1.is_valid() || f0 == f1) continue;
      const VertexHandle v0 = cage.from_vertex_handle(h0), v1 = cage.to_vertex_handle(h0);
      if (cage.valence(v0) < 3 || cage.valence(v1) < 3) continue;
      const int n0 = static_cast<int>(cage.valence(f0)), n1 = static_cast<int>(cage.valence(f1));
      if (n0 + n1 - 2 > o.max_face_vertices) continue;
      // The two faces must share exactly the two endpoints (simple merged face).
      for (auto v : cage.fv_range(f0)) mark[v.idx()] = e.idx() + 1;
      int common = 0;
      for (auto v : cage.fv_range(f1)) common += mark[v.idx()] == e.idx() + 1 ? 1 : 0;
      if (common != 2) continue;
      a0.clear();
      a1.clear();
      am.clear();
      for (auto h : cage.fh_range(f0)) a0.push_back(angle(h));
      for (auto h : cage.fh_range(f1)) a1.push_back(angle(h));
      const HalfedgeHandle p0 = cage.prev_halfedge_handle(h0), p1 = cage.prev_halfedge_handle(h1);
      // Corners of the merged face: all but the endpoints' from each face, plus the two sums.
      for (auto h : cage.fh_range(f0))
        if (h != h0 && h != p0) am.push_back(angle(h));
      for (auto h : cage.fh_range(f1))
        if (h != h1 && h != p1) am.push_back(angle(h));
      am.push_back(angle(h0) + angle(p1));  // at v1
      am.push_back(angle(p0) + angle(h1));  // at v0
      // An endpoint of valence 3 keeps only two edges: allowed only when its merged corner is flat
      // (it is then dissolved), never as a bent valence-2 vertex.
      if (!cage.is_boundary(v1) && cage.valence(v1) == 3 &&
          classify_corner(am[am.size() - 2], o.corners) != CornerKind::Flat)
        continue;
      if (!cage.is_boundary(v0) && cage.valence(v0) == 3 && classify_corner(am.back(), o.corners) != CornerKind::Flat)
        continue;
      const FaceQuality q0 = quality_of(a0, o.corners), q1 = quality_of(a1, o.corners),
                        qm = quality_of(am, o.corners);
      // "Superior to the quality of the two faces" (§3.4.1): strictly better than the worse face and
      // not worse than the better one (a triangle next to a perfect quad may become a rectangle with
      // a T-vertex corner, which is not penalised; two perfect quads never merge).
      const FaceQuality& worse = q0.better_than(q1) ? q1 : q0;
      const FaceQuality& better = q0.better_than(q1) ? q0 : q1;
      if (!(qm.better_than(worse) && !better.better_than(qm))) continue;
      // Fidelity (ours): the merged face must stay close to M; on fillets a merged face spans
      // more of the curve and its chord error is the cage's Hausdorff distance.
      if (max_distance > 0) {
        Vec3d c(0, 0, 0);
        int n = 0;
        for (auto v : cage.fv_range(f0)) {
          c += cage.point(v);
          ++n;
        }
        for (auto v : cage.fv_range(f1))
          if (v != v0 && v != v1) {
            c += cage.point(v);
            ++n;
          }
        if (!M.within(c / n, max_distance)) continue;
      }
      cands.push_back({q0.penalty() + q1.penalty() - qm.penalty(), e.idx()});
    }
    if (cands.empty()) break;
    std::sort(cands.begin(), cands.end(), [](const Cand& a, const Cand& b) {
      return a.gain != b.gain ? a.gain > b.gain : a.edge < b.edge;
    });
    std::vector<char> touched(cage.n_faces(), 0);
    int merged = 0;
    for (const Cand& c : cands) {
      const EdgeHandle e(c.edge);
      if (cage.status(e).deleted()) continue;
      const FaceHandle f0 = cage.face_handle(cage.halfedge_handle(e, 0));
      const FaceHandle f1 = cage.face_handle(cage.halfedge_handle(e, 1));
      if (touched[f0.idx()] || touched[f1.idx()]) continue;
      if (!cage.is_simple_link(e)) continue;
      touched[f0.idx()] = touched[f1.idx()] = 1;
      cage.remove_edge(e);
      ++merged;
    }
    st.passes = pass + 1;
    st.merges += merged;
    if (merged == 0) break;
  }
}

/// The second stage: triangle pairs that form a convex quad. Returns the merges.
int merge_triangle_pairs(PolyMesh& cage, const CageGeometry& geo, CornerAngleCache& angle, const MergeOptions& o) {
  int pair_merges = 0;
  // Beyond the paper's rule (§5: "heuristic rules that try to split or merge them"): two
  // triangles that form a convex quad (every corner below max_pair_corner_deg, none flat or
  // reflex) are merged even when the quad is not more rectangular; the relaxation then squares it.
  // Best quads first (smallest sum of |θ - 90°|), ties by edge index; independent per pass.
  for (int pass = 0; pass < 8; ++pass) {
    struct PairCand {
      double dev;
      int edge;
    };
    std::vector<PairCand> cands;
    for (auto e : cage.edges()) {
      if (geo.is_feature(e)) continue;
      const HalfedgeHandle h0 = cage.halfedge_handle(e, 0), h1 = cage.halfedge_handle(e, 1);
      const FaceHandle f0 = cage.face_handle(h0), f1 = cage.face_handle(h1);
      if (!f0.is_valid() || !f1.is_valid() || f0 == f1) continue;
      if (cage.valence(f0) != 3 || cage.valence(f1) != 3) continue;
      const VertexHandle v0 = cage.from_vertex_handle(h0), v1 = cage.to_vertex_handle(h0);
      if (cage.valence(v0) < 4 && !cage.is_boundary(v0)) continue;
      if (cage.valence(v1) < 4 && !cage.is_boundary(v1)) continue;
      const VertexHandle a = cage.to_vertex_handle(cage.next_halfedge_handle(h0));
      const VertexHandle b = cage.to_vertex_handle(cage.next_halfedge_handle(h1));
      if (a == b) continue;
      {  // the two triangles must not be folded against each other (planar enough quad)
        const Vec3d pv0 = cage.point(v0), pv1 = cage.point(v1);
        Vec3d n0 = OpenMesh::cross(pv1 - pv0, cage.point(a) - pv0), n1 = OpenMesh::cross(cage.point(b) - pv0, pv1 - pv0);
        if (n0.norm() <= 0 || n1.norm() <= 0) continue;
        if (OpenMesh::dot(n0.normalized(), n1.normalized()) < std::cos(o.max_pair_fold_deg * kDeg)) continue;
      }
      const HalfedgeHandle p0 = cage.prev_halfedge_handle(h0), p1 = cage.prev_halfedge_handle(h1);
      const double am[4] = {angle(h0) + angle(p1), angle(cage.next_halfedge_handle(h0)),
                            angle(p0) + angle(h1), angle(cage.next_halfedge_handle(h1))};
      bool ok = true;
      double dev = 0;
      for (double x : am) {
        if (x / kDeg >= o.max_pair_corner_deg || x <= 0) ok = false;
        dev += std::abs(x / kDeg - 90.0);
      }
      if (ok) cands.push_back({dev, e.idx()});
    }
    if (cands.empty()) break;
    std::sort(cands.begin(), cands.end(), [](const PairCand& x, const PairCand& y) {
      return x.dev != y.dev ? x.dev < y.dev : x.edge < y.edge;
    });
    std::vector<char> touched(cage.n_faces(), 0);
    int merged = 0;
    for (const PairCand& c : cands) {
      const EdgeHandle e(c.edge);
      if (cage.status(e).deleted()) continue;
      const FaceHandle f0 = cage.face_handle(cage.halfedge_handle(e, 0));
      const FaceHandle f1 = cage.face_handle(cage.halfedge_handle(e, 1));
      if (touched[f0.idx()] || touched[f1.idx()] || !cage.is_simple_link(e)) continue;
      touched[f0.idx()] = touched[f1.idx()] = 1;
      cage.remove_edge(e);
      ++merged;
    }
    pair_merges += merged;
    if (merged == 0) break;
  }
  return pair_merges;
}
}  // namespace

MergeStats merge_faces(PolyMesh& cage, const SurfaceIndex& M, const MergeOptions& o) {
  MergeStats st;
  CageGeometry geo(cage, &M);
  const double max_distance =
      o.max_surface_distance_rel_diag > 0 && M.num_triangles() > 0
          ? o.max_surface_distance_rel_diag * (M.bbox_max() - M.bbox_min()).norm()
          : 0.0;
  CornerAngleCache angle(geo);
  merge_by_quality(cage, geo, angle, M, o, max_distance, st);
  if (o.merge_triangle_pairs) st.pair_merges = merge_triangle_pairs(cage, geo, angle, o);
  if (o.dissolve_valence2) st.dissolved = dissolve_valence2_vertices(cage, geo, o.corners);
  cage.garbage_collection();
  return st;
}

// ---------------------------------------------------------------------------------------------
// Splitting (§3.4.1): "we remove the remaining non-convex corners by splitting the corresponding
// non-convex faces into convex ones. Here a simple heuristic finds the most rectangular
// decomposition of a non-convex face."

namespace {
struct P2 {
  double x, y;
};
P2 operator-(P2 a, P2 b) { return {a.x - b.x, a.y - b.y}; }
double cross2(P2 a, P2 b) { return a.x * b.y - a.y * b.x; }

double angle2(P2 prev, P2 at, P2 next) {
  const P2 a = prev - at, b = next - at;
  double ang = std::atan2(cross2(b, a), b.x * a.x + b.y * a.y);
  if (ang < 0) ang += 2 * kPi;
  return ang;
}

double signed_area(const std::vector<P2>& p) {
  double s = 0;
  for (std::size_t i = 0; i < p.size(); ++i) s += cross2(p[i], p[(i + 1) % p.size()]);
  return 0.5 * s;
}

std::vector<double> angles2(const std::vector<P2>& p) {
  std::vector<double> a(p.size());
  for (std::size_t i = 0; i < p.size(); ++i)
    a[i] = angle2(p[(i + p.size() - 1) % p.size()], p[i], p[(i + 1) % p.size()]);
  return a;
}

/// Proper intersection of segments ab and cd (touching at endpoints does not count).
bool segments_cross(P2 a, P2 b, P2 c, P2 d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  return ((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0));
}

struct SplitChoice {
  bool valid = false;
  int r = -1;          // index of the reflex vertex in the face loop
  int j = -1;          // chord to vertex j, or -1 with a new point on edge (e_from, e_from+1)
  int e_from = -1;
  double s = 0;        // parameter of the new point on that edge
  int penalty = std::numeric_limits<int>::max();
  double deviation = std::numeric_limits<double>::infinity();
};

/// Evaluates the chord r -> (vertex j | new point X on edge k) of polygon p; updates best.
/// The face in 3D for the tangent-plane test of a split: vertex positions and normals (on M).
struct Face3 {
  std::vector<Vec3d> p, n;
};

/// Non-convex corners of the sub-polygon `idx` of f (index -1: the new vertex x with normal nx),
/// each measured in its vertex's tangent plane as the rest of post-processing measures them.
int tangent_nonconvex(const Face3& f, const std::vector<int>& idx, const Vec3d& x, const Vec3d& nx,
                      const CornerOptions& o) {
  const int m = static_cast<int>(idx.size());
  auto pos = [&](int i) { return idx[i] < 0 ? x : f.p[idx[i]]; };
  int n = 0;
  for (int i = 0; i < m; ++i) {
    const double a = CageGeometry::angle_of(pos((i + m - 1) % m), pos(i), pos((i + 1) % m), idx[i] < 0 ? nx : f.n[idx[i]]);
    n += classify_corner(a, o) == CornerKind::NonConvex ? 1 : 0;
  }
  return n;
}

void evaluate_chord(const std::vector<P2>& p, const Face3& f3, int r, int j, int k, double s, P2 X,
                    const CornerOptions& o, int nonconvex_face, SplitChoice* best) {
  const int n = static_cast<int>(p.size());
  const P2 R = p[r];
  const P2 T = j >= 0 ? p[j] : X;
  // The chord must not cross any edge of the polygon and must run inside it.
  for (int i = 0; i < n; ++i) {
    const int i2 = (i + 1) % n;
    if (i == r || i2 == r) continue;
    if (j >= 0 && (i == j || i2 == j)) continue;
    if (j < 0 && i == k) continue;
    if (segments_cross(R, T, p[i], p[i2])) return;
  }
  // Sub-polygons: A = r .. t (forward), B = t .. r (forward), as indices into p (-1: X).
  std::vector<int> ia, ib;
  if (j >= 0) {
    for (int i = r;; i = (i + 1) % n) {
      ia.push_back(i);
      if (i == j) break;
    }
    for (int i = j;; i = (i + 1) % n) {
      ib.push_back(i);
      if (i == r) break;
    }
  } else {
    // X lies on edge k -> k+1.
    for (int i = r;; i = (i + 1) % n) {
      ia.push_back(i);
      if (i == k) break;
    }
    ia.push_back(-1);
    ib.push_back(-1);
    for (int i = (k + 1) % n;; i = (i + 1) % n) {
      ib.push_back(i);
      if (i == r) break;
    }
  }
  if (ia.size() < 3 || ib.size() < 3) return;
  std::vector<P2> A, B;
  for (int i : ia) A.push_back(i < 0 ? X : p[i]);
  for (int i : ib) B.push_back(i < 0 ? X : p[i]);
  if (signed_area(A) <= 0 || signed_area(B) <= 0) return;
  const std::vector<double> aa = angles2(A), ab = angles2(B);
  const FaceQuality qa = quality_of(aa, o), qb = quality_of(ab, o);
  if (qa.nonconvex + qb.nonconvex >= nonconvex_face) return;  // must remove a non-convex corner
  // The same in the tangent planes: a split that is fine in the face's plane can leave a folded
  // triangle on a bent face (corners like 358° / 1° / 171°), which `stats` counts as flipped.
  Vec3d x3(0, 0, 0), nx(0, 0, 0);
  if (j < 0) {
    const int k2 = (k + 1) % n;
    x3 = (1.0 - s) * f3.p[k] + s * f3.p[k2];
    nx = f3.n[k] + f3.n[k2];
    if (nx.norm() > 0) nx.normalize();
  }
  if (tangent_nonconvex(f3, ia, x3, nx, o) + tangent_nonconvex(f3, ib, x3, nx, o) >= nonconvex_face) return;
  const int pen = qa.penalty() + qb.penalty();
  const double dev = rect_deviation(aa, o) + rect_deviation(ab, o);
  if (pen < best->penalty || (pen == best->penalty && dev < best->deviation - 1e-9)) {
    best->valid = true;
    best->r = r;
    best->j = j;
    best->e_from = k;
    best->s = s;
    best->penalty = pen;
    best->deviation = dev;
  }
}

/// Splits f once if possible; returns the new face (or invalid). *added_vertex set when a vertex
/// was inserted on an edge.
FaceHandle split_once(PolyMesh& cage, CageGeometry& geo, FaceHandle f, const FaceSplitOptions& o, bool* added_vertex) {
  *added_vertex = false;
  std::vector<HalfedgeHandle> hs;  // hs[i] ends at vertex i
  for (auto h : cage.fh_range(f)) hs.push_back(h);
  const int n = static_cast<int>(hs.size());
  if (n < 4) return FaceHandle();
  // 2D frame: the face's Newell normal (consistent with the cage orientation).
  Vec3d nn(0, 0, 0);
  for (auto h : hs) nn += OpenMesh::cross(cage.point(cage.from_vertex_handle(h)), cage.point(cage.to_vertex_handle(h)));
  if (nn.norm() <= 0) return FaceHandle();
  nn.normalize();
  Vec3d t1 = std::abs(nn[0]) < 0.9 ? OpenMesh::cross(nn, Vec3d(1, 0, 0)) : OpenMesh::cross(nn, Vec3d(0, 1, 0));
  t1.normalize();
  const Vec3d t2 = OpenMesh::cross(nn, t1);
  std::vector<P2> p(n);
  std::vector<Vec3d> p3(n);
  for (int i = 0; i < n; ++i) {
    p3[i] = cage.point(cage.to_vertex_handle(hs[i]));
    p[i] = {OpenMesh::dot(p3[i], t1), OpenMesh::dot(p3[i], t2)};
  }
  std::vector<double> ang(n);
  Face3 f3;
  f3.p = p3;
  for (int i = 0; i < n; ++i) f3.n.push_back(geo.normal(cage.to_vertex_handle(hs[i])));
  int nonconvex = 0;
  for (int i = 0; i < n; ++i) {
    ang[i] = geo.corner_angle(hs[i]);
    if (classify_corner(ang[i], o.corners) == CornerKind::NonConvex) ++nonconvex;
  }
  if (nonconvex == 0) return FaceHandle();
  SplitChoice best;
  for (int r = 0; r < n; ++r) {
    if (classify_corner(ang[r], o.corners) != CornerKind::NonConvex) continue;
    const int rp = (r + n - 1) % n, rn = (r + 1) % n;
    for (int j = 0; j < n; ++j) {
      if (j == r || j == rp || j == rn) continue;
      evaluate_chord(p, f3, r, j, -1, 0, {0, 0}, o.corners, nonconvex, &best);
    }
    // Continuations of the two edges at r.
    const P2 dirs[2] = {p[r] - p[rp], p[r] - p[rn]};
    for (const P2& d : dirs) {
      double best_t = std::numeric_limits<double>::infinity();
      int hit = -1;
      double hit_s = 0;
      for (int k = 0; k < n; ++k) {
        const int k2 = (k + 1) % n;
        if (k == r || k2 == r) continue;
        const P2 e = p[k2] - p[k];
        const double den = cross2(d, e);
        if (std::abs(den) < 1e-300) continue;
        const P2 w = p[k] - p[r];
        const double t = cross2(w, e) / den;  // along d
        const double s = cross2(w, d) / den;  // along e
        if (t > 1e-12 && s >= 0 && s <= 1 && t < best_t) {
          best_t = t;
          hit = k;
          hit_s = s;
        }
      }
      if (hit < 0) continue;
      const int k2 = (hit + 1) % n;
      if (hit_s < o.snap_fraction) {
        if (hit != rp && hit != rn && hit != r) evaluate_chord(p, f3, r, hit, -1, 0, {0, 0}, o.corners, nonconvex, &best);
      } else if (hit_s > 1 - o.snap_fraction) {
        if (k2 != rp && k2 != rn && k2 != r) evaluate_chord(p, f3, r, k2, -1, 0, {0, 0}, o.corners, nonconvex, &best);
      } else {
        const P2 X{p[hit].x + hit_s * (p[k2].x - p[hit].x), p[hit].y + hit_s * (p[k2].y - p[hit].y)};
        evaluate_chord(p, f3, r, -1, hit, hit_s, X, o.corners, nonconvex, &best);
      }
    }
  }
  if (!best.valid) return FaceHandle();
  const HalfedgeHandle hr = hs[best.r];
  VertexHandle target;
  if (best.j >= 0) {
    target = cage.to_vertex_handle(hs[best.j]);
  } else {
    const HalfedgeHandle he = hs[(best.e_from + 1) % n];  // from vertex e_from to e_from+1
    const EdgeHandle e = cage.edge_handle(he);
    const bool feat = geo.is_feature(e);
    const Vec3d x = (1.0 - best.s) * p3[best.e_from] + best.s * p3[(best.e_from + 1) % n];
    target = cage.add_vertex(geo.project(x));
    set_new_vertex_props(cage, target, feat ? 1 : 0);
    cage.split_edge_copy(e, target);
    *added_vertex = true;
  }
  const HalfedgeHandle next = outgoing_in_face(cage, f, target);
  if (!next.is_valid()) return FaceHandle();
  const HalfedgeHandle nh = cage.insert_edge(hr, next);
  set_new_edge_props(cage, cage.edge_handle(nh));
  const FaceHandle f0 = cage.face_handle(nh), f1 = cage.face_handle(cage.opposite_halfedge_handle(nh));
  return f0 == f ? f1 : f0;
}
}  // namespace

FaceSplitStats split_nonconvex_faces(PolyMesh& cage, const SurfaceIndex& M, const FaceSplitOptions& o) {
  FaceSplitStats st;
  CageGeometry geo(cage, &M);
  st.nonconvex_before = count_nonconvex(geo, o.corners);
  std::vector<FaceHandle> work;
  for (auto f : cage.faces()) work.push_back(f);
  std::vector<int> splits_of;  // per original face id: splits used (new faces inherit the budget)
  splits_of.assign(cage.n_faces(), 0);
  std::vector<int> root(cage.n_faces());
  std::iota(root.begin(), root.end(), 0);
  for (std::size_t i = 0; i < work.size(); ++i) {
    check_interrupt();
    const FaceHandle f = work[i];
    if (cage.status(f).deleted()) continue;
    const int rt = root[f.idx()];
    if (splits_of[rt] >= o.max_splits_per_face) continue;
    bool added = false;
    const FaceHandle g = split_once(cage, geo, f, o, &added);
    if (!g.is_valid()) continue;
    ++st.splits;
    st.vertices_added += added ? 1 : 0;
    ++splits_of[rt];
    if (root.size() <= static_cast<std::size_t>(g.idx())) root.resize(g.idx() + 1, 0);
    root[g.idx()] = rt;
    work.push_back(f);
    work.push_back(g);
  }
  cage.garbage_collection();
  CageGeometry after(cage, &M);
  st.nonconvex_after = count_nonconvex(after, o.corners);
  return st;
}

}  // namespace qc
