// Straightening of near-T corners (ours, see t_straightening.h).
#include "remesh/post/t_straightening.h"

#include "core/constants.h"
#include "core/geometry.h"
#include "remesh/post/cage_geometry.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace qc {

namespace {

/// A face's vertex valence as it stands.
struct ValenceNow {
  const PolyMesh& cage;
  int operator()(VertexHandle u) const { return static_cast<int>(cage.valence(u)); }
};

/// The faces of v and of its neighbours, each once.
std::vector<FaceHandle> faces_around(const PolyMesh& cage, VertexHandle v) {
  std::vector<VertexHandle> ring{v};
  for (auto u : cage.vv_range(v)) ring.push_back(u);
  return faces_of_vertices(cage, ring);
}

/// |θ − 90°| (degrees) of the geometric corners of v's faces, in a fixed order (T corners: -1).
std::vector<double> corner_devs(const PolyMesh& cage, const CageGeometry& geo, VertexHandle v) {
  std::vector<double> d;
  for (auto f : cage.vf_range(v))
    for (auto h : cage.fh_range(f)) {
      const VertexHandle at = cage.to_vertex_handle(h);
      const double a = geo.corner_angle(h);
      const bool t = is_t_vertex_corner(cage.is_boundary(at), static_cast<int>(cage.valence(at)), a);
      d.push_back(t ? -1.0 : std::abs(a / kDeg - 90.0));
    }
  return d;
}

bool any_flipped(const PolyMesh& cage, const SurfaceIndex& M, VertexHandle v) {
  for (auto f : cage.vf_range(v)) {
    if (flipped_against(M, face_polygon(cage, f)) == 1) return true;
  }
  return false;
}

/// The halfedge into v of the face where v's corner is a candidate (invalid when none).
HalfedgeHandle candidate_corner(const PolyMesh& cage, const CageGeometry& geo, VertexHandle v,
                                const TStraightenOptions& o) {
  if (cage.is_boundary(v) || cage.valence(v) != 3 || geo.on_feature(v)) return HalfedgeHandle();
  for (auto h : cage.vih_range(v)) {
    const FaceHandle f = cage.face_handle(h);
    if (!f.is_valid() || cage.valence(f) < 5) continue;
    const double a = geo.corner_angle(h) / kDeg;
    if (a < o.min_start_deg || a > kStraightCornerDeg) continue;
    // Geometric quad once this corner is straight: five geometric corners now.
    if (geometric_corner_count(cage, geo, f, ValenceNow{cage}) == 5)
      return h;
  }
  return HalfedgeHandle();
}

}  // namespace

TStraightenStats straighten_t_corners(PolyMesh& cage, const SurfaceIndex& M, const TStraightenOptions& o) {
  TStraightenStats st;
  CageGeometry geo(cage, nullptr);  // the cage's own normals, as `stats` measures corners
  OpenMesh::VPropHandleT<bool> tv;
  const bool tagged = cage.get_property_handle(tv, prop::kTVertex);
  for (auto v : cage.vertices()) {
    const HalfedgeHandle h = candidate_corner(cage, geo, v, o);
    if (!h.is_valid()) continue;
    ++st.candidates;
    const Vec3d a = cage.point(cage.from_vertex_handle(h));
    const Vec3d b = cage.point(cage.to_vertex_handle(cage.next_halfedge_handle(h)));
    const Vec3d p0 = cage.point(v);
    double s = 0;
    const Vec3d q = closest_on_segment(p0, a, b, &s);
    // The vertex keeps its offset from M (the vertex offset ran before, vertex_offset.h).
    const Vec3d offset = p0 - M.closest(p0).point;
    const std::vector<FaceHandle> around = faces_around(cage, v);
    const int defects_before = count_geometric_defects(cage, geo, around);
    const std::vector<double> dev_before = corner_devs(cage, geo, v);
    bool kept = false;
    for (double t : {0.25, 0.5, 0.75, 1.0}) {
      cage.set_point(v, M.closest(p0 + t * (q - p0)).point + offset);
      geo.invalidate_around(v);
      if (geo.corner_angle(h) / kDeg < o.min_corner_deg) continue;
      if (any_flipped(cage, M, v)) break;
      if (count_geometric_defects(cage, geo, around) >= defects_before) break;
      const std::vector<double> dev_after = corner_devs(cage, geo, v);
      bool corners_ok = dev_after.size() == dev_before.size();
      for (size_t i = 0; corners_ok && i < dev_after.size(); ++i)
        corners_ok = dev_after[i] < 0 || dev_after[i] <= std::max(o.max_corner_dev_deg, dev_before[i]);
      kept = corners_ok;
      break;
    }
    if (kept) {
      ++st.straightened;
      if (tagged) cage.property(tv, v) = true;  // a T-vertex now, for subdivision (§5)
    } else {
      cage.set_point(v, p0);
      geo.invalidate_around(v);
    }
  }
  return st;
}

}  // namespace qc
