// Post-processing: merging and splitting (paper §3.4.1), the single entry point running all phases
// (§3.4.1, §3.4.2) and face-count control (issue 6).
#include "remesh/post/postprocess.h"

#include "core/errors.h"
#include "core/geometry.h"
#include "core/progress.h"
#include "core/constants.h"

#include <algorithm>
#include <chrono>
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

void set_new_vertex_props(PolyMesh& m, VertexHandle v, int feature_kind) {
  OpenMesh::VPropHandleT<int> fv;
  if (m.get_property_handle(fv, prop::kFeatureVertex)) m.property(fv, v) = feature_kind;
  OpenMesh::VPropHandleT<int> ii;
  if (m.get_property_handle(ii, prop::kInputIndex)) m.property(ii, v) = -1;
  OpenMesh::VPropHandleT<double> cs;
  if (m.get_property_handle(cs, prop::kCornerSharpness)) m.property(cs, v) = 0.0;
  OpenMesh::VPropHandleT<bool> tv;
  if (m.get_property_handle(tv, prop::kTVertex)) m.property(tv, v) = false;
}

void set_new_edge_props(PolyMesh& m, EdgeHandle e) {
  OpenMesh::EPropHandleT<bool> fe;
  if (m.get_property_handle(fe, prop::kFeatureEdge)) m.property(fe, e) = false;
  OpenMesh::EPropHandleT<double> cs;
  if (m.get_property_handle(cs, prop::kCreaseSharpness)) m.property(cs, e) = 0.0;
}

HalfedgeHandle outgoing_in_face(const PolyMesh& m, FaceHandle f, VertexHandle v) {
  for (auto h : m.fh_range(f))
    if (m.from_vertex_handle(h) == v) return h;
  return HalfedgeHandle();
}

int count_quads(const PolyMesh& m) {
  int n = 0;
  for (auto f : m.faces()) n += m.valence(f) == 4 ? 1 : 0;
  return n;
}

int count_nonconvex(const CageGeometry& geo, const CornerOptions& o) {
  int n = 0;
  for (auto f : geo.cage().faces())
    for (auto h : geo.cage().fh_range(f))
      if (classify_corner(geo.corner_angle(h), o) == CornerKind::NonConvex) ++n;
  return n;
}

double face_area(const PolyMesh& m, FaceHandle f) {
  Vec3d s(0, 0, 0);
  for (auto h : m.fh_range(f)) s += OpenMesh::cross(m.point(m.from_vertex_handle(h)), m.point(m.to_vertex_handle(h)));
  return 0.5 * s.norm();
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

MergeStats merge_faces(PolyMesh& cage, const SurfaceIndex& M, const MergeOptions& o) {
  MergeStats st;
  CageGeometry geo(cage, &M);
  const double max_distance =
      o.max_surface_distance > 0 && M.num_triangles() > 0 ? o.max_surface_distance * (M.bbox_max() - M.bbox_min()).norm() : 0.0;
  std::vector<int> mark;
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
      std::vector<double> a0, a1, am;
      for (auto h : cage.fh_range(f0)) a0.push_back(geo.corner_angle(h));
      for (auto h : cage.fh_range(f1)) a1.push_back(geo.corner_angle(h));
      const HalfedgeHandle p0 = cage.prev_halfedge_handle(h0), p1 = cage.prev_halfedge_handle(h1);
      // Corners of the merged face: all but the endpoints' from each face, plus the two sums.
      for (auto h : cage.fh_range(f0))
        if (h != h0 && h != p0) am.push_back(geo.corner_angle(h));
      for (auto h : cage.fh_range(f1))
        if (h != h1 && h != p1) am.push_back(geo.corner_angle(h));
      am.push_back(geo.corner_angle(h0) + geo.corner_angle(p1));  // at v1
      am.push_back(geo.corner_angle(p0) + geo.corner_angle(h1));  // at v0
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
  if (o.merge_triangle_pairs) {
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
        const double am[4] = {geo.corner_angle(h0) + geo.corner_angle(p1), geo.corner_angle(cage.next_halfedge_handle(h0)),
                              geo.corner_angle(p0) + geo.corner_angle(h1), geo.corner_angle(cage.next_halfedge_handle(h1))};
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
      st.pair_merges += merged;
      if (merged == 0) break;
    }
  }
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

// ---------------------------------------------------------------------------------------------
// Face-count control

long isotropic_vertices_for_target(long vertices_used, long faces_obtained, long target_faces) {
  if (vertices_used <= 0 || faces_obtained <= 0 || target_faces <= 0)
    throw UsageError("isotropic_vertices_for_target: counts must be positive");
  const double r = std::clamp(static_cast<double>(target_faces) / static_cast<double>(faces_obtained), 0.125, 8.0);
  return std::max(4L, std::lround(static_cast<double>(vertices_used) * r));
}

namespace {
/// The geometric sides of face f: chains of halfedges between its non-flat corners (a quad, or a
/// T-face whose other corners are flat T-vertex corners, §3.4.2, has four). False when f has a
/// non-convex corner or fewer than three non-flat corners.
bool geometric_sides(const PolyMesh& cage, const CageGeometry& geo, FaceHandle f, const CornerOptions& o,
                     std::vector<std::vector<HalfedgeHandle>>& sides) {
  sides.clear();
  std::vector<HalfedgeHandle> hs;
  std::vector<char> flat;  // flat[i]: the corner at from_vertex(hs[i]) is flat
  for (auto h : cage.fh_range(f)) hs.push_back(h);
  const std::size_t k = hs.size();
  int corners = 0;
  for (std::size_t i = 0; i < k; ++i) {
    const double a = geo.corner_angle(hs[(i + k - 1) % k]);
    if (a > kPi + o.flat_tolerance_deg * kDeg) return false;
    flat.push_back(a >= kPi - o.flat_tolerance_deg * kDeg ? 1 : 0);
    corners += flat.back() ? 0 : 1;
  }
  if (corners < 3) return false;
  std::size_t first = 0;
  while (flat[first]) ++first;
  for (std::size_t j = 0; j < k; ++j) {
    const std::size_t i = (first + j) % k;
    if (!flat[i]) sides.emplace_back();
    sides.back().push_back(hs[i]);
  }
  return true;
}

/// End of a midline on one geometric side: the side's flat vertex nearest its middle (arc length)
/// when that lies within the middle `snap` fraction of the side, else the point at the middle of
/// the edge holding it (a new vertex there).
struct MidlineEnd {
  VertexHandle existing;  // valid: end at this flat vertex
  HalfedgeHandle edge;    // else: split this halfedge's edge at parameter t from its from-vertex
  double t = 0.5;
};

MidlineEnd plan_midline_end(const PolyMesh& cage, const std::vector<HalfedgeHandle>& side, double snap) {
  MidlineEnd end;
  double total = 0;
  for (auto h : side) total += cage.calc_edge_length(h);
  double best_off = snap * 0.5 * total, s = 0;
  for (std::size_t i = 0; i + 1 < side.size(); ++i) {
    s += cage.calc_edge_length(side[i]);
    if (std::abs(s - 0.5 * total) <= best_off) {
      best_off = std::abs(s - 0.5 * total);
      end.existing = cage.to_vertex_handle(side[i]);
    }
  }
  if (end.existing.is_valid()) return end;
  s = 0;
  for (auto h : side) {
    const double l = cage.calc_edge_length(h);
    if (s + l >= 0.5 * total || h == side.back()) {
      end.edge = h;
      end.t = side.size() == 1 || l <= 0 ? 0.5 : std::clamp((0.5 * total - s) / l, 0.0, 1.0);
      return end;
    }
    s += l;
  }
  return end;
}

VertexHandle apply_midline_end(PolyMesh& cage, CageGeometry& geo, const MidlineEnd& end) {
  if (end.existing.is_valid()) return end.existing;
  const EdgeHandle e = cage.edge_handle(end.edge);
  const Vec3d a = cage.point(cage.from_vertex_handle(end.edge)), b = cage.point(cage.to_vertex_handle(end.edge));
  const VertexHandle u = cage.add_vertex(geo.project(a + (b - a) * end.t));
  set_new_vertex_props(cage, u, cage.is_boundary(e) ? 1 : 0);
  cage.split_edge_copy(e, u);
  return u;
}

/// Splits face `best` (four geometric corners, see geometric_sides) along its longer midline, the
/// segment between the middles of its two longer opposite sides, and extends the new T-vertices'
/// sequences (§3.4.2) with at most `budget` faces in all. A flat vertex near a side's middle ends
/// the midline instead of a new vertex (it stops being a T-vertex). Returns the faces added (0: no
/// split, because a side's middle lies on a tagged feature edge or the two ends share an edge).
int insert_sequence_through(PolyMesh& cage, CageGeometry& geo, FaceHandle best, int budget, const AdjustOptions& o) {
  std::vector<std::vector<HalfedgeHandle>> sides;
  if (!geometric_sides(cage, geo, best, o.corners, sides) || sides.size() != 4) return 0;
  auto length = [&](int i) {
    double l = 0;
    for (auto h : sides[i]) l += cage.calc_edge_length(h);
    return l;
  };
  const int a = length(0) + length(2) >= length(1) + length(3) ? 0 : 1;
  constexpr double kSnap = 0.4;  // flat vertices within the middle 40% of a side end the midline
  const MidlineEnd ea = plan_midline_end(cage, sides[a], kSnap), eb = plan_midline_end(cage, sides[a + 2], kSnap);
  for (const MidlineEnd* e : {&ea, &eb})
    if (!e->existing.is_valid() && geo.is_tagged_feature(cage.edge_handle(e->edge))) return 0;
  if (ea.existing.is_valid() && eb.existing.is_valid() && cage.find_halfedge(ea.existing, eb.existing).is_valid())
    return 0;
  const VertexHandle ua = apply_midline_end(cage, geo, ea);
  const VertexHandle ub = apply_midline_end(cage, geo, eb);
  // Halfedge of `best` ending at ua, and the one starting at ub.
  HalfedgeHandle in_a;
  for (auto h : cage.fh_range(best))
    if (cage.to_vertex_handle(h) == ua) in_a = h;
  const HalfedgeHandle out_b = outgoing_in_face(cage, best, ub);
  const HalfedgeHandle nh = cage.insert_edge(in_a, out_b);
  set_new_edge_props(cage, cage.edge_handle(nh));
  int added = 1;
  geo.invalidate();
  for (VertexHandle u : {ua, ub}) {
    if (added >= budget) break;
    TVertex t;
    if (cage.valence(u) != 3 || !is_t_vertex(geo, u, o.corners, &t)) continue;
    bool met = false, boundary = false;
    added += extend_one_sequence(cage, geo, t, o.extend, budget - added, &met, &boundary);
  }
  return added;
}

/// Splits the face `tri` with three or with five or more geometric corners (its sides may hold
/// flat T-vertices) into one quad per corner around a new centre vertex, Catmull-Clark style:
/// each side's middle (a flat vertex near it, else a new vertex, as for midlines) is joined to the
/// centroid of the corners projected onto M, or to `centre` (a point of M) when given; then a face
/// with four corners is split too. New side vertices are T-vertices of the neighbours,
/// whose sequences are extended (§3.4.2) with at most `budget` faces in all. Returns the faces
/// added (0: a side's middle lies on a tagged feature edge).
int split_face_into_quads(PolyMesh& cage, CageGeometry& geo, FaceHandle tri, int budget, const AdjustOptions& o,
                          const Vec3d* centre = nullptr) {
  std::vector<std::vector<HalfedgeHandle>> sides;
  if (!geometric_sides(cage, geo, tri, o.corners, sides) || (sides.size() == 4 && !centre)) return 0;
  constexpr double kSnap = 0.4;  // as in insert_sequence_through
  std::vector<MidlineEnd> ends;
  for (const auto& side : sides) {
    ends.push_back(plan_midline_end(cage, side, kSnap));
    if (!ends.back().existing.is_valid() && geo.is_tagged_feature(cage.edge_handle(ends.back().edge))) return 0;
  }
  Vec3d centroid(0, 0, 0);
  for (const auto& side : sides)
    centroid += cage.point(cage.from_vertex_handle(side.front())) / static_cast<double>(sides.size());
  std::vector<VertexHandle> mids;
  const int old_vertices = static_cast<int>(cage.n_vertices());
  for (const MidlineEnd& e : ends) mids.push_back(apply_midline_end(cage, geo, e));
  const VertexHandle c = cage.add_vertex(centre ? *centre : geo.project(centroid));
  set_new_vertex_props(cage, c, 0);
  cage.split(tri, c);  // a fan of triangles around c
  std::vector<EdgeHandle> spokes;
  for (auto h : cage.voh_range(c)) {
    set_new_edge_props(cage, cage.edge_handle(h));
    const VertexHandle u = cage.to_vertex_handle(h);
    if (std::find(mids.begin(), mids.end(), u) == mids.end()) spokes.push_back(cage.edge_handle(h));
  }
  for (EdgeHandle e : spokes) cage.remove_edge(e);
  int added = static_cast<int>(sides.size()) - 1;
  geo.invalidate();
  for (VertexHandle u : mids) {
    if (added >= budget) break;
    TVertex t;
    if (u.idx() < old_vertices) continue;  // an existing flat vertex: no longer a T-vertex
    if (cage.valence(u) != 3 || !is_t_vertex(geo, u, o.corners, &t)) continue;
    bool met = false, boundary = false;
    added += extend_one_sequence(cage, geo, t, o.extend, budget - added, &met, &boundary);
  }
  return added;
}

int insert_sequence_once(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  FaceHandle best;
  double best_area = -1;
  for (auto f : cage.faces()) {
    if (cage.valence(f) != 4 || (f.idx() < static_cast<int>(tried.size()) && tried[f.idx()])) continue;
    const double a = face_area(cage, f);
    if (a > best_area && is_regular_quad_face(geo, f, o.corners)) {
      best_area = a;
      best = f;
    }
  }
  if (!best.is_valid()) return -1;
  if (tried.size() < cage.n_faces()) tried.resize(cage.n_faces(), 0);
  tried[best.idx()] = 1;
  return insert_sequence_through(cage, geo, best, budget, o);
}

/// Removes one straight chain of edges through the smallest regular quad (merging the quad pairs
/// along it). Returns faces removed.
/// Returns -1 when no candidate face is left.
int remove_chain_once(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  FaceHandle best;
  double best_area = std::numeric_limits<double>::infinity();
  for (auto f : cage.faces()) {
    if (cage.valence(f) != 4 || (f.idx() < static_cast<int>(tried.size()) && tried[f.idx()])) continue;
    const double a = face_area(cage, f);
    if (a < best_area && is_regular_quad_face(geo, f, o.corners)) {
      best_area = a;
      best = f;
    }
  }
  if (!best.is_valid()) return -1;
  if (tried.size() < cage.n_faces()) tried.resize(cage.n_faces(), 0);
  tried[best.idx()] = 1;
  std::vector<HalfedgeHandle> hs;
  for (auto h : cage.fh_range(best)) hs.push_back(h);
  // Merge across the long sides: the chain runs along them.
  const double l02 = cage.calc_edge_length(hs[0]) + cage.calc_edge_length(hs[2]);
  const double l13 = cage.calc_edge_length(hs[1]) + cage.calc_edge_length(hs[3]);
  HalfedgeHandle start = l02 >= l13 ? hs[0] : hs[1];
  auto usable_edge = [&](HalfedgeHandle h) {
    const EdgeHandle e = cage.edge_handle(h);
    if (geo.is_feature(e)) return false;
    return cage.valence(cage.face_handle(h)) == 4 && cage.valence(cage.opposite_face_handle(h)) == 4;
  };
  auto pass_through = [&](HalfedgeHandle in) {
    const VertexHandle w = cage.to_vertex_handle(in);
    return !cage.is_boundary(w) && cage.valence(w) == 4 && !geo.on_feature(w) &&
           crossing_is_straight(cage, in, o.corners);
  };
  if (!usable_edge(start)) return 0;
  std::vector<HalfedgeHandle> chain{start};
  // Forward.
  HalfedgeHandle h = start;
  while (static_cast<int>(chain.size()) < budget && pass_through(h)) {
    const HalfedgeHandle nx = cage.next_halfedge_handle(cage.opposite_halfedge_handle(cage.next_halfedge_handle(h)));
    if (!usable_edge(nx) || std::find(chain.begin(), chain.end(), nx) != chain.end()) break;
    chain.push_back(nx);
    h = nx;
  }
  // Backward (prepend): walk from the start's origin against the direction.
  h = cage.opposite_halfedge_handle(start);
  while (static_cast<int>(chain.size()) < budget && pass_through(h)) {
    const HalfedgeHandle nx = cage.next_halfedge_handle(cage.opposite_halfedge_handle(cage.next_halfedge_handle(h)));
    const HalfedgeHandle fw = cage.opposite_halfedge_handle(nx);
    if (!usable_edge(nx) || std::find(chain.begin(), chain.end(), fw) != chain.end()) break;
    chain.insert(chain.begin(), fw);
    h = nx;
  }
  // Chain ends: a vertex of valence 3 (boundary or interior) is left with two edges, which must be
  // straight so that it can be dissolved; otherwise the chain is shortened. Valence >= 4 ends keep
  // their vertex (interior ones become T-vertices).
  auto remaining_straight = [&](VertexHandle w, EdgeHandle removed) {
    std::vector<Vec3d> d;
    for (auto oh : cage.voh_range(w))
      if (cage.edge_handle(oh) != removed) d.push_back(cage.point(cage.to_vertex_handle(oh)) - cage.point(w));
    if (d.size() != 2 || d[0].norm() <= 0 || d[1].norm() <= 0) return false;
    const double ang = std::acos(std::clamp(OpenMesh::dot(d[0], d[1]) / (d[0].norm() * d[1].norm()), -1.0, 1.0));
    return std::abs(ang / kDeg - 180.0) <= o.corners.flat_tolerance_deg;
  };
  bool dissolve_start = false, dissolve_end = false;
  while (!chain.empty()) {
    const VertexHandle w = cage.to_vertex_handle(chain.back());
    if (cage.valence(w) != 3) break;
    if (remaining_straight(w, cage.edge_handle(chain.back()))) {
      dissolve_end = true;
      break;
    }
    chain.pop_back();
  }
  while (!chain.empty()) {
    const VertexHandle w = cage.from_vertex_handle(chain.front());
    if (cage.valence(w) != 3) break;
    if (remaining_straight(w, cage.edge_handle(chain.front()))) {
      dissolve_start = true;
      break;
    }
    chain.erase(chain.begin());
  }
  if (chain.empty()) return 0;
  EdgeSequence seq;
  seq.halfedges = chain;
  seq.end_is_boundary = dissolve_end;  // "dissolve the end": remove_sequence checks flatness again
  return remove_sequence(cage, geo, seq, dissolve_start, o.corners);
}
int insert_sequence(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  for (;;) {
    const int r = insert_sequence_once(cage, geo, budget, o, tried);
    if (r != 0) return std::max(r, 0);
  }
}

int remove_chain(PolyMesh& cage, CageGeometry& geo, int budget, const AdjustOptions& o, std::vector<char>& tried) {
  for (;;) {
    const int r = remove_chain_once(cage, geo, budget, o, tried);
    if (r != 0) return std::max(r, 0);
  }
}

/// Largest distance to M over the sample points of the polygon p (in order): its vertex centroid,
/// its edge midpoints and the centroids of its fan triangles from p[0]. When that estimate exceeds
/// `dense_above`, each fan triangle is also sampled on a barycentric grid of step 1/8 (42 points
/// per triangle): on a curved n-gon the largest distance is often off the centroids.
/// `start`: a face of M near the polygon (or invalid) for the first sample's query.
double fan_error(const std::vector<Vec3d>& p, const SurfaceIndex& M, double dense_above, FaceHandle start) {
  const size_t k = p.size();
  Vec3d c(0, 0, 0);
  for (const auto& q : p) c += q;
  // Each sample starts its query at the previous sample's face, the first at `start`
  // (closest_from: the same answer as closest, found sooner for neighbouring points).
  FaceHandle hint = start;
  auto distance = [&](const Vec3d& q) {
    const ClosestPoint cp = M.closest_from(q, hint);
    if (cp.location.face.is_valid()) hint = cp.location.face;
    return cp.distance;
  };
  double e = distance(c / static_cast<double>(k));
  for (size_t i = 0; i < k; ++i) e = std::max(e, distance(0.5 * (p[i] + p[(i + 1) % k])));
  for (size_t i = 1; i + 1 < k; ++i) e = std::max(e, distance((p[0] + p[i] + p[i + 1]) / 3.0));
  if (e <= dense_above) return e;
  constexpr int kSteps = 8;
  for (size_t i = 1; i + 1 < k; ++i)
    for (int u = 0; u <= kSteps; ++u)
      for (int w = 0; u + w <= kSteps; ++w) {
        const int r = kSteps - u - w;
        if (u == kSteps || w == kSteps || r == kSteps) continue;  // the triangle's corners
        const Vec3d q = (p[0] * r + p[i] * u + p[i + 1] * w) / static_cast<double>(kSteps);
        e = std::max(e, distance(q));
      }
  return e;
}

/// fan_error of the face as written, its queries started at the face of M that `geo` knows for
/// the face's first corner (the cage's prop::kSurfaceLocation or a later walk).
double face_surface_error(const CageGeometry& geo, const SurfaceIndex& M, FaceHandle f, double dense_above) {
  return fan_error(face_polygon(geo.cage(), f), M, dense_above, geo.surface_face(f));
}
}  // namespace

FidelityStats refine_far_faces(PolyMesh& cage, const SurfaceIndex& M, const FidelityOptions& o) {
  if (!(o.max_distance >= 0) || o.max_sequences < 0 || !(o.max_added_fraction >= 0))
    throw UsageError("refine_far_faces: max_distance, max_sequences and max_added_fraction must be >= 0");
  FidelityStats st;
  if (o.max_distance <= 0 || M.num_triangles() == 0) return st;
  const double limit = o.max_distance * (M.bbox_max() - M.bbox_min()).norm();
  CageGeometry geo(cage, &M);
  AdjustOptions ao;
  ao.corners = o.corners;
  ao.extend = o.extend;
  ao.extend.corners = o.corners;
  std::vector<char> tried;
  std::vector<std::vector<HalfedgeHandle>> sides;
  // Per-face errors, computed once and then only for faces an insertion changed: every such face
  // holds a vertex of the split face or one the insertion created, or a neighbour of a created
  // vertex (vertices never move).
  std::vector<double> error;
  std::vector<char> flipped;  // flipped against M (flipped_against): split first, whatever its error
  // The point of M that set a face's error from the reference side: the part of M the face cuts
  // off reaches out to it, so the face is split around it rather than around its centroid.
  std::vector<std::pair<bool, Vec3d>> far_point;
  std::vector<double> own_error;  // error by the face's own samples (before charges)
  constexpr double kProtrusion = 1.1;
  auto update_errors = [&](const std::vector<int>& changed) {
    error.resize(cage.n_faces(), -1.0);
    flipped.resize(cage.n_faces(), 0);
    far_point.resize(cage.n_faces(), {false, Vec3d(0, 0, 0)});
    for (int fi : changed) {
      error[fi] = -1.0;
      far_point[fi].first = false;
      if (fi < static_cast<int>(tried.size())) tried[fi] = 0;  // a changed face may be split again
    }
    own_error.resize(cage.n_faces(), 0.0);
    for (auto f : cage.faces())
      if (error[f.idx()] < 0) {
        error[f.idx()] = own_error[f.idx()] = face_surface_error(geo, M, f, 0.5 * limit);
        flipped[f.idx()] = flipped_against(M, face_polygon(cage, f), geo.surface_face(f)) == 1 ? 1 : 0;
      }
  };
  auto count_over = [&] {
    int n = 0;
    for (auto f : cage.faces()) n += error[f.idx()] > limit ? 1 : 0;
    return n;
  };
  // Faces around `verts` in `mesh` (sorted face indices).
  auto faces_around = [](const PolyMesh& mesh, const std::vector<int>& verts) {
    std::vector<int> fs;
    for (int v : verts)
      for (auto f : mesh.vf_range(VertexHandle(v))) fs.push_back(f.idx());
    std::sort(fs.begin(), fs.end());
    fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
    return fs;
  };
  // Faces whose (Newell) normal disagrees with M's at the closest point to their centroid: the
  // flipped faces `quadcage stats` counts (flipped_against, surface_index.h).
  auto flipped_faces = [&](const PolyMesh& mesh, const std::vector<int>& fs) {
    int n = 0;
    for (int fi : fs) n += flipped_against(M, face_polygon(mesh, FaceHandle(fi))) == 1 ? 1 : 0;
    return n;
  };
  // From the reference side: a point of M (vertex or face centroid) farther than the limit from
  // the cage's written fans lies where the cage cuts a part of M off; it charges the face closest
  // to it. Measured once per pass (a changed face's charge is dropped with its old error).
  auto charge_from_reference = [&] {
    TriMesh soup;  // the fans as unconnected triangles, owner[t] = face
    std::vector<int> owner;
    for (auto f : cage.faces()) {
      const std::vector<Vec3d> p = face_polygon(cage, f);
      for (std::size_t i = 1; i + 1 < p.size(); ++i) {
        soup.add_face(soup.add_vertex(p[0]), soup.add_vertex(p[i]), soup.add_vertex(p[i + 1]));
        owner.push_back(f.idx());
      }
    }
    int charged = 0;
    if (owner.empty()) return charged;
    const SurfaceIndex fans(soup);
    const TriMesh& m = M.mesh();
    auto charge = [&](const Vec3d& q) {
      const ClosestPoint cp = fans.closest(q);
      if (!(cp.distance > limit) || !cp.location.face.is_valid()) return;
      const std::size_t fi = static_cast<std::size_t>(owner[static_cast<std::size_t>(cp.location.face.idx())]);
      double& e = error[fi];
      charged += e <= limit ? 1 : 0;
      if (cp.distance > e) {
        e = cp.distance;
        // A protrusion: M reaches clearly farther from the face than the face's own samples are
        // from M (a tail tip; on a cylinder both sides are alike and the midline split is right).
        far_point[fi] = {cp.distance > kProtrusion * own_error[fi], q};
      }
    };
    for (auto v : m.vertices()) charge(m.point(v));
    for (auto f : m.faces()) {
      Vec3d c(0, 0, 0);
      for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;
      charge(c);
    }
    return charged;
  };
  update_errors({});
  st.faces_charged_from_reference = charge_from_reference();
  st.faces_over_before = count_over();
  // The face count is the user's: refinement adds at most max_added_fraction of it.
  int budget = static_cast<int>(o.max_added_fraction * static_cast<double>(cage.n_faces()));
  constexpr int kPasses = 2;  // the second pass re-measures from the reference side
  int round = 0;
  for (int pass = 0; pass < kPasses; ++pass) {
  if (pass > 0) {
    std::fill(tried.begin(), tried.end(), 0);
    charge_from_reference();
  }
  // The first pass leaves a quarter of the budget to the second, which re-measures from the
  // reference side (rockerarm 6132: the first pass spent it all on faces just over the limit,
  // and a point of M 0.455% from the cage, found by the second, stayed).
  const int keep = pass + 1 < kPasses ? budget / 4 : 0;
  for (; round < o.max_sequences && budget - keep >= 2; ++round) {
    check_interrupt();
    // The farthest face, flipped faces first (at coarse sizes the budget runs out before every
    // far face is split: elephant at 1500 faces, 205 of 243 are left).
    FaceHandle worst;
    double worst_e = limit;
    bool worst_flipped = false;
    std::size_t worst_sides = 0;  // its geometric sides
    for (auto f : cage.faces()) {
      const double e = error[f.idx()];
      const bool fl = flipped[f.idx()] != 0;
      if (!fl && (worst_flipped || e <= worst_e)) continue;
      if (fl && worst_flipped && e <= worst_e) continue;
      if (f.idx() < static_cast<int>(tried.size()) && tried[f.idx()]) continue;
      // Any convex face (a triangle, a quad or T-face, an n-gon): far faces sit at irregular
      // vertices, and large T-faces are where sequences ended.
      if (!geometric_sides(cage, geo, f, o.corners, sides)) continue;
      worst_e = e;
      worst = f;
      worst_flipped = fl;
      worst_sides = sides.size();
    }
    if (!worst.is_valid()) break;
    if (tried.size() < cage.n_faces()) tried.resize(cage.n_faces(), 0);
    tried[worst.idx()] = 1;
    std::vector<int> around;  // the split face's vertices, then the created ones and their neighbours
    for (auto v : cage.fv_range(worst)) around.push_back(v.idx());
    const int old_vertices = static_cast<int>(cage.n_vertices());
    const PolyMesh backup = cage;
    const int max_added = std::min(o.max_faces_per_sequence, budget - keep);
    const bool around_far = worst.idx() < static_cast<int>(far_point.size()) && far_point[worst.idx()].first;
    const int added = around_far           ? split_face_into_quads(cage, geo, worst, max_added, ao, &far_point[worst.idx()].second)
                      : worst_sides == 4  ? insert_sequence_through(cage, geo, worst, max_added, ao)
                                          : split_face_into_quads(cage, geo, worst, max_added, ao);
    if (added <= 0) continue;
    for (int v = old_vertices; v < static_cast<int>(cage.n_vertices()); ++v) {
      around.push_back(v);
      for (auto u : cage.vv_range(VertexHandle(v))) around.push_back(u.idx());
    }
    std::sort(around.begin(), around.end());
    around.erase(std::unique(around.begin(), around.end()), around.end());
    const std::vector<int> changed = faces_around(cage, around);
    // Undo an insertion that flips a face: projecting a midpoint onto a thin or sharply bent part
    // of M can put it on the far side (counted over the same old vertices before and after).
    std::vector<int> old_around;
    for (int v : around)
      if (v < old_vertices) old_around.push_back(v);
    if (flipped_faces(cage, changed) > flipped_faces(backup, faces_around(backup, old_around))) {
      cage = backup;
      geo.invalidate();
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
  for (auto f : cage.faces()) {
    if (cage.valence(f) < 4 || error[f.idx()] <= 0.25 * limit) continue;
    std::vector<HalfedgeHandle> hs;
    for (auto h : cage.fh_range(f)) hs.push_back(h);
    const std::vector<Vec3d> p = face_polygon(cage, f);
    const std::size_t k = p.size();
    const FaceHandle start = geo.surface_face(f);
    double best = fan_error(p, M, 0.0, start);
    std::size_t best_r = 0;
    for (std::size_t r = 1; r < (k == 4 ? 2 : k); ++r) {
      std::vector<Vec3d> q(p.begin() + static_cast<long>(r), p.end());
      q.insert(q.end(), p.begin(), p.begin() + static_cast<long>(r));
      const double e = fan_error(q, M, 0.0, start);
      if (e < best - 1e-15) {
        best = e;
        best_r = r;
      }
    }
    if (best_r > 0) {
      cage.set_halfedge_handle(f, hs[best_r]);
      ++st.fans_rotated;
    }
    error[f.idx()] = best;
  }
  st.faces_over_after = count_over();
  cage.garbage_collection();
  return st;
}

AdjustStats adjust_face_count(PolyMesh& cage, const SurfaceIndex& M, int target, const AdjustOptions& o) {
  AdjustStats st;
  st.target = target;
  st.faces_before = st.faces_after = static_cast<int>(cage.n_faces());
  if (target <= 0) return st;
  if (!(o.skip_beyond >= 0)) throw UsageError("adjust_face_count: skip_beyond must be >= 0");
  if (o.skip_beyond > 0 && std::abs(st.faces_before - target) > o.skip_beyond * target) {
    st.skipped = true;
    st.within_tolerance = std::abs(st.faces_before - target) <= o.tolerance * target;
    return st;
  }
  CageGeometry geo(cage, &M);
  const int max_change = std::max(1, static_cast<int>(o.max_adjust_fraction * st.faces_before));
  const int aim = static_cast<int>(std::floor(o.aim * target));
  std::vector<char> tried;
  int changed = 0;
  for (int guard = 0; guard < 100000; ++guard) {
    check_interrupt();
    int live = 0;  // n_faces() counts deleted faces until garbage collection
    for (auto f : cage.faces()) live += cage.status(f).deleted() ? 0 : 1;
    const int diff = target - live;
    if (std::abs(diff) <= aim || changed >= max_change) break;
    const int budget = std::min(std::abs(diff), max_change - changed);
    int delta = 0;
    if (diff > 0) {
      delta = insert_sequence(cage, geo, budget, o, tried);
      if (delta > 0) ++st.sequences_inserted;
    } else {
      // Prefer removing existing T-vertex sequences (shortest first); then chains of small quads.
      std::vector<std::pair<int, int>> seqs;  // (length, start vertex)
      for (const TVertex& t : find_t_vertices(geo, o.corners)) {
        if (geo.on_feature(t.vertex)) continue;
        const EdgeSequence s = trace_sequence(geo, t, o.corners);
        if (s.end_is_t && static_cast<int>(s.halfedges.size()) <= budget)
          seqs.push_back({static_cast<int>(s.halfedges.size()), t.vertex.idx()});
      }
      std::sort(seqs.begin(), seqs.end());
      for (const auto& [len, vi] : seqs) {
        TVertex t;
        if (!is_t_vertex(geo, VertexHandle(vi), o.corners, &t)) continue;
        const EdgeSequence s = trace_sequence(geo, t, o.corners);
        if (!s.end_is_t) continue;
        delta = remove_sequence(cage, geo, s, true, o.corners);
        if (delta > 0) {
          ++st.sequences_removed;
          break;
        }
      }
      if (delta == 0) {
        delta = remove_chain(cage, geo, budget, o, tried);
        if (delta > 0) ++st.pairs_merged;
      }
    }
    if (delta == 0) break;
    changed += delta;
    geo.invalidate();
  }
  dissolve_valence2_vertices(cage, geo, o.corners);
  cage.garbage_collection();
  st.faces_after = static_cast<int>(cage.n_faces());
  st.within_tolerance = std::abs(st.faces_after - target) <= o.tolerance * target;
  return st;
}

// ---------------------------------------------------------------------------------------------

PostprocessStats postprocess(PolyMesh& cage, const SurfaceIndex& M, const PostprocessOptions& options,
                             Progress* progress) {
  using Clock = std::chrono::steady_clock;
  auto secs = [](Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); };
  const auto t_all = Clock::now();
  PostprocessStats st;
  cage.garbage_collection();
  st.faces_before = static_cast<int>(cage.n_faces());
  st.quads_before = count_quads(cage);
  {
    CageGeometry geo(cage, &M);
    st.t_vertices_before = static_cast<int>(find_t_vertices(geo, options.corners).size());
  }
  progress_stage(progress, "postprocess", 6);
  if (options.merge) {
    const auto t = Clock::now();
    MergeOptions mo = options.merge_options;
    mo.corners = options.corners;
    st.merge = merge_faces(cage, M, mo);
    st.merges = st.merge.merges + st.merge.pair_merges;
    st.seconds_merge = secs(t);
  }
  progress_advance(progress);
  if (options.split) {
    const auto t = Clock::now();
    FaceSplitOptions so = options.split_options;
    so.corners = options.corners;
    st.split = split_nonconvex_faces(cage, M, so);
    st.splits = st.split.splits;
    st.seconds_split = secs(t);
  }
  progress_advance(progress);
  if (options.extend_t_vertices) {
    const auto t = Clock::now();
    TExtendOptions eo = options.extend_options;
    eo.corners = options.corners;
    st.extend = extend_t_vertex_sequences(cage, M, eo);
    st.t_extended = st.extend.sequences_extended;
    st.t_met = st.extend.sequences_met;
    st.seconds_extend = secs(t);
  }
  progress_advance(progress);
  if (options.remove_sequences) {
    const auto t = Clock::now();
    TRemoveOptions ro = options.remove_options;
    ro.corners = options.corners;
    st.remove = remove_short_sequences(cage, M, ro);
    st.t_removed = st.remove.removed_short + st.remove.removed_close;
    st.seconds_remove = secs(t);
  }
  // Defect pairing runs once: after the relaxation when there is one (the corner angles it
  // judges are then nearly final), else after the sequence removal.
  const bool pair_after_relax = options.relax;
  auto run_pairing = [&](DefectPairingStats& out) {
    const auto t = Clock::now();
    out = pair_defects(cage, M, options.pairing_options);
    st.seconds_pairing = secs(t);
  };
  if (options.pair_defects && !pair_after_relax) run_pairing(st.pairing);
  progress_advance(progress);
  if (options.target_faces > 0) {
    const auto t = Clock::now();
    AdjustOptions ao = options.adjust_options;
    ao.corners = options.corners;
    ao.extend.corners = options.corners;
    st.adjust = adjust_face_count(cage, M, options.target_faces, ao);
    st.seconds_adjust = secs(t);
  }
  progress_advance(progress);
  // Slivers left by extraction and the structural phases, merged before the smoothing phases
  // judge their corners (sliver_removal.h).
  if (options.dissolve_slivers) {
    const auto t = Clock::now();
    st.slivers = dissolve_slivers(cage, options.sliver_options);
    st.seconds_slivers = secs(t);
  }
  if (options.relax) {
    const auto t = Clock::now();
    CageRelaxOptions ro = options.relax_options;
    ro.corners = options.corners;
    st.relax = relax_cage(cage, M, ro);
    st.relax_iterations = st.relax.iterations;
    st.seconds_relax = secs(t);
  }
  if (options.pair_defects && pair_after_relax) run_pairing(st.pairing_after_relax);
  if (options.orthogonalize) {
    const auto t = Clock::now();
    OrthogonalizeOptions oo = options.orthogonalize_options;
    oo.corners = options.corners;
    oo.threads = options.threads;
    st.orthogonalize = orthogonalize_cage(cage, M, oo);
    st.seconds_orthogonalize = secs(t);
  }
  if (options.refine && (options.relax || options.orthogonalize)) {
    const auto t = Clock::now();
    FidelityOptions fo = options.fidelity_options;
    fo.corners = options.corners;
    st.fidelity = refine_far_faces(cage, M, fo);
    st.seconds_fidelity = secs(t);
  }
  // Faces flipped against M, where it is thin or sharply bent (fold_repair.h).
  if (options.repair_folds) {
    const auto t = Clock::now();
    st.folds = repair_folds(cage, M, options.fold_options);
    st.seconds_folds = secs(t);
  }
  progress_advance(progress);
  st.t_vertices_after = tag_t_vertices(cage, &M, options.corners);
  st.faces_after = static_cast<int>(cage.n_faces());
  st.quads_after = count_quads(cage);
  st.seconds_total = secs(t_all);
  return st;
}

}  // namespace qc
