// Corner geometry shared by the post-processing phases (paper §3.4.1) and their common cage edits.
#include "remesh/post/cage_geometry.h"

#include "core/geometry.h"
#include "core/constants.h"
#include "remesh/face_loop.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

namespace qc {

CornerKind classify_corner(double angle_rad, const CornerOptions& o) {
  const double deg = angle_rad / kDeg;
  if (std::abs(deg - 90.0) <= o.perpendicular_tolerance_deg) return CornerKind::Perpendicular;
  if (std::abs(deg - 180.0) <= o.flat_tolerance_deg) return CornerKind::Flat;
  if (deg > 180.0 + o.flat_tolerance_deg) return CornerKind::NonConvex;
  return CornerKind::Other;
}

// ---------------------------------------------------------------------------------------------
// CageGeometry

CageGeometry::CageGeometry(const PolyMesh& cage, const SurfaceIndex* surface) : cage_(&cage), surface_(surface) {
  has_feature_ = cage.get_property_handle(feature_, prop::kFeatureEdge);
  has_sharp_ = cage.get_property_handle(sharp_, prop::kCreaseSharpness);
  has_fvert_ = cage.get_property_handle(fvert_, prop::kFeatureVertex);
  if (surface_ && surface_->mesh().n_faces() == 0) surface_ = nullptr;
  // Walk starts from the vertices' locations on M when the cage carries them (quad extraction
  // copies M''s prop::kSurfaceLocation; post-processing moves vertices by fractions of an edge):
  // without them each new CageGeometry's first query per vertex was a BVH descent, 5% of a
  // whole fertility run.
  // The per-vertex caches are sized here, not on first use, so that normal(v) and project(p, v)
  // may run concurrently for different v (header); they grow lazily only for vertices added later.
  normals_.resize(cage.n_vertices());
  cached_.assign(cage.n_vertices(), 0);
  hint_.assign(cage.n_vertices(), 0);
  found_.resize(cage.n_vertices());
  OpenMesh::VPropHandleT<SurfaceLocation> loc;
  if (surface_ && cage.get_property_handle(loc, prop::kSurfaceLocation)) {
    const int nf = static_cast<int>(surface_->mesh().n_faces());
    for (auto v : cage.vertices()) {
      const FaceHandle f = cage.property(loc, v).face;
      if (f.is_valid() && f.idx() < nf) hint_[static_cast<std::size_t>(v.idx())] = f.idx() + 1;
    }
  }
}

void CageGeometry::invalidate() {
  std::fill(cached_.begin(), cached_.end(), 0);
}

void CageGeometry::invalidate_around(VertexHandle v) {
  auto forget = [&](VertexHandle u) {
    const std::size_t i = static_cast<std::size_t>(u.idx());
    if (i < cached_.size()) cached_[i] = 0;
  };
  forget(v);
  for (auto u : cage_->vv_range(v)) forget(u);
}

Vec3d CageGeometry::normal(VertexHandle v) const {
  const std::size_t i = static_cast<std::size_t>(v.idx());
  if (i >= cached_.size()) {
    cached_.resize(std::max<std::size_t>(i + 1, cage_->n_vertices()), 0);
    normals_.resize(cached_.size());
  }
  if (cached_[i]) return normals_[i];
  // Area-weighted cage normal: sum of the Newell normals (area vectors) of the incident faces,
  // which stays correct at reflex corners, unlike corner cross products.
  Vec3d cn(0, 0, 0);
  const PolyMesh& m = *cage_;
  for (auto f : m.vf_range(v)) {
    const Vec3d o = m.point(v);
    for (auto h : m.fh_range(f))
      cn += OpenMesh::cross(m.point(m.from_vertex_handle(h)) - o, m.point(m.to_vertex_handle(h)) - o);
  }
  Vec3d nrm = cn;
  if (surface_) {
    Vec3d sn = surface_normal(v);
    if (sn.sqrnorm() > 0) {
      if (OpenMesh::dot(sn, cn) < 0) sn = -sn;
      nrm = sn;
    }
  }
  const double len = nrm.norm();
  normals_[i] = len > 0 ? nrm / len : Vec3d(0, 0, 1);
  cached_[i] = 1;
  return normals_[i];
}

// M's normal at the closest point to v ((0,0,0) when none is found). The closest point from the
// walk's start hint_[v] is kept with the position it was found for: asked again for the same
// position from the same start (the walk's previous answer: nothing moved v or queried for it
// since), the walk would stop at once at that answer (it is the walk's local minimum, or the
// BVH's global one when the walk had given up), so the kept normal is returned instead.
Vec3d CageGeometry::surface_normal(VertexHandle v) const {
  const std::size_t i = static_cast<std::size_t>(v.idx());
  const Vec3d& p = cage_->point(v);
  if (i >= found_.size()) found_.resize(std::max<std::size_t>(i + 1, cage_->n_vertices()));
  Found& k = found_[i];
  if (k.face >= 0 && i < hint_.size() && hint_[i] == k.face + 1 && k.point == p) return k.normal;
  const ClosestPoint cp = closest_near(p, v);
  const Vec3d sn = std::isfinite(cp.distance) ? surface_->normal_at(cp.location) : Vec3d(0, 0, 0);
  if (cp.location.face.is_valid()) k = {cp.location.face.idx(), p, sn};
  return sn;
}

double CageGeometry::angle_of(const Vec3d& prev, const Vec3d& at, const Vec3d& next, const Vec3d& n) {
  return corner_angle_in_plane(prev, at, next, n);
}

double CageGeometry::corner_angle(HalfedgeHandle h) const {
  const PolyMesh& m = *cage_;
  const VertexHandle v = m.to_vertex_handle(h);
  return angle_of(m.point(m.from_vertex_handle(h)), m.point(v),
                  m.point(m.to_vertex_handle(m.next_halfedge_handle(h))), normal(v));
}

bool CageGeometry::is_tagged_feature(EdgeHandle e) const {
  if (has_feature_ && cage_->property(feature_, e)) return true;
  if (has_sharp_ && cage_->property(sharp_, e) > 0.0) return true;
  return false;
}

bool CageGeometry::is_feature(EdgeHandle e) const { return cage_->is_boundary(e) || is_tagged_feature(e); }

int CageGeometry::feature_degree(VertexHandle v) const {
  int n = 0;
  for (auto e : cage_->ve_range(v))
    if (is_feature(e)) ++n;
  return n;
}

Vec3d CageGeometry::project(const Vec3d& p) const {
  if (!surface_) return p;
  const ClosestPoint cp = surface_->closest(p);
  return std::isfinite(cp.distance) ? cp.point : p;
}

ClosestPoint CageGeometry::closest_near(const Vec3d& p, VertexHandle v) const {
  const std::size_t i = static_cast<std::size_t>(v.idx());
  if (i >= hint_.size()) hint_.resize(std::max<std::size_t>(i + 1, cage_->n_vertices()), 0);
  const ClosestPoint cp = surface_->closest_local(p, FaceHandle(hint_[i] - 1));
  if (cp.location.face.is_valid()) hint_[i] = cp.location.face.idx() + 1;
  return cp;
}

Vec3d CageGeometry::project(const Vec3d& p, VertexHandle near) const {
  if (!surface_) return p;
  const ClosestPoint cp = closest_near(p, near);
  return std::isfinite(cp.distance) ? cp.point : p;
}

FaceHandle CageGeometry::surface_face(VertexHandle v) const {
  const std::size_t i = static_cast<std::size_t>(v.idx());
  return i < hint_.size() ? FaceHandle(hint_[i] - 1) : FaceHandle();
}

FaceHandle CageGeometry::surface_face(FaceHandle f) const {
  return surface_face(cage_->from_vertex_handle(cage_->halfedge_handle(f)));
}

bool is_straight_corner(double angle_rad) { return std::abs(angle_rad / kDeg - 180.0) < 180.0 - kStraightCornerDeg; }

int irregularity_of(int valence, bool has_straight_corner) {
  if (valence == 3 && has_straight_corner) return 0;
  return std::abs(valence - 4);
}

int irregularity_cost(const PolyMesh& m, const CageGeometry& geo, VertexHandle v) {
  if (m.is_boundary(v) || m.is_isolated(v)) return 0;
  const int valence = static_cast<int>(m.valence(v));
  bool straight = false;
  if (valence == 3)
    for (auto h : m.vih_range(v))
      straight = straight || (m.face_handle(h).is_valid() && is_straight_corner(geo.corner_angle(h)));
  return irregularity_of(valence, straight);
}

bool valence_is_fixed(const PolyMesh& m, const CageGeometry& geo, VertexHandle v) {
  return m.is_boundary(v) || geo.feature_kind_prop(v) == 2 || geo.feature_degree(v) > 2;
}

int count_geometric_defects(const PolyMesh& m, const CageGeometry& geo, const std::vector<FaceHandle>& faces) {
  auto valence = [&](VertexHandle v) { return static_cast<int>(m.valence(v)); };
  int n = 0;
  for (FaceHandle f : faces) n += is_geometric_defect(m, geo, f, valence) ? 1 : 0;
  return n;
}

std::vector<FaceHandle> faces_of_vertices(const PolyMesh& m, const std::vector<VertexHandle>& vertices) {
  std::vector<FaceHandle> out;
  for (auto v : vertices)
    for (auto f : m.vf_range(v))
      if (std::find(out.begin(), out.end(), f) == out.end()) out.push_back(f);
  return out;
}

bool is_t_vertex_corner(bool on_boundary, int valence, double angle_rad) {
  return !on_boundary && valence == 3 && is_straight_corner(angle_rad);
}

std::vector<HalfedgeHandle> geometric_corners(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  std::vector<HalfedgeHandle> c;
  for (auto h : geo.cage().fh_range(f))
    if (classify_corner(geo.corner_angle(h), o) != CornerKind::Flat) c.push_back(h);
  return c;
}

bool is_regular_quad_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  int n = 0;
  for (auto h : geo.cage().fh_range(f)) {
    const CornerKind k = classify_corner(geo.corner_angle(h), o);
    if (k == CornerKind::Flat) continue;
    if (k != CornerKind::Perpendicular) return false;
    if (++n > 4) return false;
  }
  return n == 4;
}

bool is_convex_quad_face(const CageGeometry& geo, FaceHandle f, const CornerOptions& o) {
  int n = 0;
  for (auto h : geo.cage().fh_range(f)) {
    const CornerKind k = classify_corner(geo.corner_angle(h), o);
    if (k == CornerKind::NonConvex) return false;
    if (k != CornerKind::Flat && ++n > 4) return false;
  }
  return n == 4;
}

// ---------------------------------------------------------------------------------------------
// Cage edits shared by the phases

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

bool has_repeated_vertex(const std::vector<VertexHandle>& loop) {
  std::vector<int> ids;
  ids.reserve(loop.size());
  for (VertexHandle v : loop) ids.push_back(v.idx());
  std::sort(ids.begin(), ids.end());
  return std::adjacent_find(ids.begin(), ids.end()) != ids.end();
}

std::vector<VertexHandle> merged_pair_corners(const PolyMesh& m, HalfedgeHandle h) {
  const EdgeHandle e = m.edge_handle(h);
  const int max_len = static_cast<int>(m.valence(m.face_handle(h)) + m.valence(m.face_handle(m.opposite_halfedge_handle(h))));
  std::vector<HalfedgeHandle> loop;
  if (!merged_face_loop(m, m.next_halfedge_handle(h), [&](HalfedgeHandle n) { return m.edge_handle(n) == e; }, max_len,
                        loop))
    return {};
  std::vector<VertexHandle> corners;
  corners.reserve(loop.size());
  for (HalfedgeHandle k : loop) corners.push_back(m.from_vertex_handle(k));  // to(h) first
  if (has_repeated_vertex(corners)) return {};
  return corners;
}

HalfedgeHandle outgoing_in_face(const PolyMesh& m, FaceHandle f, VertexHandle v) {
  for (auto h : m.fh_range(f))
    if (m.from_vertex_handle(h) == v) return h;
  return HalfedgeHandle();
}

namespace {
struct EdgeTags {
  bool feature = false;
  double crease = 0;
};
}  // namespace

bool replace_faces(PolyMesh& m, const std::vector<FaceHandle>& region, const std::vector<std::vector<VertexHandle>>& new_faces) {
  OpenMesh::EPropHandleT<bool> fe;
  OpenMesh::EPropHandleT<double> cs;
  const bool has_fe = m.get_property_handle(fe, prop::kFeatureEdge);
  const bool has_cs = m.get_property_handle(cs, prop::kCreaseSharpness);
  // Tags of the region's edges by vertex pair: boundary edges of M are deleted with their only face.
  std::map<std::pair<int, int>, EdgeTags> tags;
  std::vector<std::vector<VertexHandle>> old_faces;
  for (auto f : region) {
    std::vector<VertexHandle> vs;
    for (auto h : m.fh_range(f)) {
      vs.push_back(m.from_vertex_handle(h));
      const EdgeHandle e = m.edge_handle(h);
      int a = m.from_vertex_handle(h).idx(), b = m.to_vertex_handle(h).idx();
      if (a > b) std::swap(a, b);
      tags[{a, b}] = {has_fe && m.property(fe, e), has_cs ? m.property(cs, e) : 0.0};
    }
    old_faces.push_back(std::move(vs));
  }
  for (auto f : region) m.delete_face(f, false);
  std::vector<FaceHandle> added;
  {
    const QuietOpenMeshErrors quiet;  // a refused face is this function's answer
    for (const auto& f : new_faces) {
      const FaceHandle nf = m.add_face(f);
      if (!nf.is_valid()) break;
      added.push_back(nf);
    }
  }
  const bool ok = added.size() == new_faces.size();
  if (!ok) {
    for (auto f : added) m.delete_face(f, false);
    for (const auto& f : old_faces)
      if (!m.add_face(f).is_valid()) throw std::logic_error("replace_faces: could not restore a region");
  }
  const auto& faces = ok ? new_faces : old_faces;
  for (const auto& f : faces)
    for (size_t t = 0; t < f.size(); ++t) {
      const HalfedgeHandle h = m.find_halfedge(f[t], f[(t + 1) % f.size()]);
      if (!h.is_valid()) continue;
      int a = f[t].idx(), b = f[(t + 1) % f.size()].idx();
      if (a > b) std::swap(a, b);
      const auto it = tags.find({a, b});
      const EdgeTags tg = it == tags.end() ? EdgeTags{} : it->second;
      const EdgeHandle e = m.edge_handle(h);
      if (has_fe) m.property(fe, e) = tg.feature;
      if (has_cs) m.property(cs, e) = tg.crease;
    }
  return ok;
}

double fan_distance(const std::vector<Vec3d>& p, const SurfaceIndex& M, double dense_above, FaceHandle start,
                    double stop_at) {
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
  for (size_t i = 0; i < k && !(e >= stop_at); ++i) e = std::max(e, distance(0.5 * (p[i] + p[(i + 1) % k])));
  for (size_t i = 1; i + 1 < k && !(e >= stop_at); ++i) e = std::max(e, distance((p[0] + p[i] + p[i + 1]) / 3.0));
  if (e <= dense_above || e >= stop_at) return e;
  constexpr int kSteps = 8;
  for (size_t i = 1; i + 1 < k; ++i)
    for (int u = 0; u <= kSteps; ++u)
      for (int w = 0; u + w <= kSteps; ++w) {
        const int r = kSteps - u - w;
        if (u == kSteps || w == kSteps || r == kSteps) continue;  // the triangle's corners
        const Vec3d q = (p[0] * r + p[i] * u + p[i + 1] * w) / static_cast<double>(kSteps);
        e = std::max(e, distance(q));
        if (e >= stop_at) return e;
      }
  return e;
}

}  // namespace qc
