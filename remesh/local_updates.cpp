#include "remesh/local_updates.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace qc {

namespace {

inline double deg2rad(double d) { return d * M_PI / 180.0; }

inline Vec3d tri_normal(const Vec3d& a, const Vec3d& b, const Vec3d& c) { return OpenMesh::cross(b - a, c - a); }

/// True when the (unnormalised) normal `after` is non-degenerate and within the angle whose cosine
/// is cos_max of `before`. Degeneracy is relative to the squared edge lengths of the new triangle.
bool normal_ok(const Vec3d& before, const Vec3d& after, double scale2, double cos_max) {
  const double la = after.norm(), lb = before.norm();
  if (!(la > 1e-12 * scale2)) return false;  // degenerate new triangle
  if (!(lb > 0.0)) return true;               // old one was degenerate: anything non-degenerate is better
  return OpenMesh::dot(before, after) >= cos_max * la * lb;
}

inline double max_sq_edge(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return std::max({(a - b).sqrnorm(), (b - c).sqrnorm(), (c - a).sqrnorm()});
}

inline double angle_at(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  const Vec3d u = b - a, v = c - a;
  return std::atan2(OpenMesh::cross(u, v).norm(), OpenMesh::dot(u, v));
}

/// Corners of the face of h in the order from(h), to(h), opposite.
inline void face_corners(const TriMesh& m, HalfedgeHandle h, VertexHandle* a, VertexHandle* b, VertexHandle* c) {
  *a = m.from_vertex_handle(h);
  *b = m.to_vertex_handle(h);
  *c = m.to_vertex_handle(m.next_halfedge_handle(h));
}

/// Length (in edges) of the boundary loop through boundary halfedge h, counting up to `limit`.
int boundary_loop_length(const TriMesh& m, HalfedgeHandle h, int limit) {
  int n = 0;
  HalfedgeHandle x = h;
  do {
    ++n;
    x = m.next_halfedge_handle(x);
  } while (x != h && n < limit);
  return n;
}

/// Fold-over test for moving vertex v to q: every face around v keeps its orientation.
bool faces_ok_after_move(const TriMesh& m, VertexHandle v, const Vec3d& q, double cos_max,
                         VertexHandle skip_with = VertexHandle()) {
  const Vec3d p = m.point(v);
  for (auto h : m.voh_range(v)) {
    if (m.is_boundary(h)) continue;
    const VertexHandle b = m.to_vertex_handle(h);
    const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h));
    if (skip_with.is_valid() && (b == skip_with || c == skip_with)) continue;
    const Vec3d& pb = m.point(b);
    const Vec3d& pc = m.point(c);
    if (!normal_ok(tri_normal(p, pb, pc), tri_normal(q, pb, pc), max_sq_edge(q, pb, pc), cos_max)) return false;
  }
  return true;
}

/// True when p is within d of the surface (or no test is configured). hint: a face of M near p
/// (the location of a corner of the M' triangle p lies on); it speeds the search up, the answer
/// does not depend on it.
inline bool near_surface(const ReferenceSurface* s, double d, const Vec3d& p, FaceHandle hint) {
  if (!s || !std::isfinite(d)) return true;
  return s->surface().within_from(p, d, hint);
}

inline double point_segment_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b) {
  const Vec3d ab = b - a;
  const double l2 = ab.sqrnorm();
  const double t = l2 > 0 ? std::clamp(OpenMesh::dot(p - a, ab) / l2, 0.0, 1.0) : 0.0;
  return (a + ab * t - p).norm();
}

/// Feature-curve coverage: old_point stays within d of one of the feature edges of v, with v at q.
bool curve_covered_after_move(const TriMesh& m, const WorkingMeshProps& P, VertexHandle v, const Vec3d& q,
                              const Vec3d& old_point, double d, VertexHandle skip = VertexHandle()) {
  if (!std::isfinite(d)) return true;
  bool any = false;
  for (auto h : m.voh_range(v)) {
    if (!P.is_feature(m, m.edge_handle(h))) continue;
    const VertexHandle w = m.to_vertex_handle(h);
    if (w == skip) continue;
    any = true;
    if (point_segment_distance(old_point, q, m.point(w)) <= d) return true;
  }
  return !any;
}

inline double point_triangle_distance(const Vec3d& p, const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  return (closest_point_on_triangle(p, a, b, c, nullptr) - p).norm();
}

/// Coverage test (the other direction of the Hausdorff distance): the point `old_point`, which
/// lay on M' before the update, must stay within d of one of the triangles (q, b, c) formed by
/// the moved/surviving vertex at q and the 1-ring of v (skipping faces that contain `skip`).
bool covered_after_move(const TriMesh& m, VertexHandle v, const Vec3d& q, const Vec3d& old_point, double d,
                        VertexHandle skip = VertexHandle()) {
  if (!std::isfinite(d)) return true;
  for (auto h : m.voh_range(v)) {
    if (m.is_boundary(h)) continue;
    const VertexHandle b = m.to_vertex_handle(h);
    const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h));
    if (skip.is_valid() && (b == skip || c == skip)) continue;
    if (point_triangle_distance(old_point, q, m.point(b), m.point(c)) <= d) return true;
  }
  return false;
}

/// OpenMesh's TriConnectivity::is_collapse_ok for triangle meshes (the link condition of
/// Dey et al. / Hoppe et al. plus OpenMesh's boundary cases), without its status tagging: the
/// OpenMesh 9 version looks up the status property by name for every tag it sets and costs
/// ~7000 instructions per call. Same answer on triangle meshes:
///   - edge and end vertices not deleted;
///   - for each side triangle (v0, v1, vl): its other two edges are not both boundary edges;
///   - vl != vr; an interior edge does not join two boundary vertices;
///   - the 1-rings of v0 and v1 share no vertex but vl and vr.
bool link_condition_ok(const TriMesh& m, HalfedgeHandle v0v1) {
  if (m.status(m.edge_handle(v0v1)).deleted()) return false;
  const HalfedgeHandle v1v0 = m.opposite_halfedge_handle(v0v1);
  const VertexHandle v0 = m.to_vertex_handle(v1v0), v1 = m.to_vertex_handle(v0v1);
  if (m.status(v0).deleted() || m.status(v1).deleted()) return false;
  VertexHandle vl, vr;
  const bool left = !m.is_boundary(v0v1), right = !m.is_boundary(v1v0);
  if (left) {
    const HalfedgeHandle h1 = m.next_halfedge_handle(v0v1), h2 = m.next_halfedge_handle(h1);
    vl = m.to_vertex_handle(h1);
    if (m.is_boundary(m.opposite_halfedge_handle(h1)) && m.is_boundary(m.opposite_halfedge_handle(h2))) return false;
  }
  if (right) {
    const HalfedgeHandle h1 = m.next_halfedge_handle(v1v0), h2 = m.next_halfedge_handle(h1);
    vr = m.to_vertex_handle(h1);
    if (m.is_boundary(m.opposite_halfedge_handle(h1)) && m.is_boundary(m.opposite_halfedge_handle(h2))) return false;
  }
  if (vl.is_valid() && vl == vr) return false;
  if (m.is_boundary(v0) && m.is_boundary(v1) && left && right) return false;
  // 1-ring intersection: small rings, so a plain scan beats tagging.
  constexpr int kMaxRing = 64;
  VertexHandle ring1[kMaxRing];
  int n1 = 0;
  for (auto w : m.vv_range(v1)) {
    if (n1 == kMaxRing) return const_cast<TriMesh&>(m).is_collapse_ok(v0v1);  // huge valence: OpenMesh's test
    ring1[n1++] = w;
  }
  for (auto w : m.vv_range(v0)) {
    if ((left && w == vl) || (right && w == vr)) continue;
    for (int i = 0; i < n1; ++i)
      if (ring1[i] == w) return false;
  }
  return true;
}

}  // namespace

std::array<double, 3> triangle_angles(const TriMesh& m, FaceHandle f) {
  std::array<Vec3d, 3> p;
  int k = 0;
  for (auto v : m.fv_range(f)) p[k++] = m.point(v);
  return {angle_at(p[0], p[1], p[2]), angle_at(p[1], p[2], p[0]), angle_at(p[2], p[0], p[1])};
}

// ---------------------------------------------------------------------------------------------
// Collapse

bool is_collapse_legal(const TriMesh& m, const WorkingMeshProps& P, HalfedgeHandle h, const CollapseOptions& o) {
  if (!h.is_valid() || m.status(m.edge_handle(h)).deleted()) return false;
  const EdgeHandle e = m.edge_handle(h);
  const VertexHandle v0 = m.from_vertex_handle(h), v1 = m.to_vertex_handle(h);
  const FeatureVertexKind k0 = P.kind(m, v0);
  const bool fe = P.is_feature(m, e);
  // Features (§3.2): corners never move; curve vertices only slide along their curve.
  if (k0 == kFeatureCorner) return false;
  if (k0 == kOnFeatureCurve && !fe) return false;
  if (fe && k0 == kNotFeature) return false;  // inconsistent flags: keep the feature edge
  // Boundaries: a boundary vertex only moves along the boundary; loops keep >= 3 edges.
  const bool be = m.is_boundary(e);
  if (m.is_boundary(v0) && !be) return false;
  if (be) {
    HalfedgeHandle bh = m.is_boundary(h) ? h : m.opposite_halfedge_handle(h);
    if (boundary_loop_length(m, bh, 4) <= 3) return false;
  }
  // A triangle whose other two edges are both feature edges would lose a feature edge.
  for (HalfedgeHandle side : {h, m.opposite_halfedge_handle(h)}) {
    if (m.is_boundary(side)) continue;
    const HalfedgeHandle h1 = m.next_halfedge_handle(side);  // v1 -> vl (or v0 -> vr)
    const HalfedgeHandle h2 = m.next_halfedge_handle(h1);
    if (P.is_feature(m, m.edge_handle(h1)) && P.is_feature(m, m.edge_handle(h2))) return false;
  }
  // The tests below are a conjunction, ordered cheapest (and most often failing) first; the order
  // does not change the answer. Max resulting edge length (Botsch & Kobbelt 2004: 4/3 L) first:
  // it rejects most candidates of the remesher's collapse sweeps.
  if (std::isfinite(o.max_edge_length)) {
    for (auto w : m.vv_range(v0)) {
      if (w == v1) continue;
      if (o.metric.length(m, v1, w) > o.max_edge_length) return false;
    }
  }
  // Geometry: no fold-over of the surviving triangles (only the faces around v0 that survive are
  // read, so this is safe before the topology test).
  const double cos_max = std::cos(deg2rad(o.max_normal_angle_deg));
  if (!faces_ok_after_move(m, v0, m.point(v1), cos_max, v1)) return false;
  // Topology: OpenMesh's link condition and boundary cases (about as costly as the tests above
  // together: it tags both 1-rings).
  if (!link_condition_ok(m, h)) return false;
#ifdef QC_CHECK_LINK_CONDITION
  // (is_collapse_ok is non-const in OpenMesh 9: it uses and resets temporary status tags.)
  if (link_condition_ok(m, h) != const_cast<TriMesh&>(m).is_collapse_ok(h)) std::abort();
#endif
  if (o.surface && std::isfinite(o.max_surface_distance_length)) {
    const Vec3d& p1 = m.point(v1);
    const FaceHandle hint = P.loc(m, v1).face;
    if (!covered_after_move(m, v0, p1, m.point(v0), o.max_surface_distance_length, v1)) return false;
    if (fe && !curve_covered_after_move(m, P, v0, p1, m.point(v0), o.max_surface_distance_length, v1)) return false;
    for (auto hh : m.voh_range(v0)) {
      const VertexHandle b = m.to_vertex_handle(hh);
      if (b == v1) continue;
      if (!near_surface(o.surface, o.max_surface_distance_length, (p1 + m.point(b)) * 0.5, hint)) return false;
      if (m.is_boundary(hh)) continue;
      const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(hh));
      if (c == v1) continue;
      if (!near_surface(o.surface, o.max_surface_distance_length, (p1 + m.point(b) + m.point(c)) / 3.0, hint)) return false;
    }
  }
  return true;
}

bool collapse(TriMesh& m, const WorkingMeshProps& P, HalfedgeHandle h, const CollapseOptions& o) {
  if (!is_collapse_legal(m, P, h, o)) return false;
  const VertexHandle v1 = m.to_vertex_handle(h);
  // Record the feature flags of the edges that merge: (v0,vl) into (v1,vl) and (v0,vr) into (v1,vr).
  VertexHandle opp[2];
  bool flag[2] = {false, false};
  int n = 0;
  for (HalfedgeHandle side : {h, m.opposite_halfedge_handle(h)}) {
    if (m.is_boundary(side)) continue;
    const HalfedgeHandle h1 = m.next_halfedge_handle(side);
    const HalfedgeHandle h2 = m.next_halfedge_handle(h1);
    opp[n] = m.to_vertex_handle(h1);
    flag[n] = P.is_feature(m, m.edge_handle(h1)) || P.is_feature(m, m.edge_handle(h2));
    ++n;
  }
  m.collapse(h);
  for (int i = 0; i < n; ++i) {
    // Both merged edges unflagged: so is the survivor (no need to look it up).
    if (!flag[i]) continue;
    const HalfedgeHandle x = m.find_halfedge(v1, opp[i]);
    if (x.is_valid()) m.property(P.feature_edge, m.edge_handle(x)) = flag[i];
  }
  return true;
}

VertexHandle collapse_edge(TriMesh& m, const WorkingMeshProps& P, EdgeHandle e, const CollapseOptions& o) {
  HalfedgeHandle h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
  // Move the vertex of lower feature kind (a free vertex into a curve one, a curve one into a
  // corner); on ties prefer the lower index for determinism.
  const int k0 = P.kind(m, m.from_vertex_handle(h0)), k1 = P.kind(m, m.from_vertex_handle(h1));
  if (k1 < k0) std::swap(h0, h1);
  for (HalfedgeHandle h : {h0, h1}) {
    const VertexHandle survivor = m.to_vertex_handle(h);
    if (collapse(m, P, h, o)) return survivor;
  }
  return VertexHandle();
}

// ---------------------------------------------------------------------------------------------
// Split

VertexHandle split(TriMesh& m, const WorkingMeshProps& P, EdgeHandle e, const ReferenceSurface& ref,
                   const SplitOptions& o) {
  if (!e.is_valid() || m.status(e).deleted()) return VertexHandle();
  const HalfedgeHandle h0 = m.halfedge_handle(e, 0);
  const VertexHandle a = m.from_vertex_handle(h0), b = m.to_vertex_handle(h0);
  const bool fe = P.is_feature(m, e);
  const FeatureVertexKind kind = fe ? kOnFeatureCurve : kNotFeature;
  const Vec3d mid = (m.point(a) + m.point(b)) * 0.5;
  // project_point(ref, mid, kind, o.projection), with the surface query seeded by a's face of M.
  const ClosestPoint c = fe && o.projection.slide_on_features
                             ? ref.closest_on_features(mid)
                             : ref.closest_on_surface_from(mid, m.property(P.location, a).face);
  if (!c.location.face.is_valid()) return VertexHandle();
  const Vec3d q = c.point;
  // Fold-over: both halves of each split triangle keep the orientation of the triangle.
  const double cos_max = std::cos(deg2rad(o.max_normal_angle_deg));
  for (HalfedgeHandle side : {h0, m.opposite_halfedge_handle(h0)}) {
    if (m.is_boundary(side)) continue;
    VertexHandle x, y, z;
    face_corners(m, side, &x, &y, &z);
    const Vec3d n = tri_normal(m.point(x), m.point(y), m.point(z));
    if (!normal_ok(n, tri_normal(m.point(x), q, m.point(z)), max_sq_edge(m.point(x), q, m.point(z)), cos_max))
      return VertexHandle();
    if (!normal_ok(n, tri_normal(q, m.point(y), m.point(z)), max_sq_edge(q, m.point(y), m.point(z)), cos_max))
      return VertexHandle();
  }
  const VertexHandle v = m.split(e, q);
  m.property(P.location, v) = c.location;
  m.property(P.feature_vertex, v) = kind;
  m.set_normal(v, ref.normal_at(c.location));
  for (auto hh : m.voh_range(v)) {
    const VertexHandle w = m.to_vertex_handle(hh);
    m.property(P.feature_edge, m.edge_handle(hh)) = fe && (w == a || w == b);
  }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Flip

namespace {
inline int valence_target(const TriMesh& m, VertexHandle v) { return m.is_boundary(v) ? 4 : 6; }
}  // namespace

bool is_flip_legal(const TriMesh& m, const WorkingMeshProps& P, EdgeHandle e, const FlipOptions& o) {
  if (!e.is_valid() || m.status(e).deleted()) return false;
  if (P.is_feature(m, e) || m.is_boundary(e)) return false;
  if (!m.is_flip_ok(e)) return false;  // boundary, or the new edge exists already (non-manifold)
  const HalfedgeHandle h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
  const VertexHandle va = m.from_vertex_handle(h0), vb = m.to_vertex_handle(h0);
  const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h0));
  const VertexHandle d = m.to_vertex_handle(m.next_halfedge_handle(h1));
  // Endpoints lose an edge: keep interior valence >= 3 and boundary valence >= 2.
  if (static_cast<int>(m.valence(va)) - 1 < (m.is_boundary(va) ? 2 : 3)) return false;
  if (static_cast<int>(m.valence(vb)) - 1 < (m.is_boundary(vb) ? 2 : 3)) return false;
  const Vec3d &pa = m.point(va), &pb = m.point(vb), &pc = m.point(c), &pd = m.point(d);
  // Old faces (va,vb,c), (vb,va,d); new faces (d,vb,c), (c,va,d).
  const Vec3d n1 = tri_normal(pa, pb, pc), n2 = tri_normal(pb, pa, pd);
  const Vec3d m1 = tri_normal(pd, pb, pc), m2 = tri_normal(pc, pa, pd);
  Vec3d navg = n1.norm() > 0 ? n1 / n1.norm() : n1;
  navg += n2.norm() > 0 ? n2 / n2.norm() : n2;
  const double cos_max = std::cos(deg2rad(o.max_normal_angle_deg));
  if (!normal_ok(navg, m1, max_sq_edge(pd, pb, pc), cos_max)) return false;
  if (!normal_ok(navg, m2, max_sq_edge(pc, pa, pd), cos_max)) return false;
  // Dihedral: do not create a crease sharper than both the limit and the existing one.
  auto angle_between = [](const Vec3d& x, const Vec3d& y) {
    const double lx = x.norm(), ly = y.norm();
    if (lx == 0 || ly == 0) return M_PI;
    return std::acos(std::clamp(OpenMesh::dot(x, y) / (lx * ly), -1.0, 1.0));
  };
  const double new_dihedral = angle_between(m1, m2);
  if (new_dihedral > deg2rad(o.max_dihedral_deg) && new_dihedral > angle_between(n1, n2)) return false;
  if (o.surface && std::isfinite(o.max_surface_distance_length)) {
    const double d = o.max_surface_distance_length;
    const FaceHandle hc = P.loc(m, c).face, hd = P.loc(m, m.to_vertex_handle(m.next_halfedge_handle(h1))).face;
    if (!near_surface(o.surface, d, (pc + pd) * 0.5, hc) || !near_surface(o.surface, d, (pd + pb + pc) / 3.0, hc) ||
        !near_surface(o.surface, d, (pc + pa + pd) / 3.0, hd))
      return false;
    // Coverage: the old edge's midpoint stays close to the new pair (no ridge is cut).
    const Vec3d mid = (pa + pb) * 0.5;
    if (std::min(point_triangle_distance(mid, pd, pb, pc), point_triangle_distance(mid, pc, pa, pd)) > d) return false;
  }
  return true;
}

bool flip_wanted(const TriMesh& m, EdgeHandle e, const FlipOptions& o) {
  const HalfedgeHandle h0 = m.halfedge_handle(e, 0), h1 = m.halfedge_handle(e, 1);
  const VertexHandle va = m.from_vertex_handle(h0), vb = m.to_vertex_handle(h0);
  const VertexHandle c = m.to_vertex_handle(m.next_halfedge_handle(h0));
  const VertexHandle d = m.to_vertex_handle(m.next_halfedge_handle(h1));
  const Vec3d &pa = m.point(va), &pb = m.point(vb), &pc = m.point(c), &pd = m.point(d);
  switch (o.criterion) {
    case FlipCriterion::kAlways:
      return true;
    case FlipCriterion::kValence: {
      const int ta = valence_target(m, va), tb = valence_target(m, vb);
      const int tc = valence_target(m, c), td = valence_target(m, d);
      const int a = static_cast<int>(m.valence(va)), b = static_cast<int>(m.valence(vb));
      const int cc = static_cast<int>(m.valence(c)), dd = static_cast<int>(m.valence(d));
      const int before = std::abs(a - ta) + std::abs(b - tb) + std::abs(cc - tc) + std::abs(dd - td);
      const int after =
          std::abs(a - 1 - ta) + std::abs(b - 1 - tb) + std::abs(cc + 1 - tc) + std::abs(dd + 1 - td);
      return after < before;
    }
    case FlipCriterion::kMaxAngle: {
      const double old_max = std::max({angle_at(pa, pb, pc), angle_at(pb, pc, pa), angle_at(pc, pa, pb),
                                       angle_at(pb, pa, pd), angle_at(pa, pd, pb), angle_at(pd, pb, pa)});
      if (old_max <= deg2rad(o.max_angle_deg)) return false;
      const double new_max = std::max({angle_at(pd, pb, pc), angle_at(pb, pc, pd), angle_at(pc, pd, pb),
                                       angle_at(pc, pa, pd), angle_at(pa, pd, pc), angle_at(pd, pc, pa)});
      return new_max < old_max;
    }
    case FlipCriterion::kDelaunay:
      return angle_at(pc, pa, pb) + angle_at(pd, pb, pa) > M_PI + 1e-12;
  }
  return false;
}

bool flip(TriMesh& m, const WorkingMeshProps& P, EdgeHandle e, const FlipOptions& o) {
  // Wanted before legal (same answer): the criterion is a few angles, the legality test ends with
  // the fidelity queries, and most edges of a remeshed surface are not wanted (Delaunay passes).
  if (!e.is_valid() || m.status(e).deleted() || m.is_boundary(e) || P.is_feature(m, e)) return false;
  if (!flip_wanted(m, e, o) || !is_flip_legal(m, P, e, o)) return false;
  m.flip(e);
  return true;
}

// ---------------------------------------------------------------------------------------------
// Relaxation / sliding

Vec3d relaxation_target(const TriMesh& m, const WorkingMeshProps& P, VertexHandle v, const RelaxOptions& o) {
  const Vec3d p = m.point(v);
  const FeatureVertexKind kind = P.kind(m, v);
  if (kind == kFeatureCorner) return p;
  auto weight = [&](VertexHandle w) {
    if (o.metric.omega == 0.0) return 1.0;
    const double le = (m.point(w) - p).norm();
    if (!(le > 0.0)) return 1.0;
    return o.metric.length(m, v, w) / le;  // Eq. 1 stretch of the edge
  };
  Vec3d c(0, 0, 0);
  double wsum = 0.0;
  if (kind == kOnFeatureCurve || m.is_boundary(v)) {
    int count = 0;
    for (auto h : m.voh_range(v)) {
      const EdgeHandle e = m.edge_handle(h);
      const bool along = kind == kOnFeatureCurve ? P.is_feature(m, e) : m.is_boundary(e);
      if (!along) continue;
      const VertexHandle w = m.to_vertex_handle(h);
      const double wt = weight(w);
      c += m.point(w) * wt;
      wsum += wt;
      ++count;
    }
    if (count != 2 || !(wsum > 0)) return p;
    c /= wsum;
    return p + (c - p) * o.damping;
  }
  for (auto w : m.vv_range(v)) {
    const double wt = weight(w);
    c += m.point(w) * wt;
    wsum += wt;
  }
  if (!(wsum > 0)) return p;
  c /= wsum;
  Vec3d n = m.normal(v);
  const double ln = n.norm();
  Vec3d d = c - p;
  if (ln > 0) {
    n /= ln;
    d -= n * OpenMesh::dot(n, d);
  }
  return p + d * o.damping;
}

bool move_vertex(TriMesh& m, const WorkingMeshProps& P, VertexHandle v, const Vec3d& target,
                 const ReferenceSurface& ref, const RelaxOptions& o, double* unchecked) {
  if (m.status(v).deleted()) return false;
  const FeatureVertexKind kind = P.kind(m, v);
  if (kind == kFeatureCorner) return false;
  // A boundary vertex that is not marked as a feature stays on the boundary: not moved here.
  if (kind == kNotFeature && m.is_boundary(v)) return false;
  const Vec3d p = m.point(v);
  ClosestPoint c;
  if (kind == kOnFeatureCurve && o.projection.slide_on_features) {
    c = ref.closest_on_features(target);
  } else {
    // Seeded with v's current face of M (target is a short step away): same exact closest point,
    // a much tighter first bound than the step length.
    c = ref.closest_on_surface_from(target, m.property(P.location, v).face);
  }
  if (!c.location.face.is_valid()) return false;
  const double cos_max = std::cos(deg2rad(o.max_normal_angle_deg));
  if (!faces_ok_after_move(m, v, c.point, cos_max)) return false;
  const double step = (c.point - p).norm();
  const bool test = std::isfinite(o.max_surface_distance_length) &&
                    !(unchecked && o.fidelity_slack > 0 && *unchecked + step <= o.fidelity_slack);
  if (unchecked) *unchecked = test ? 0.0 : *unchecked + step;
  if (test) {
    const Vec3d& q = c.point;
    if (!covered_after_move(m, v, q, p, o.max_surface_distance_length)) return false;
    if (kind == kOnFeatureCurve && !curve_covered_after_move(m, P, v, q, p, o.max_surface_distance_length)) return false;
    for (auto hh : m.voh_range(v)) {
      const Vec3d& pb = m.point(m.to_vertex_handle(hh));
      if (!near_surface(&ref, o.max_surface_distance_length, (q + pb) * 0.5, c.location.face)) return false;
      if (m.is_boundary(hh)) continue;
      const Vec3d& pc = m.point(m.to_vertex_handle(m.next_halfedge_handle(hh)));
      if (!near_surface(&ref, o.max_surface_distance_length, (q + pb + pc) / 3.0, c.location.face)) return false;
    }
  }
  m.set_point(v, c.point);
  m.property(P.location, v) = c.location;
  m.set_normal(v, ref.normal_at(c.location));
  return true;
}

bool relax_vertex(TriMesh& m, const WorkingMeshProps& P, VertexHandle v, const ReferenceSurface& ref,
                  const RelaxOptions& o) {
  if (m.status(v).deleted()) return false;
  return move_vertex(m, P, v, relaxation_target(m, P, v, o), ref, o);
}

}  // namespace qc
