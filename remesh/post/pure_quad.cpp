#include "remesh/post/pure_quad.h"

#include "core/geometry.h"

#include "core/stopwatch.h"
#include "remesh/projection.h"

#include <chrono>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace qc {

long pure_quad_face_count(const PolyMesh& cage) {
  long n = 0;
  for (auto f : cage.faces())
    if (!cage.status(f).deleted()) n += static_cast<long>(cage.valence(f));
  return n;
}

PureQuadStats split_to_quads(PolyMesh& cage, const ReferenceSurface* ref, const PureQuadOptions& options,
                             std::vector<Vec3d>* closest_positions) {
  const auto t0 = std::chrono::steady_clock::now();
  cage.garbage_collection();
  PureQuadStats st;
  st.faces_before = static_cast<int>(cage.n_faces());
  st.vertices_before = static_cast<int>(cage.n_vertices());
  for (auto f : cage.faces()) st.non_quads_before += cage.valence(f) != 4 ? 1 : 0;

  const CageGeometry geo(cage, ref ? &ref->surface() : nullptr);
  OpenMesh::EPropHandleT<bool> feat;
  OpenMesh::EPropHandleT<double> crease;
  OpenMesh::VPropHandleT<int> kind, input_index;
  OpenMesh::VPropHandleT<double> corner;
  const bool has_feat = cage.get_property_handle(feat, prop::kFeatureEdge);
  const bool has_crease = cage.get_property_handle(crease, prop::kCreaseSharpness);
  const bool has_kind = cage.get_property_handle(kind, prop::kFeatureVertex);
  const bool has_index = cage.get_property_handle(input_index, prop::kInputIndex);
  const bool has_corner = cage.get_property_handle(corner, prop::kCornerSharpness);

  PolyMesh out;
  OpenMesh::EPropHandleT<bool> ofeat;
  OpenMesh::EPropHandleT<double> ocrease;
  OpenMesh::VPropHandleT<int> okind, oindex;
  OpenMesh::VPropHandleT<double> ocorner;
  OpenMesh::VPropHandleT<bool> otv;
  out.add_property(ofeat, prop::kFeatureEdge);
  out.add_property(ocrease, prop::kCreaseSharpness);
  out.add_property(okind, prop::kFeatureVertex);
  out.add_property(otv, prop::kTVertex);
  if (has_index) out.add_property(oindex, prop::kInputIndex);
  if (has_corner) out.add_property(ocorner, prop::kCornerSharpness);

  auto add_vertex = [&](const Vec3d& p, int k, int index, double sharp) {
    const VertexHandle v = out.add_vertex(p);
    out.property(okind, v) = k;
    out.property(otv, v) = false;
    if (has_index) out.property(oindex, v) = index;
    if (has_corner) out.property(ocorner, v) = sharp;
    return v;
  };
  // Face points taken on a corner's sheet, with their alternative at M's closest point (header).
  std::vector<std::pair<VertexHandle, Vec3d>> alternatives;
  auto face_point = [&](const Vec3d& p, VertexHandle corner) {
    if (!ref) return p;
    const ClosestPoint cp = ref->closest_on_surface(p);
    if (!(OpenMesh::dot(ref->surface().normal_at(cp.location), geo.normal(corner)) < 0)) return cp.point;
    alternatives.emplace_back(VertexHandle(static_cast<int>(out.n_vertices())), cp.point);
    ++st.sheet_points;
    // The walk from the corner's own place on M (the corner lies on M).
    const FaceHandle start = ref->closest_on_surface(cage.point(corner)).location.face;
    return ref->surface().closest_local(p, start).point;
  };

  // Old vertices keep their index.
  for (auto v : cage.vertices())
    add_vertex(cage.point(v), has_kind ? cage.property(kind, v) : 0, has_index ? cage.property(input_index, v) : -1,
               has_corner ? cage.property(corner, v) : 0.0);
  // Edge points.
  std::vector<VertexHandle> edge_point(cage.n_edges());
  for (auto e : cage.edges()) {
    const HalfedgeHandle h = cage.halfedge_handle(e, 0);
    const Vec3d mid = 0.5 * (cage.point(cage.from_vertex_handle(h)) + cage.point(cage.to_vertex_handle(h)));
    const bool on_feature = cage.is_boundary(e) || (has_feat && cage.property(feat, e)) ||
                            (has_crease && cage.property(crease, e) > 0);
    const Vec3d p = !ref ? mid : on_feature ? ref->closest_on_features(mid).point : ref->closest_on_surface(mid).point;
    edge_point[e.idx()] = add_vertex(p, on_feature ? 1 : 0, -1, 0.0);
  }
  // Face points and the quads.
  for (auto f : cage.faces()) {
    std::vector<HalfedgeHandle> hs;
    for (auto h : cage.fh_range(f)) hs.push_back(h);
    Vec3d c(0, 0, 0);
    int n = 0;
    for (HalfedgeHandle h : geometric_corners(geo, f, options.corners)) {
      c += cage.point(cage.to_vertex_handle(h));
      ++n;
    }
    if (n < 3) {  // degenerate classification: all corners
      c = Vec3d(0, 0, 0);
      n = 0;
      for (HalfedgeHandle h : hs) {
        c += cage.point(cage.to_vertex_handle(h));
        ++n;
      }
    }
    const VertexHandle P = add_vertex(face_point(c / n, cage.to_vertex_handle(hs[0])), 0, -1, 0.0);
    // hs[i] runs from corner i to corner i+1; the quad of corner to(hs[i]) is
    // (to(hs[i]), edge point of hs[i+1], P, edge point of hs[i]).
    const std::size_t k = hs.size();
    for (std::size_t i = 0; i < k; ++i) {
      const HalfedgeHandle a = hs[i], b = hs[(i + 1) % k];
      const VertexHandle corner_v(cage.to_vertex_handle(a).idx());
      const std::vector<VertexHandle> quad{corner_v, edge_point[cage.edge_handle(b).idx()], P,
                                           edge_point[cage.edge_handle(a).idx()]};
      if (!out.add_face(quad).is_valid())
        throw std::runtime_error("pure-quad split: quad of face " + std::to_string(f.idx()) +
                                 " could not be added (the cage is not manifold)");
    }
  }
  // Edge properties: halves of old edges inherit, inner edges get none.
  for (auto e : out.edges()) {
    out.property(ofeat, e) = false;
    out.property(ocrease, e) = 0.0;
  }
  for (auto e : cage.edges()) {
    const HalfedgeHandle h = cage.halfedge_handle(e, 0);
    const VertexHandle m = edge_point[e.idx()];
    for (VertexHandle end : {cage.from_vertex_handle(h), cage.to_vertex_handle(h)}) {
      const HalfedgeHandle oh = out.find_halfedge(VertexHandle(end.idx()), m);
      if (!oh.is_valid()) continue;
      const EdgeHandle oe = out.edge_handle(oh);
      out.property(ofeat, oe) = cage.is_boundary(e) || (has_feat && cage.property(feat, e));
      out.property(ocrease, oe) = has_crease ? cage.property(crease, e) : 0.0;
    }
  }
  if (closest_positions) {
    *closest_positions = vertex_positions(out);
    for (const auto& [v, p] : alternatives) (*closest_positions)[v.idx()] = p;
  }
  cage = std::move(out);
  st.faces_after = static_cast<int>(cage.n_faces());
  st.vertices_after = static_cast<int>(cage.n_vertices());
  st.seconds = seconds_since(t0);
  return st;
}

}  // namespace qc
