#include "remesh/features.h"

#include <cmath>

namespace qc {

namespace {
Vec3d face_normal(const TriMesh& m, FaceHandle f) {
  auto h = m.halfedge_handle(f);
  const Vec3d& a = m.point(m.from_vertex_handle(h));
  const Vec3d& b = m.point(m.to_vertex_handle(h));
  const Vec3d& c = m.point(m.to_vertex_handle(m.next_halfedge_handle(h)));
  Vec3d n = OpenMesh::cross(b - a, c - a);
  double l = n.norm();
  return l > 0 ? n / l : Vec3d(0, 0, 0);
}
}  // namespace

Features detect_features(const TriMesh& mesh, const FeatureOptions& options) {
  Features F;
  F.edge.assign(mesh.n_edges(), 0);
  F.boundary.assign(mesh.n_edges(), 0);
  F.vertex.assign(mesh.n_vertices(), kNotFeature);
  const double cos_thresh = std::cos(options.angle_deg * M_PI / 180.0);
  for (auto e : mesh.edges()) {
    if (mesh.status(e).deleted()) continue;
    if (mesh.is_boundary(e)) {
      F.boundary[e.idx()] = 1;
      ++F.num_boundary_edges;
      if (options.boundaries_are_features) F.edge[e.idx()] = 1;
      continue;
    }
    auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    Vec3d n0 = face_normal(mesh, mesh.face_handle(h0));
    Vec3d n1 = face_normal(mesh, mesh.face_handle(h1));
    // Degenerate faces (zero normal) give no evidence of a feature.
    if (n0.sqrnorm() == 0 || n1.sqrnorm() == 0) continue;
    if (OpenMesh::dot(n0, n1) < cos_thresh) F.edge[e.idx()] = 1;
  }
  for (auto e : mesh.edges())
    if (F.edge[e.idx()]) ++F.num_feature_edges;
  for (auto v : mesh.vertices()) {
    int count = 0;
    for (auto e : mesh.ve_range(v)) count += F.edge[e.idx()] ? 1 : 0;
    if (count == 0) continue;
    F.vertex[v.idx()] = (count == 2) ? kOnFeatureCurve : kFeatureCorner;
    if (count != 2) ++F.num_corners;
  }
  return F;
}

}  // namespace qc
